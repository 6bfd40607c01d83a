# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A disk that fills up (issue 22 item 4), as a file size limit (RLIMIT_FSIZE: writes past
it fail with EFBIG, as they fail with ENOSPC on a full disk): every writer ends with one
line, leaves no partial file under a final name, and a rerun with space completes."""
from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PARTIAL = ('.tmp-', '.partial-', '.old-')


def _run(*args: str, limit_bytes: int | None = None) -> subprocess.CompletedProcess:
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', *args],
                          capture_output=True, text=True, timeout=600,
                          preexec_fn=limit if limit_bytes else None)


def _assert_one_line_and_nothing_partial(proc: subprocess.CompletedProcess, root: Path) -> None:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode != 0 and len(lines) == 1, proc.stderr
    assert 'file size limit' in lines[0] or 'File too large' in lines[0], lines
    leftovers = [str(p) for p in root.rglob('*') if any(m in p.name for m in PARTIAL)]
    assert not leftovers, leftovers


def _short_demo(root: Path) -> Path:
    """The bundled demo cut to 20 s (trajectory.csv 7.7 MB, its bag 1.3 MB)."""
    import yaml
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc['sequence'].update(duration_s=20.0, end_at_last_waypoint=False)
    (root / 'short.yaml').write_text(yaml.safe_dump(doc))
    return root / 'short.yaml'


def _tree(root: Path) -> dict[str, int]:
    return {str(p.relative_to(root)): p.stat().st_size for p in root.rglob('*') if p.is_file()}


@pytest.fixture(scope='module')
def simulated(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('full')
    assert _run('simulate', str(_short_demo(root)), '-o', str(root / 'demo')).returncode == 0
    return root / 'demo'


def test_simulate_on_a_full_disk(tmp_path):
    out, scenario = tmp_path / 'out', str(_short_demo(tmp_path))
    proc = _run('simulate', scenario, '-o', str(out), limit_bytes=2_000_000)
    _assert_one_line_and_nothing_partial(proc, tmp_path)
    assert not out.exists()                     # the folder it made is gone again
    assert _run('simulate', scenario, '-o', str(out)).returncode == 0


def test_bag_on_a_full_disk_keeps_the_dataset_and_no_partial_bag(simulated):
    before = _tree(simulated)
    proc = _run('bag', str(simulated), limit_bytes=500_000)
    _assert_one_line_and_nothing_partial(proc, simulated)
    assert not (simulated / 'bag').exists() and _tree(simulated) == before
    assert _run('bag', str(simulated)).returncode == 0
    assert (simulated / 'bag' / 'metadata.yaml').is_file()


def test_convert_both_ways_on_a_full_disk(simulated, tmp_path):
    if not (simulated / 'bag').exists():
        assert _run('bag', str(simulated)).returncode == 0
    for src, dst, to in ((simulated / 'bag', tmp_path / 'euroc', 'euroc'),
                         (simulated, tmp_path / 'bag', 'bag')):
        proc = _run('convert', str(src), str(dst), '--to', to, limit_bytes=200_000)
        _assert_one_line_and_nothing_partial(proc, tmp_path)
        assert not dst.exists(), to
        assert _run('convert', str(src), str(dst), '--to', to).returncode == 0, to


def test_render_on_a_full_disk_keeps_no_partial_frame_and_resumes(tmp_path):
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    from helpers import scenario
    from test_render_worker import BUILD_SCENE
    from uw_dataset.config.scenario import dump_scenario_yaml
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0, 0, 0, 0, 0.2]], duration_s=0.2,
                  extra={'sensors': {'cameras': [{'resolution': [64, 36]}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    out = tmp_path / 'out'
    assert _run('simulate', str(tmp_path / 's.yaml'), '-o', str(out)).returncode == 0
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    args = ('render', str(out), '--scene-blend', str(tmp_path / 'scene.blend'), '--samples',
            '1', '--preset', 'fast')
    proc = _run(*args, limit_bytes=20_000)      # a frame's passes.exr alone is larger
    _assert_one_line_and_nothing_partial(proc, out)
    import cv2
    import numpy as np
    worker = out / 'render' / 'worker' / 'mav0_cam0'
    for path in worker.glob('*') if worker.exists() else []:    # what has a final name is whole
        if path.suffix == '.npy':
            np.load(path)
        elif path.suffix in ('.png', '.exr'):
            assert cv2.imread(str(path), cv2.IMREAD_UNCHANGED) is not None, path
    assert not list(worker.glob('*.done.json')) if worker.exists() else True
    assert _run(*args).returncode == 0
    assert len(list(worker.glob('*.done.json'))) == 3 and os.path.isdir(out / 'mav0' / 'cam0')


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MB tmpfs (a real file system that fills up); skipped where mounting is not allowed."""
    mount = tmp_path / 'disk'
    mount.mkdir()
    made = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=1m', 'tmpfs', str(mount)],
                          capture_output=True)
    if made.returncode != 0:
        pytest.skip('cannot mount a tmpfs here (needs root): the RLIMIT_FSIZE tests stand in')
    yield mount
    subprocess.run(['umount', str(mount)], check=True)


def test_render_on_a_real_full_disk_stops_between_frames_and_resumes(tmp_path, small_disk):
    """ENOSPC for real: the render stops before a frame that cannot fit, then resumes."""
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    from helpers import scenario
    from test_render_worker import BUILD_SCENE
    from uw_dataset.config.scenario import dump_scenario_yaml
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0, 0, 0, 0, 0.2]], duration_s=0.5,
                  extra={'sensors': {'cameras': [{'resolution': [64, 36]}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    out = small_disk / 'out'
    proc = _run('simulate', str(tmp_path / 's.yaml'), '-o', str(out))
    assert proc.returncode == 0, proc.stderr
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    args = ('render', str(out), '--scene-blend', str(tmp_path / 'scene.blend'), '--samples',
            '1', '--preset', 'fast')
    proc = _run(*args)                              # the pre-flight estimate: will not fit
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and 'free; --force' in lines[0], lines
    proc = _run(*args, '--force')                   # run anyway: it fills the disk
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode != 0 and len(lines) == 1 and 'the disk is full' in lines[0], lines
    leftovers = [str(p) for p in out.rglob('*') if any(m in p.name for m in PARTIAL)]
    assert not leftovers, leftovers
    worker = out / 'render' / 'worker' / 'mav0_cam0'
    kept = len(list(worker.glob('*.done.json')))
    assert 0 < kept < 6                           # some frames fitted, then the disk was full
    subprocess.run(['mount', '-o', 'remount,size=64m', str(small_disk)], check=True)
    proc = _run(*args)
    assert proc.returncode == 0, proc.stderr
    assert len(list(worker.glob('*.done.json'))) == 6

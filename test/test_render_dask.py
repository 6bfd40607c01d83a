# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Rendering on a Dask cluster (issue 7): same output as serial, survives a dead worker."""
from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from helpers import scenario
from test_render_resume import _files
from test_render_worker import BUILD_SCENE
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
pytest.importorskip('distributed', reason='dask.distributed not installed')

_BOOKKEEPING = ('job.', 'lock', 'manifest.json', 'attempts.log')


def _outputs(root):
    return {k: v for k, v in _files(root).items() if not any(b in k for b in _BOOKKEEPING)}


def _setup(tmp_path, names, resolution=(64, 36), duration_s=0.5):
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=duration_s,
                  extra={'sensors': {'cameras': [{'resolution': list(resolution)}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    outs = {name: tmp_path / name for name in names}
    for out in outs.values():
        assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(out)]) == 0
    return outs, ['--scene-blend', str(tmp_path / 'scene.blend'), '--samples', '2']


def test_two_local_workers_give_the_serial_output(tmp_path):
    outs, opts = _setup(tmp_path, ('serial', 'dask'))
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    assert main(['-q', 'render', str(outs['dask']), *opts, '--workers', '2']) == 0
    serial, dask = _outputs(outs['serial']), _outputs(outs['dask'])
    assert sorted(serial) == sorted(dask)
    assert [k for k in serial if serial[k] != dask[k]] == []
    manifest = json.loads((outs['dask'] / 'render' / 'manifest.json').read_text())
    assert manifest['frames_rendered'] == 6 == len(manifest['frames'])
    assert sum(w['frames'] for w in manifest['workers'].values()) == 6
    assert all(f['attempts'] == 1 and f['seconds'] > 0 for f in manifest['frames'].values())
    assert manifest['frames_per_hour'] > 0


def _serve_children(pid: int) -> list[int]:
    found = subprocess.run(['pgrep', '-P', str(pid), '-f', 'worker --serve'],
                           capture_output=True, text=True).stdout.split()
    return [int(p) for p in found]


def test_a_render_process_killed_mid_frame_is_rerun_elsewhere(tmp_path):
    outs, opts = _setup(tmp_path, ('serial', 'dask'), resolution=(160, 90), duration_s=0.9)
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    proc = subprocess.Popen([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'render',
                             str(outs['dask']), *opts, '--workers', '2'])
    log = outs['dask'] / 'render' / 'attempts.log'
    killed = None
    deadline = time.monotonic() + 120
    while killed is None and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
        if not log.exists():
            continue
        entries = [json.loads(line) for line in log.read_text().splitlines() if line]
        done = {p.name.split('.')[0] for p in (outs['dask'] / 'render' / 'worker').rglob(
            '*.done.json')}
        for entry in entries[1:]:          # a frame in flight (not the first: warm-up)
            children = _serve_children(entry['pid'])
            if children and len(done) < 9:
                time.sleep(0.3)
                os.kill(children[0], signal.SIGKILL)
                killed = entry
                break
    assert killed is not None, 'no frame in flight to interrupt'
    assert proc.wait(timeout=300) == 0
    serial, dask = _outputs(outs['serial']), _outputs(outs['dask'])
    assert sorted(serial) == sorted(dask)                      # no frame missing or extra
    assert [k for k in serial if serial[k] != dask[k]] == []
    assert not [k for k in _files(outs['dask']) if '.tmp' in k]
    manifest = json.loads((outs['dask'] / 'render' / 'manifest.json').read_text())
    assert manifest['frames_rendered'] == 10
    assert manifest['reruns'] >= 1                             # the interrupted frame
    assert any(f['attempts'] > 1 for f in manifest['frames'].values())


def test_cluster_options_fail_with_one_line(tmp_path, capsys):
    outs, opts = _setup(tmp_path, ('out',))
    out = str(outs['out'])
    assert main(['render', out, *opts, '--scheduler', 'tcp://127.0.0.1:9']) == 2
    assert 'cannot reach the Dask scheduler' in capsys.readouterr().err
    if importlib.util.find_spec('dask_jobqueue') is None:
        (tmp_path / 'slurm.yaml').write_text('queue: gpu\n')
        assert main(['render', out, *opts, '--slurm', str(tmp_path / 'slurm.yaml')]) == 2
        assert 'needs dask-jobqueue' in capsys.readouterr().err
    assert main(['render', out, *opts, '--workers', '0']) == 2
    assert '--workers: must be >= 1' in capsys.readouterr().err


def test_dry_run_estimates_from_a_measured_frame(tmp_path, capsys):
    outs, opts = _setup(tmp_path, ('out',))
    assert main(['render', str(outs['out']), *opts, '--dry-run', '--workers', '3']) == 0
    line = capsys.readouterr().out
    assert '5 of 6 frames to render' in line and '/ 3 worker(s)' in line, line
    assert len(list((outs['out'] / 'render' / 'worker').rglob('*.done.json'))) == 1

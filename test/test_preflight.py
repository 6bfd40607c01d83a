# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Pre-flight checks (issue 22 item 2): absurd sizes are refused at once, a run that will
not fit the disk is refused before it writes, and the estimates bound what runs write."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from uw_dataset.cli.main import main

ROOT = Path(__file__).resolve().parents[1]


def _demo(tmp_path: Path, **changes) -> Path:
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    for dotted, value in changes.items():
        section, key = dotted.split('__')
        doc[section][key] = value
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    return tmp_path / 's.yaml'


@pytest.mark.parametrize('change, message', [
    ({'sequence__duration_s': 1e7}, 'sequence.duration_s: must be <= 604800'),
    ({'rates__sim_hz': 10 ** 9}, 'rates.sim_hz: must be <= 100000'),
])
def test_absurd_sizes_are_refused_before_any_work(tmp_path, capsys, change, message):
    """Refused from the scenario alone (measured: 1.0 s for the whole process, imports
    included, docs/reliability.md); the bound here only tells refusing from running."""
    path = _demo(tmp_path, **change)
    start = time.monotonic()
    assert main(['simulate', str(path), '-o', str(tmp_path / 'out')]) == 2
    assert time.monotonic() - start < 5.0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / 'out').exists()


def test_a_camera_of_more_than_16k_pixels_a_side_is_refused(tmp_path, capsys):
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc['sensors']['cameras'][0]['resolution'] = [20000, 100]
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 2
    assert 'sensors.cameras[0].resolution: at most 16384 pixels a side' in \
        capsys.readouterr().err


def test_a_run_that_will_not_fit_is_refused_before_writing_unless_forced(
        tmp_path, capsys, monkeypatch):
    """A run sized to twice this disk's free space is refused at once, nothing written."""
    import shutil

    from uw_dataset.pipeline import preflight
    free = shutil.disk_usage(tmp_path).free
    duration = min(2.0 * free / (100_000 * preflight.SIM_STEP_DISK_B), 604800.0)
    path = _demo(tmp_path, sequence__duration_s=round(duration), rates__sim_hz=100_000)
    start = time.monotonic()
    assert main(['simulate', str(path), '-o', str(tmp_path / 'out')]) == 2
    assert time.monotonic() - start < 5.0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'simulate: needs up to' in err[0] and 'free; --force' in err[0]
    assert not (tmp_path / 'out').exists()
    small = _demo(tmp_path, sequence__duration_s=2.0)
    monkeypatch.setattr(preflight, 'available_memory_bytes', lambda: 1e6)   # 1 MB "free"
    assert main(['-q', 'simulate', str(small), '-o', str(tmp_path / 'out')]) == 2
    assert 'of memory' in capsys.readouterr().err and not (tmp_path / 'out').exists()
    assert main(['-q', 'simulate', str(small), '-o', str(tmp_path / 'out'), '--force']) == 0
    assert (tmp_path / 'out' / 'scenario.resolved.yaml').is_file()


_PEAK = """
import sys
from uw_dataset.cli.main import main
code = main(sys.argv[1:])
hwm = [line for line in open('/proc/self/status') if line.startswith('VmHWM:')]
print(int(hwm[0].split()[1]) * 1024 if hwm else -1)
sys.exit(code)
"""


def test_the_simulation_estimate_bounds_what_the_demo_writes_and_holds(tmp_path):
    """Measured on the bundled demo: files and peak memory within the estimate (and near).

    The peak is the child's own VmHWM (a fork's inherited pages would count in ru_maxrss).
    """
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.pipeline.preflight import estimate_simulation
    path = ROOT / 'config' / 'demo.yaml'
    estimate = estimate_simulation(load_scenario(path))
    proc = subprocess.run([sys.executable, '-c', _PEAK, '-q', 'simulate', str(path), '-o',
                           str(tmp_path / 'demo')], check=True, capture_output=True, text=True)
    peak = int(proc.stdout.split()[-1])
    written = sum(p.stat().st_size for p in (tmp_path / 'demo').rglob('*') if p.is_file())
    assert written <= estimate.disk_bytes <= 3 * written, (written, estimate)
    if peak > 0:                                   # Linux
        assert peak <= estimate.memory_bytes <= 3 * peak, (peak, estimate)

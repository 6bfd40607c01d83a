# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A command imports what it uses: ``--version`` no numpy, ``check`` no compiler.

``check`` validates a scenario and designs its controllers (SciPy's Riccati solver), so a
user editing a scenario gets an answer in under a second; numba alone took 0.6 s to
import (docs/benchmarks.md, "Command start"). Run in a fresh interpreter each.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBE = r'''
import contextlib, io, sys
from uw_dataset.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        code = main(sys.argv[1:])
    except SystemExit as exc:                    # argparse's --version
        code = exc.code
print(code, ' '.join(sorted(m for m in ('numpy', 'scipy', 'numba', 'cv2', 'bpy', 'rosbags',
                                        'mcap', 'yaml') if m in sys.modules)))
'''


def _loaded(*args: str) -> tuple[int, set[str]]:
    out = subprocess.run([sys.executable, '-c', PROBE, *args], capture_output=True, text=True,
                         cwd=ROOT, timeout=120, check=True).stdout.split()
    return int(out[0]), set(out[1:])


def test_version_imports_no_numpy():
    code, loaded = _loaded('--version')
    assert code == 0 and not loaded & {'numpy', 'scipy', 'numba'}, loaded


@pytest.mark.parametrize('scenario', ['demo.yaml', 'bluerov2.yaml'])
def test_check_designs_the_controller_without_numba_or_the_renderer(scenario):
    code, loaded = _loaded('check', str(ROOT / 'config' / scenario))
    assert code == 0
    assert 'scipy' in loaded                     # it did design the controller
    assert not loaded & {'numba', 'cv2', 'bpy', 'rosbags', 'mcap'}, loaded

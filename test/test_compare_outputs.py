# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""tools/compare_outputs.py: the before/after check of a refactor finds any changed byte."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
import compare_outputs  # noqa: E402 (tools/)


def _dataset(root: Path) -> Path:
    (root / 'mav0' / 'imu0').mkdir(parents=True)
    (root / 'mav0' / 'imu0' / 'data.csv').write_text('#timestamp\n0,1\n')
    (root / 'trajectory.csv').write_text('t\n0\n')
    (root / 'render' / 'worker' / 'cam0').mkdir(parents=True)
    (root / 'render' / 'worker' / 'cam0' / '0.A.png').write_bytes(b'\x89PNG pixels')
    (root / 'render' / 'worker' / 'cam0' / '0.done.json').write_text('{"seconds": 1.0}')
    return root


def test_identical_folders_pass_and_a_changed_byte_fails(tmp_path, capsys):
    a = _dataset(tmp_path / 'a' / 'demo')
    b = tmp_path / 'b' / 'demo'
    shutil.copytree(a, b)
    groups = ['trajectory', 'euroc', 'frames']
    (b / 'render' / 'worker' / 'cam0' / '0.done.json').write_text('{"seconds": 2.0}')
    assert compare_outputs.main([str(a), str(b), '--group', *groups]) == 0   # timing only
    (b / 'render' / 'worker' / 'cam0' / '0.A.png').write_bytes(b'\x89PNG pixelz')
    assert compare_outputs.main([str(a), str(b), '--group', *groups]) == 1
    assert 'differs: render/worker/cam0/0.A.png' in capsys.readouterr().out
    (b / 'mav0' / 'imu0' / 'extra.csv').write_text('x')
    assert compare_outputs.main([str(a), str(b), '--group', 'euroc']) == 1
    assert 'only in' in capsys.readouterr().out

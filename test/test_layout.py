# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The dataset layout: every path under OUT is spelled once, in pipeline/layout.py."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

from uw_dataset.pipeline.layout import DatasetLayout

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tools'))
import code_metrics  # noqa: E402 (tools/: the scanner, shared with the metrics tool)


def _spelled(path: Path) -> list[str]:
    return [f'{path.name}:{line}: {name}'
            for line, name in code_metrics.spellings(ast.parse(path.read_text()))]


def test_no_module_spells_a_path_of_the_layout():
    """Path joins with a layout folder, layout file names, f'mav{...}': layout.py only."""
    owners = {ROOT / 'uw_dataset' / owner for owner in code_metrics.OWNERS}
    sources = sorted((ROOT / 'uw_dataset').rglob('*.py')) + sorted((ROOT / 'tools').glob('*.py'))
    found = [s for path in sources if path not in owners and path.name != 'code_metrics.py'
             for s in _spelled(path)]
    assert found == [], 'use uw_dataset.pipeline.layout.DatasetLayout'


def test_the_check_finds_a_spelled_path(tmp_path):
    """The scan above is not blind: each kind of spelling is caught, a dict key is not."""
    probe = tmp_path / 'probe.py'
    probe.write_text("a = out / 'bag'\nb = 'scenario.resolved.yaml'\nc = f'mav{vid}'\n"
                     "d = {'scene': 1}\n")
    assert len(_spelled(probe)) == 3


def test_layout_names_the_documented_paths(tmp_path):
    layout = DatasetLayout(tmp_path)
    assert layout.resolved == tmp_path / 'scenario.resolved.yaml'
    assert layout.trajectory('0') == tmp_path / 'trajectory.csv'
    assert layout.trajectory('1', 1) == tmp_path / 'trajectory_veh1.csv'
    assert layout.mav('2') == tmp_path / 'mav2'
    assert layout.scene_blend == tmp_path / 'scene' / 'scene.blend'
    assert layout.frames_raw == tmp_path / 'render' / 'worker'
    assert layout.tum('0', 'cam0', relative=True) == tmp_path / 'tum' / 'mav0_cam0_ref.txt'
    assert layout.thesis('01', '0', 'imu0', '_clean') == \
        tmp_path / 'thesis' / 'seq01_veh0_imu0_clean.csv'

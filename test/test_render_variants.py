# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``generate --variants water=...``: one run, several waters; only the images differ."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from test_scene import tiny
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

pytestmark = pytest.mark.skipif(importlib.util.find_spec('bpy') is None,
                                reason='bpy (Blender 5.0 as a module) not installed')
cv2 = pytest.importorskip('cv2')
SHARED = ('trajectory.csv', 'simulation_summary.yaml', 'mav0/imu0/data.csv',
          'mav0/imu0_clean/data.csv', 'mav0/pressure0/data.csv',
          'mav0/state_groundtruth_estimate0/data.csv', 'mav0/cam0/groundtruth.csv',
          'mav0/kalibr/camchain.yaml', 'tum/mav0_cam0.txt')


@pytest.fixture(scope='module')
def generated(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('variants')
    (root / 's.yaml').write_text(dump_scenario_yaml(tiny(resolution=(48, 27))))
    out = root / 'out'
    assert main(['-q', 'generate', str(root / 's.yaml'), '-o', str(out), '--preset', 'fast',
                 '--samples', '2', '--variants', 'water=clear,turbid']) == 0
    return out


def test_every_variant_shares_the_simulation_and_renders_its_own_water(generated):
    variants = [generated / 'variants' / 'water-clear', generated / 'variants' / 'water-turbid']
    for folder in variants:
        for name in SHARED:             # one file on disk: the same inode as OUT's
            assert (folder / name).stat().st_ino == (generated / name).stat().st_ino, name
        for name in ('scene/scene.ply', 'scene/objects.csv'):     # the same world geometry
            assert (folder / name).stat().st_ino == (generated / name).stat().st_ino, name
        assert (folder / 'report' / 'report.md').exists()
        assert (folder / 'bag' / 'metadata.yaml').exists()
    waters = [(f / 'scenario.resolved.yaml').read_text() for f in variants]
    assert "preset: clear" in waters[0] and "preset: turbid" in waters[1]
    images = [cv2.imread(str(f / 'mav0' / 'cam0_raw' / 'data' / '0.exr'),
                         cv2.IMREAD_UNCHANGED) for f in (generated, *variants)]
    assert all(i is not None and i.shape == (27, 48, 3) for i in images)
    assert not np.allclose(images[1], images[2]) and not np.allclose(images[0], images[2])
    assert main(['-q', 'validate', str(variants[1])]) == 0


def test_a_bad_variant_fails_before_anything_is_written(tmp_path, capsys):
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(tiny(resolution=(48, 27))))
    for spec, expect in (('water=muddy', 'unknown water preset'),
                         ('snow=heavy', 'AXIS one of water')):
        capsys.readouterr()
        assert main(['generate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out'),
                     '--variants', spec]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and expect in err[0], err
        assert not (tmp_path / 'out').exists()

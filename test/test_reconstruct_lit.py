# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The lit A images (water, the vehicle's lamps) of the benchmark recipe register in COLMAP.

The smallest pass that is not a preview: the bundled survey in clear water with its
lamps, 16 frames of 320x180 at ``--preset fast`` (20 samples; B at 1 sample, not
scored). Its own file, so that pytest-xdist can run it beside test_reconstruct.py.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from uw_dataset.cli.main import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def lit(tmp_path_factory) -> Path:
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    pytest.importorskip('pycolmap')
    import yaml
    root = tmp_path_factory.mktemp('lit')
    doc = yaml.safe_load((ROOT / 'config' / 'survey.yaml').read_text())
    doc['rates']['camera_hz'] = 2.5
    doc['scene']['water'] = {'preset': 'clear'}
    (root / 'survey.yaml').write_text(yaml.safe_dump(doc))
    assert main(['-q', 'generate', str(root / 'survey.yaml'), '-o', str(root / 'out'),
                 '--preset', 'fast', '--uniform-samples', '1']) == 0
    return root / 'out'


def test_clear_water_a_images_of_a_short_pass_register_in_colmap(lit):
    """The recipe's A images, sequentially matched, give the cameras and the surface.

    ``--overlap 5``: at 2.5 Hz the default next 10 frames span the whole 6 m pass and pair
    frames a pipe joint apart (the aliasing of docs/benchmarking.md: ATE 34 %).
    """
    assert main(['-q', 'reconstruct', str(lit), '--images', 'A', '--overlap', '5']) == 0
    record = json.loads((lit / 'reconstruction' / 'cam0_A.json').read_text())
    settings = record['render_settings']
    assert settings['preset'] == 'fast' and settings['samples'] == 20
    assert [lamp['spot_angle_rad'] for lamp in settings['lamps']] == [2.4, 2.4]
    # measured 16/16, 0.17 % of the path, 0.09 deg, 5.5 cm (docs/benchmarking.md)
    assert record['images'] == 16 and record['registered_fraction'] >= 0.9, record
    assert record['camera_ate']['rmse_of_extent'] <= 0.01, record['camera_ate']
    assert record['rotation_error_deg']['median'] <= 0.5, record
    assert record['surface']['point_to_mesh_median_m'] <= 0.10, record['surface']

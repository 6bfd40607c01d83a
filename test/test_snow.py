# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine snow particles (render/snow.py): a pure function of seed, id and stamp; bounded."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from uw_dataset.cli.main import main
from uw_dataset.render.job import MarineSnow, RenderJob
from uw_dataset.render.snow import (CELL_M, cell_particles, particle_ids, particles_in_frustum,
                                    visible_particles)

ROOT = Path(__file__).resolve().parents[1]
FRONT = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])   # optical z = world x
TAN = (0.974, 0.548)                    # eely500 optics, 16:9


def _field(**changes) -> MarineSnow:
    base = MarineSnow(density_per_m3=300.0, radius_m=[0.0003, 0.003], size_exponent=3.0,
                      flake_fraction=0.5, drift_m_s=[0.02, 0.0, -0.001], turbulence_m=0.01,
                      turbulence_period_s=4.0, range_m=4.0, seed=7, color=[0.8, 0.8, 0.75],
                      translucency=0.5)
    return dataclasses.replace(base, **changes)


def test_a_particle_is_the_same_whoever_asks_and_in_any_order():
    field = _field()
    t = 12.3
    a = particles_in_frustum(field, t, [0.0, 0.0, 0.0], FRONT, TAN)
    b = particles_in_frustum(field, t, [0.5, 0.2, 0.0], FRONT, TAN)     # another camera
    later = particles_in_frustum(field, t + 1.0, [0.0, 0.0, 0.0], FRONT, TAN)
    again = particles_in_frustum(field, t, [0.0, 0.0, 0.0], FRONT, TAN)  # after another stamp
    assert np.array_equal(a.ids, again.ids) and np.array_equal(a.position_m, again.position_m)
    common, ia, ib = np.intersect1d(a.ids, b.ids, return_indices=True)
    assert len(common) > 1000
    assert np.array_equal(a.position_m[ia], b.position_m[ib])
    assert np.array_equal(a.radius_m[ia], b.radius_m[ib])
    assert len(np.unique(a.ids)) == len(a.ids)
    # one second later the same particles drifted with the water (and wobbled, bounded)
    common, ia, il = np.intersect1d(a.ids, later.ids, return_indices=True)
    moved = later.position_m[il] - a.position_m[ia] - np.array(field.drift_m_s)
    assert len(common) > 1000 and np.abs(moved).max() <= 2 * field.turbulence_m + 1e-12
    assert np.abs(moved).max() > 0.1 * field.turbulence_m
    assert np.array_equal(later.radius_m[il], a.radius_m[ia])


def test_a_cell_is_drawn_from_its_own_seed():
    field = _field()
    first = cell_particles(field, (3, -2, 1), 5.0)
    assert np.array_equal(cell_particles(field, (3, -2, 1), 5.0).position_m, first.position_m)
    other = cell_particles(dataclasses.replace(field, seed=8), (3, -2, 1), 5.0)
    assert not np.array_equal(other.radius_m[:5], first.radius_m[:5])
    assert np.array_equal(first.ids, particle_ids((3, -2, 1), len(first.ids)))
    assert len(set(particle_ids((0, 0, 0), 3)) & set(particle_ids((0, 0, 1), 3))) == 0
    with pytest.raises(ValueError, match='outside the id range'):
        particle_ids((40000, 0, 0), 1)


def test_density_and_size_distribution():
    field = _field(density_per_m3=50.0, radius_m=[0.001, 0.01], size_exponent=3.0)
    cells = [cell_particles(field, (i, j, 0), 0.0) for i in range(20) for j in range(20)]
    count = sum(len(c.ids) for c in cells)
    expected = 50.0 * 400 * CELL_M ** 3
    assert abs(count - expected) < 4 * np.sqrt(expected)          # Poisson
    radii = np.concatenate([c.radius_m for c in cells])
    assert radii.min() >= 0.001 and radii.max() <= 0.01
    # maximum-likelihood exponent of the truncated power law, by a fine grid
    ks = np.linspace(2.0, 4.0, 401)
    low, high = 0.001, 0.01
    loglik = [np.log((k - 1) / (low ** (1 - k) - high ** (1 - k))) * len(radii)
              - k * np.log(radii).sum() for k in ks]
    assert ks[int(np.argmax(loglik))] == pytest.approx(3.0, abs=0.1)
    kinds = np.concatenate([c.kind for c in cells])
    assert abs(kinds.mean() - 0.5) < 0.03


def test_the_work_per_frame_does_not_grow_with_time():
    field = _field(drift_m_s=[0.3, 0.1, -0.01])
    start = particles_in_frustum(field, 0.0, [0.0, 0.0, 0.0], FRONT, TAN)
    hour = particles_in_frustum(field, 3600.0, [500.0, 20.0, -3.0], FRONT, TAN)
    assert 0.8 < len(hour.ids) / len(start.ids) < 1.25
    volume = 4.0 ** 3 / 3.0 * 4 * TAN[0] * TAN[1]                 # the frustum's, roughly
    assert len(start.ids) < 2 * field.density_per_m3 * volume
    distance = np.linalg.norm(hour.position_m - [500.0, 20.0, -3.0], axis=1)
    assert distance.max() <= field.range_m


def test_visible_particles_hide_behind_the_surface_and_tiny_ones_are_not_listed():
    field = _field(density_per_m3=2000.0, radius_m=[0.002, 0.02])
    width, height, focal = 96, 54, 49.3
    free = np.full((height, width), np.nan)
    seen, pixels = visible_particles(field, 0.0, [0, 0, 0], FRONT, focal, (width, height), free)
    wall = np.full((height, width), 1.0)                          # a wall 1 m ahead
    behind, _ = visible_particles(field, 0.0, [0, 0, 0], FRONT, focal, (width, height), wall)
    assert len(behind.ids) < len(seen.ids) and (pixels[:, 2] > 1.0).any()
    assert np.all(((behind.position_m) @ FRONT)[:, 2] < 1.0)
    assert np.all(2 * focal * seen.radius_m / pixels[:, 2] >= 0.5)
    assert np.all((pixels[:, 0] > -0.5) & (pixels[:, 0] < width - 0.5))


def test_a_job_without_snow_is_unchanged_and_one_with_snow_round_trips():
    job = RenderJob.from_dict({'scene_blend': 's.blend', 'output_dir': 'o', 'cameras': {},
                               'frames': []})
    assert 'snow' not in job.to_dict()
    job.snow = _field()
    again = RenderJob.from_dict(job.to_dict())
    assert again.snow == job.snow
    assert job.identity('x', None)['snow']['density_per_m3'] == 300.0


@pytest.mark.parametrize('snow, message', [
    ({'density_per_m3': -1}, 'scene.marine_snow.density_per_m3: must be >= 0'),
    ({'density_per_m3': 10, 'radius_m': [-0.001, 0.002]}, 'scene.marine_snow.radius_m'),
    ({'density_per_m3': 10, 'radius_m': [0.003, 0.001]},
     'scene.marine_snow.radius_m: size range reversed'),
    ({'density_per_m3': 1e6}, 'scene.marine_snow.density_per_m3: must be <= 20000'),
    ({'density_per_m3': 10, 'range_m': 0}, 'scene.marine_snow.range_m'),
    ({'density': 10}, 'scene.marine_snow.density: unknown key'),
])
def test_bad_snow_is_one_line_and_exit_2(tmp_path, capsys, snow, message):
    text = (ROOT / 'config' / 'demo.yaml').read_text()
    import yaml
    doc = yaml.safe_load(text)
    doc.setdefault('scene', {})['marine_snow'] = snow
    path = tmp_path / 's.yaml'
    path.write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(path), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / 'out').exists()


def test_conditions_presets_and_overrides():
    from uw_dataset.config.scenario import parse_scenario
    import yaml
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc.setdefault('scene', {})['conditions'] = 'snowfall'
    scene = parse_scenario(doc, 'x').scene
    assert scene.marine_snow.density_per_m3 == 200.0 and scene.water.preset == 'thesis'
    doc['scene']['marine_snow'] = {'density_per_m3': 0}
    doc['scene']['water'] = {'preset': 'clear'}
    scene = parse_scenario(doc, 'x').scene
    assert scene.marine_snow is None and scene.water.preset == 'clear'
    doc['scene'] = {'conditions': 'murky'}
    scene = parse_scenario(doc, 'x').scene
    assert scene.water.preset == 'turbid' and scene.marine_snow.density_per_m3 == 150.0
    assert scene.water.field.layer.density == 0.4                 # and a nepheloid layer
    doc['scene']['water'] = {'field': {'clouds': [{'center_m': [0, 0, 1], 'radius_m': 1,
                                                   'density': 1}]}}
    field = parse_scenario(doc, 'x').scene.water.field             # a field of its own wins
    assert field.layer is None and len(field.clouds) == 1
    from uw_dataset.config.scene import scene_to_dict
    from uw_dataset.pipeline.scene import scene_fingerprint
    plain = parse_scenario(yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text()), 'x')
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc.setdefault('scene', {})['conditions'] = 'snowfall'
    snowy = parse_scenario(doc, 'x')
    assert scene_fingerprint(snowy) == scene_fingerprint(plain)   # the world is the same
    assert 'marine_snow' not in scene_to_dict(plain.scene)

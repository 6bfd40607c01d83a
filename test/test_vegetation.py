# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Seagrass and kelp (issue 18): seeded blades on the sand whose sway is a function of the
stamp; every rendered depth pixel lies on the static scene or on the blades at that stamp."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.cli.main import main
from uw_dataset.world.vegetation import (blade_mesh, blade_rotations, read_blades,
                                         sway_angle_rad, write_blades)

ROOT = Path(__file__).resolve().parents[1]
# two seagrass patches and one kelp patch in front of the survey's first view
VEGETATION = [{'kind': 'seagrass', 'centers_m': [[4.6, -3.2], [4.0, -1.8]]},
              {'kind': 'kelp', 'centers_m': [[6.5, -1.0]], 'blades_per_m2': 1.0}]


def _survey(root: Path, vegetation: list | None, **sequence) -> Path:
    doc = yaml.safe_load((ROOT / 'config' / 'survey.yaml').read_text())
    doc['sequence'].update(sequence)
    doc['sensors']['cameras'][0]['resolution'] = [160, 90]
    doc['scene'].pop('markers')       # (render --scene-blend would add its plate again)
    if vegetation is not None:
        doc['scene']['vegetation'] = vegetation
    path = root / 'veg.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


def _layout(vegetation: list):
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.config.scene import scene_to_dict
    from uw_dataset.world.scene_layout import build_layout
    return build_layout(scene_to_dict(load_scenario(_survey(Path('/tmp'), vegetation)).scene),
                        3, [np.array([[2.5, -3.0, 3.0], [2.5, 3.0, 3.0]])])


def test_blades_grow_on_sand_clear_of_the_objects_seeded(tmp_path):
    layout = _layout(VEGETATION)
    grass, kelp = layout.vegetation
    assert len(grass) > 1000 and len(kelp) >= 3
    again = _layout(VEGETATION).vegetation[0]
    assert np.array_equal(grass.base_m, again.base_m)
    other = _layout([{**VEGETATION[0], 'seed': 9}]).vegetation[0]
    assert not np.array_equal(grass.base_m[:100], other.base_m[:100])
    ground = layout.field.height(grass.base_m[:, 0], grass.base_m[:, 1])
    assert np.allclose(grass.base_m[:, 2], ground - 0.02)
    assert (layout.field.normal(grass.base_m[:, 0], grass.base_m[:, 1])[:, 2] > 0.836).all()
    for obj in layout.objects:                   # no blade base inside a low object's footprint
        world = np.asarray(layout.meshes[obj.mesh][0]) @ obj.matrix[:3, :3].T + obj.matrix[:3, 3]
        low, high = world.min(0), world.max(0)
        inside = np.all((grass.base_m[:, :2] > low[:2]) & (grass.base_m[:, :2] < high[:2]), 1)
        assert not (inside & (grass.base_m[:, 2] + grass.height_m > low[2])).any(), obj.name


def test_the_sway_is_a_function_of_the_stamp_and_the_csv_holds_it_exactly(tmp_path):
    grass = _layout(VEGETATION[:1]).vegetation[0]
    period = grass.period_s
    assert np.allclose(blade_rotations(grass, 1.3), blade_rotations(grass, 1.3 + period))
    theta = sway_angle_rad(grass, np.linspace(0, period, 1)[0])
    assert np.abs(theta - grass.lean_rad).max() <= grass.sway_rad + 1e-12
    swing = [sway_angle_rad(grass, t) - grass.lean_rad for t in np.linspace(0, period, 41)]
    assert np.isclose(np.max(swing), grass.sway_rad, atol=0.01)
    rest, faces = blade_mesh(grass, None)
    moved, _ = blade_mesh(grass, 1.0)
    per_blade = len(rest) // len(grass)
    # the middle of each blade's foot stays at its base; the tips move by about height x sway
    for mesh in (rest, moved):
        foot = mesh.reshape(len(grass), per_blade, 3)[:, :2].mean(axis=1)
        assert np.allclose(foot, grass.base_m, atol=1e-12)
    tips = np.linalg.norm((moved - rest).reshape(len(grass), per_blade, 3)[:, -1], axis=1)
    assert 0.0 < np.median(tips) < grass.height_m.max() * 2 * np.sin(grass.sway_rad)
    write_blades(tmp_path / 'v.csv', [grass])
    back = read_blades(tmp_path / 'v.csv')[0]
    assert np.array_equal(blade_mesh(back, 2.5)[0], blade_mesh(grass, 2.5)[0])


@pytest.mark.parametrize('vegetation, message', [
    ([{'kind': 'coral'}], 'scene.vegetation[0].kind: must be one of seagrass, kelp'),
    ([{'kind': 'kelp', 'height_m': [3, 1]}], 'scene.vegetation[0].height_m: size range reversed'),
    ([{'kind': 'seagrass', 'blades_per_m2': -2}],
     'scene.vegetation[0].blades_per_m2: must be >= 0'),
    ([{'kind': 'seagrass', 'patches': 100, 'patch_radius_m': [1, 20]}],
     'scene.vegetation[0].blades_per_m2: up to'),
    ([{'kind': 'seagrass', 'patches': 2, 'centers_m': [[0, 0]]}],
     'scene.vegetation[0].patches: 1 centers_m given but patches is 2'),
])
def test_bad_vegetation_is_one_line_and_exit_2(tmp_path, capsys, vegetation, message):
    assert main(['simulate', str(_survey(tmp_path, vegetation)), '-o', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_vegetation_needs_the_procedural_terrain(tmp_path, capsys):
    doc = yaml.safe_load(_survey(tmp_path, VEGETATION).read_text())
    doc['scene']['terrain'] = {'kind': 'none'}
    (tmp_path / 'flat.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 'flat.yaml'), '-o', str(tmp_path / 'o')]) == 2
    assert 'scene.vegetation: vegetation grows on the procedural terrain' in \
        capsys.readouterr().err


@pytest.fixture(scope='module')
def grown(tmp_path_factory) -> Path:
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    root = tmp_path_factory.mktemp('vegetation')
    out = root / 'out'
    assert main(['-q', 'generate', str(_survey(root, VEGETATION, duration_s=0.4)), '-o',
                 str(out), '--preset', 'fast', '--samples', '2']) == 0
    return out


def _world_points(out: Path, row: np.ndarray) -> np.ndarray:
    """The world point of every pixel of a frame's exact depth (the EuRoC export)."""
    import cv2

    from test_render_geometry import _pose
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    fu, fv, cu, cv = read_opencv_yaml(out / 'mav0' / 'cam0' / 'sensor.yaml')['intrinsics']
    depth = cv2.imread(str(out / 'mav0' / 'cam0_depth_exr' / 'data' / f'{int(row[0])}.exr'),
                       cv2.IMREAD_UNCHANGED)
    h, w = depth.shape
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    rays = np.stack([(cols - cu) / fu, (rows - cv) / fv, np.ones((h, w))], 2)
    rotation, position = _pose(row[None, :], 0)
    points = (rays * depth[:, :, None]).reshape(-1, 3)
    return (points[np.isfinite(points).all(1)] @ rotation.T + position)


def test_every_depth_pixel_is_on_the_scene_or_on_the_blades_at_its_stamp(grown):
    """Cycles' depth against the blades of vegetation.csv at the frame's stamp (trimesh)."""
    import trimesh

    from uw_dataset.pipeline.layout import DatasetLayout
    from uw_dataset.render.scene_builder import read_ply
    layout = DatasetLayout(grown)
    vertices, faces, owner = read_ply(layout.scene_mesh)
    kinds = [line.split(',')[2] for line in layout.objects.read_text().splitlines()[1:]]
    static = np.array([kinds[o] != 'vegetation' for o in owner])
    scene = trimesh.Trimesh(vertices, faces[static], process=False)
    blades = list(read_blades(layout.vegetation).values())
    gt = np.loadtxt(grown / 'mav0' / 'cam0' / 'groundtruth.csv', delimiter=',', comments='#')
    explained = []
    for row in gt[[0, -1]]:
        points = _world_points(grown, row)
        off_scene = points[np.abs(trimesh.proximity.signed_distance(scene, points)) > 0.005]
        assert len(off_scene) > 100                  # the frame sees vegetation

        def near(stamp_s):
            mesh = trimesh.util.concatenate([trimesh.Trimesh(*blade_mesh(b, stamp_s),
                                                             process=False) for b in blades])
            return trimesh.proximity.closest_point(mesh, off_scene)[1] < 0.002
        right, wrong = near(row[0] * 1e-9).mean(), near(row[0] * 1e-9 + 1.3).mean()
        explained.append(right)
        # measured: 100 % explained at the frame's stamp, 4-6 % 1.3 s later
        assert right > 0.99 and wrong < 0.3, (right, wrong)
    assert len(explained) == 2


def test_a_frame_rendered_alone_is_the_same_bytes(grown, tmp_path):
    """The sway is a function of the stamp only: the last frame by itself equals its twin."""
    from test_render_snow import _frame_bytes
    reference = _frame_bytes(grown)
    alone = tmp_path / 'alone'
    assert main(['-q', 'simulate', str(_survey(tmp_path, VEGETATION, duration_s=0.4)), '-o',
                 str(alone)]) == 0
    assert main(['-q', 'render', str(alone), '--scene-blend',
                 str(grown / 'scene' / 'scene.blend'),
                 '--preset', 'fast', '--samples', '2', '--shard', '2/3']) == 0
    got = _frame_bytes(alone)
    assert got and len(got) < len(reference) and all(reference[k] == v for k, v in got.items())

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine growth (issue 18): seeded barnacles on the structures, real geometry in scene.ply,
and the OpenCV geometry checks still pass on B images with growth on."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.cli.main import main
from uw_dataset.world import meshes
from uw_dataset.world.growth import mesh_area_m2, scatter_barnacles

ROOT = Path(__file__).resolve().parents[1]
GROWTH = {'on': ['pipe', 'bend', 'flange', 'support', 'pillar', 'arch', 'boulder'],
          'barnacles_per_m2': 40.0,
          'barnacle_radius_m': [0.004, 0.015], 'algae_cover': 0.5}


def test_barnacles_stand_on_the_surface_seeded_and_at_the_density():
    vertices, faces = meshes.icosphere(4)
    vertices = np.asarray(vertices) * 1.5
    faces = np.asarray(faces)
    area = mesh_area_m2(vertices, faces).sum()
    grown = scatter_barnacles(vertices, faces, GROWTH, 7, 3)
    again = scatter_barnacles(vertices, faces, GROWTH, 7, 3)
    other = scatter_barnacles(vertices, faces, GROWTH, 8, 3)
    assert np.array_equal(grown[0], again[0]) and not np.array_equal(grown[0][:50], other[0][:50])
    count = len(grown[0]) // 25                        # 25 vertices a barnacle
    assert abs(count - 40.0 * area) < 4 * np.sqrt(40.0 * area)
    radius = np.linalg.norm(grown[0], axis=1)
    # every vertex between 0.15 r below the (faceted) sphere and 0.65 r above it, plus the
    # lift of a clustered barnacle set in its seed's tangent plane (<= 15 cm: 7.5 mm)
    assert radius.min() > 1.5 * 0.998 - 0.15 * 0.015 - 1e-9
    assert radius.max() < 1.5 + 0.65 * 0.015 + 0.0075
    assert grown[1].max() == len(grown[0]) - 1


def test_growth_objects_follow_their_structure():
    from uw_dataset.world.scene_layout import build_layout
    scene = {'pipeline': {'enabled': True, 'start': [0, 0, 0], 'runs': [2], 'turns': [],
                          'support_height_m': 2.0}, 'growth': {**GROWTH, 'on': ['pipe']}}
    layout = build_layout(scene, 1)
    pipes = {o.name: o for o in layout.objects if o.kind == 'pipe'}
    grown = [o for o in layout.objects if o.kind == 'growth']
    assert sorted(o.name for o in grown) == sorted(f'growth_{n}' for n in pipes)
    for obj in grown:
        assert obj.material == 'barnacle' and obj.mesh in layout.meshes
        assert np.array_equal(obj.matrix, pipes[obj.name.removeprefix('growth_')].matrix)
    plain = build_layout({'pipeline': scene['pipeline']}, 1)
    assert len(plain.objects) == len(layout.objects) - len(grown)


@pytest.mark.parametrize('growth, message', [
    ({'on': ['pipe', 'kelp']}, "scene.growth.on[1]: unknown object kind 'kelp'"),
    ({'on': ['pipe'], 'barnacle_radius_m': [0.02, 0.01]},
     'scene.growth.barnacle_radius_m: size range reversed'),
    ({'on': ['pipe'], 'barnacles_per_m2': -1}, 'scene.growth.barnacles_per_m2: must be >= 0'),
    ({'on': []}, 'scene.growth.on: expected a list of object kinds'),
])
def test_bad_growth_is_one_line_and_exit_2(tmp_path, capsys, growth, message):
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc['scene']['growth'] = growth
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def _survey(tmp_path: Path, growth: dict | None) -> Path:
    """config/survey.yaml's world and start, turning towards the pipeline for 2 s."""
    doc = yaml.safe_load((ROOT / 'config' / 'survey.yaml').read_text())
    doc['sequence'].update(duration_s=2.0)
    doc['waypoints']['poses'][1] = [3.5, -1.0, 3.0, 0, 0.45, 0.9]
    doc['sensors']['lights'] = []            # the checks use B and depth, which lamps do not light
    if growth:
        doc['scene']['growth'] = growth
    name = 'grown' if growth else 'bare'
    (tmp_path / f'{name}.yaml').write_text(yaml.safe_dump(doc))
    return tmp_path / f'{name}.yaml'


@pytest.fixture(scope='module')
def grown(tmp_path_factory) -> Path:
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    root = tmp_path_factory.mktemp('growth')
    out = root / 'out'
    assert main(['-q', 'generate', str(_survey(root, GROWTH)), '-o', str(out), '--preset',
                 'fast', '--samples', '4']) == 0
    return out


def test_the_scene_mesh_holds_the_barnacles(grown, tmp_path):
    import trimesh

    from uw_dataset.pipeline.layout import DatasetLayout
    layout = DatasetLayout(grown)
    objects = layout.objects.read_text().splitlines()
    kinds = [line.split(',')[2] for line in objects[1:]]
    assert kinds.count('growth') == sum(kinds.count(k) for k in GROWTH['on']) > 0
    bare = tmp_path / 'bare'
    assert main(['-q', 'scene', str(_survey(tmp_path, None)), '-o', str(bare)]) == 0
    with_growth = trimesh.load(layout.scene_mesh, force='mesh', process=False).faces
    without = trimesh.load(DatasetLayout(bare).scene_mesh, force='mesh', process=False).faces
    assert len(with_growth) - len(without) > 10000       # 40 triangles a barnacle


def _essential_rotation_error_deg(k, images, r1, r2) -> float:
    """Rotation error of OpenCV's essential matrix between two B images (SIFT, MAGSAC++)."""
    import cv2

    from uw_dataset.base.rotations import rotation_angle_rad
    sift = cv2.SIFT_create(contrastThreshold=0.01)     # rendered B: low contrast
    (kp1, d1), (kp2, d2) = [sift.detectAndCompute(img, None) for img in images]
    pairs = cv2.BFMatcher().knnMatch(d1, d2, k=2)
    matches = [m for m, n in pairs if m.distance < 0.7 * n.distance]
    p1 = np.float64([kp1[m.queryIdx].pt for m in matches])
    p2 = np.float64([kp2[m.trainIdx].pt for m in matches])
    e, inliers = cv2.findEssentialMat(p1, p2, k, method=cv2.USAC_MAGSAC, prob=0.9999,
                                      threshold=0.5)
    _, r_21, _, _ = cv2.recoverPose(e, p1, p2, k, mask=inliers)
    return float(np.degrees(rotation_angle_rad(r2.T @ r1, r_21)))


def _depth_error(k, depth, r1, t1, r2, t2) -> float:
    """Median relative error of frame 1's depth reprojected into frame 2 (its depth)."""
    h, w = depth[0].shape
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    rays = np.stack([(cols - k[0, 2]) / k[0, 0], (rows - k[1, 2]) / k[1, 1], np.ones((h, w))], 2)
    cam2 = (t1 + (np.nan_to_num(rays * depth[0][:, :, None])) @ r1.T - t2) @ r2
    u = np.round(k[0, 0] * cam2[:, :, 0] / cam2[:, :, 2] + k[0, 2]).astype(int)
    v = np.round(k[1, 1] * cam2[:, :, 1] / cam2[:, :, 2] + k[1, 2]).astype(int)
    inside = (u >= 0) & (u < w) & (v >= 0) & (v < h) & np.isfinite(depth[0])
    seen = np.full((h, w), np.nan)
    seen[inside] = depth[1][v[inside], u[inside]]
    both = inside & np.isfinite(seen)              # frame 2 sees a surface there too
    assert both.mean() > 0.5
    return float(np.median(np.abs(cam2[:, :, 2][both] - seen[both]) / seen[both]))


def test_geometry_checks_pass_on_b_images_with_growth(grown):
    """test_render_geometry's checks on the fouled world's B images.

    Depth reprojection (frame i to i + 2) is exact. The essential matrix needs a wider
    baseline at 320 x 180 (few features on sand): frame i to i + 4, MAGSAC++ (measured
    median 0.25 deg, max 0.39 deg; RANSAC from i to i + 2: 0.77 deg, docs/realism.md).
    """
    import cv2

    from test_render_geometry import _pose
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    gt = np.loadtxt(grown / 'mav0' / 'cam0' / 'groundtruth.csv', delimiter=',', comments='#')
    fu, fv, cu, cv = read_opencv_yaml(grown / 'mav0' / 'cam0' / 'sensor.yaml')['intrinsics']
    k = np.array([[fu, 0, cu], [0, fv, cv], [0, 0, 1.0]])
    read = lambda folder, n, ext: cv2.imread(  # noqa: E731
        str(grown / 'mav0' / folder / 'data' / f'{int(gt[n, 0])}.{ext}'), cv2.IMREAD_UNCHANGED)
    rotation, depth = [], []
    for i in range(2, 9):
        (r1, t1), (r2, t2) = _pose(gt, i), _pose(gt, i + 2)
        depth.append(_depth_error(k, [read('cam0_depth_exr', n, 'exr') for n in (i, i + 2)],
                                  r1, t1, r2, t2))
    for i in range(2, 7):
        images = [cv2.cvtColor(read('cam0_uniform', n, 'png'), cv2.COLOR_BGR2GRAY)
                  for n in (i, i + 4)]
        rotation.append(_essential_rotation_error_deg(k, images, _pose(gt, i)[0],
                                                      _pose(gt, i + 4)[0]))
    assert max(depth) < 0.01, depth
    assert np.median(rotation) < 0.5, rotation

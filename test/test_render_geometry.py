# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Geometric consistency of rendered frames, checked with OpenCV (issue 6).

* the essential matrix between consecutive uniformly lit (B) frames recovers the
  ground-truth relative rotation within 0.5 degrees (384x216: measured 0.13-0.35 deg for
  turns of 2.5-4.5 deg);
* the depth of frame i, reprojected into frame i+1 with our intrinsics and
  ground-truth poses, matches frame i+1's depth (median relative error < 1 %) and
  its colour (uniformly lit images: median difference a fraction of the unwarped one).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import render_dataset, scenario
from uw_dataset.base.rotations import quaternion_wxyz_matrix, rotation_angle_rad

cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

TEXTURED_ROOM = '''
import bpy, sys
bpy.ops.wm.read_factory_settings(use_empty=True)
from uw_dataset.render.materials import use_nodes
mat = bpy.data.materials.new('speckle'); use_nodes(mat)
tree = mat.node_tree; bsdf = tree.nodes['Principled BSDF']
noise = tree.nodes.new('ShaderNodeTexNoise'); noise.inputs['Scale'].default_value = 30.0
noise.inputs['Detail'].default_value = 15.0
ramp = tree.nodes.new('ShaderNodeValToRGB')
ramp.color_ramp.elements[0].position = 0.45; ramp.color_ramp.elements[1].position = 0.55
tree.links.new(noise.outputs['Fac'], ramp.inputs['Fac'])
tree.links.new(ramp.outputs['Color'], bsdf.inputs['Base Color'])
for loc, rot in (((8, 0, 0), (0, 1.5708, 0)), ((0, 6, 0), (1.5708, 0, 0)),
                 ((0, -6, 0), (1.5708, 0, 0)), ((0, 0, -3), (0, 0, 0)), ((0, 0, 4), (0, 0, 0))):
    bpy.ops.mesh.primitive_plane_add(size=20, location=loc, rotation=rot)
    bpy.context.object.data.materials.append(mat)
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])
'''


@pytest.fixture(scope='module')
def frames(tmp_path_factory) -> tuple[Path, np.ndarray, list]:
    root = tmp_path_factory.mktemp('geometry')
    # a far target saturates the torque: the vehicle turns fast within a few frames
    sc = scenario([[0, 0, 0, 0, 0, 0], [20, 5, 2, 30.0, -30.0, 100.0]], duration_s=0.9,
                  threshold=0.0, extra={'sensors': {'cameras': [{'resolution': [384, 216]}],
                                                    'lights': []}})   # B and depth only
    out = render_dataset(root, sc, TEXTURED_ROOM, 4)
    gt = np.loadtxt(out / 'mav0' / 'cam0' / 'groundtruth.csv', delimiter=',', comments='#')
    return out, sc.vehicles[0].sensors.cameras[0].camera_matrix, gt


def _pose(gt: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    return quaternion_wxyz_matrix(gt[k, 4:8]), gt[k, 1:4]


@pytest.mark.parametrize('i', [5, 6, 7, 8])
def test_essential_matrix_recovers_the_relative_rotation(frames, i):
    out, k, gt = frames
    images = [cv2.imread(str(out / 'mav0' / 'cam0_uniform' / 'data' / f'{int(gt[j, 0])}.png'),
                         cv2.IMREAD_GRAYSCALE) for j in (i, i + 1)]
    sift = cv2.SIFT_create()
    (kp1, d1), (kp2, d2) = [sift.detectAndCompute(img, None) for img in images]
    pairs = cv2.BFMatcher().knnMatch(d1, d2, k=2)
    matches = [m for m, n in pairs if m.distance < 0.7 * n.distance]
    assert len(matches) > 50
    p1 = np.float64([kp1[m.queryIdx].pt for m in matches])
    p2 = np.float64([kp2[m.trainIdx].pt for m in matches])
    e, inliers = cv2.findEssentialMat(p1, p2, k, method=cv2.RANSAC, prob=0.999, threshold=0.5)
    _, r_21, _, _ = cv2.recoverPose(e, p1, p2, k, mask=inliers)
    (r1, _), (r2, _) = _pose(gt, i), _pose(gt, i + 1)
    truth = r2.T @ r1                      # maps frame-i camera coordinates into frame i+1
    angle = np.degrees(rotation_angle_rad(truth, r_21))
    moved = np.degrees(rotation_angle_rad(r1, r2))
    assert moved > 1.0                     # the frames really are rotated
    assert angle < 0.5 and angle < moved / 4, (angle, moved)


def test_depth_reprojects_into_the_next_frame(frames):
    out, k, gt = frames
    i = 7
    depth = [cv2.imread(str(out / 'mav0' / 'cam0_depth_exr' / 'data' / f'{int(gt[j, 0])}.exr'),
                        cv2.IMREAD_UNCHANGED) for j in (i, i + 1)]
    (r1, t1), (r2, t2) = _pose(gt, i), _pose(gt, i + 1)
    h, w = depth[0].shape
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    rays = np.stack([(cols - k[0, 2]) / k[0, 0], (rows - k[1, 2]) / k[1, 1], np.ones((h, w))], 2)
    world = t1 + (rays * depth[0][:, :, None]) @ r1.T
    cam2 = (world - t2) @ r2
    u = k[0, 0] * cam2[:, :, 0] / cam2[:, :, 2] + k[0, 2]
    v = k[1, 1] * cam2[:, :, 1] / cam2[:, :, 2] + k[1, 2]
    ui, vi = np.round(u).astype(int), np.round(v).astype(int)
    inside = (ui >= 0) & (ui < w) & (vi >= 0) & (vi < h) & np.isfinite(depth[0])
    assert inside.mean() > 0.5
    predicted = cam2[:, :, 2][inside]
    observed = depth[1][vi[inside], ui[inside]]
    relative = np.abs(predicted - observed) / observed
    assert np.median(relative) < 0.01, np.median(relative)


def test_colour_reprojects_into_the_next_frame(frames):
    """Frame i's uniformly lit colours, moved into frame i+1 by its depth and the poses."""
    out, k, gt = frames
    i = 7
    read = lambda folder, j, ext: cv2.imread(  # noqa: E731
        str(out / 'mav0' / folder / 'data' / f'{int(gt[j, 0])}.{ext}'), cv2.IMREAD_UNCHANGED)
    depth = read('cam0_depth_exr', i, 'exr')
    colour = [read('cam0_uniform', j, 'png').astype(np.float32) for j in (i, i + 1)]
    (r1, t1), (r2, t2) = _pose(gt, i), _pose(gt, i + 1)
    h, w = depth.shape
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    rays = np.stack([(cols - k[0, 2]) / k[0, 0], (rows - k[1, 2]) / k[1, 1], np.ones((h, w))], 2)
    cam2 = (t1 + (rays * depth[:, :, None]) @ r1.T - t2) @ r2
    u = (k[0, 0] * cam2[:, :, 0] / cam2[:, :, 2] + k[0, 2]).astype(np.float32)
    v = (k[1, 1] * cam2[:, :, 1] / cam2[:, :, 2] + k[1, 2]).astype(np.float32)
    warped = cv2.remap(colour[1], u, v, cv2.INTER_LINEAR, borderValue=np.nan)
    inside = np.isfinite(warped).all(axis=2) & np.isfinite(depth)
    inside[:8], inside[-8:], inside[:, :8], inside[:, -8:] = False, False, False, False
    assert inside.mean() > 0.5
    error = np.abs(warped - colour[0]).mean(axis=2)[inside]
    unwarped = np.abs(colour[1] - colour[0]).mean(axis=2)[inside]     # no motion model
    print('colour reprojection: median |diff|', np.median(error), 'without the poses',
          np.median(unwarped))
    assert np.median(error) < 6.0                   # 8-bit levels, textured surfaces
    assert np.median(error) < np.median(unwarped) / 3

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine snow and the shadow mask seen through housing ports: both follow the ports' rays.

A flat-port camera (cam0), a decentred-dome camera (cam1) and a bare one (cam2) on the
same mount, 160x120, in dense snow lit by the vehicle's lamp; the lamp's shadow of the
sphere falls on the wall. The particles are real geometry in front of the glass, so
Cycles refracts them in A like everything else; the snow mask H and the first-hit
depth I are cast along the ports' exact rays (core/port.py). Checked: every listed
particle big enough to cover its nearest pixel centre is in the mask where the port's
rays put its centre (core.port.project), which the pinhole misses for many of them
behind the flat port; off the mask the first hit is the surface; nothing is listed in
the housing (nearer than the port's glass); and the mask's pixels are the bright ones
of A (Cycles' image agrees with the cast). The shadow mask E behind a port is the lit
fraction at each pixel's hit point: the bare camera's E where that point projects.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from helpers import render_dataset, scenario
from test_render_worker import BUILD_SCENE

os.environ.setdefault('OPENCV_IO_ENABLE_OPENEXR', '1')
cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

SNOW = {'density_per_m3': 400, 'radius_m': [0.003, 0.03], 'size_exponent': 1.5,
        'first_hit_depth': True}
CAMERAS = [{'name': 'cam0', 'number': 0, 'resolution': [160, 120], 'rate_hz': 4.0,
            'port': {'type': 'flat', 'thickness_m': 0.012, 'air_gap_m': 0.015}},
           {'name': 'cam1', 'number': 1, 'resolution': [160, 120], 'rate_hz': 4.0,
            'port': {'type': 'dome', 'radius_m': 0.05, 'thickness_m': 0.008,
                     'decentring_m': [0.0, 0.0, 0.01]}},
           {'name': 'cam2', 'number': 2, 'resolution': [160, 120], 'rate_hz': 4.0}]
# the first lights the near particles, the second casts the sphere's shadow on the wall
LIGHTS = [{'name': 'light0', 'power_w': 60, 'mount': {'translation_m': [0.2, 0.3, 0.0]}},
          {'name': 'light1', 'power_w': 60, 'mount': {'translation_m': [0.2, -1.2, 0.8]}}]


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    sc = scenario([[0] * 6, [0.3, 0.1, 0, 0, 0, 0.2]], duration_s=0.2,
                  extra={'sensors': {'cameras': CAMERAS, 'lights': LIGHTS},
                         'scene': {'marine_snow': SNOW}})
    return render_dataset(tmp_path_factory.mktemp('port_snow'), sc, BUILD_SCENE, 2)


def _frames(out: Path, index: int):
    """Yield (camera, stamp, rotation, position, mask, particle rows) per frame."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.io.euroc import read_camera_ground_truth
    cam = load_scenario(out / 'scenario.resolved.yaml').vehicles[0].sensors.cameras[index]
    stamps, rotations, positions = read_camera_ground_truth(out / 'mav0' / cam.name)
    rows = np.loadtxt(out / 'mav0' / f'{cam.name}_snow' / 'particles.csv', delimiter=',',
                      usecols=(0, 3, 4, 5, 6, 7, 8, 9), comments='#', ndmin=2)
    for stamp, r_wc, p_wc in zip(stamps, rotations, positions):
        mask = cv2.imread(str(out / 'mav0' / f'{cam.name}_snow' / 'data' / f'{int(stamp)}.png'),
                          cv2.IMREAD_UNCHANGED) > 0
        yield cam, int(stamp), r_wc, p_wc, mask, rows[rows[:, 0] == stamp, 1:]


@pytest.mark.parametrize('index', [0, 1])
def test_the_mask_holds_the_particles_where_the_ports_rays_put_them(dataset, index):
    from uw_dataset.core.port import project, water_field
    hits = pinhole_hits = total = 0
    for cam, _, r_wc, p_wc, mask, rows in _frames(dataset, index):
        assert 0.0 < mask.mean() < 0.5
        optical = (rows[:, :3] - p_wc) @ r_wc
        uv = project(cam.port, cam.intrinsics, optical)
        assert np.allclose(uv, rows[:, 5:7], atol=2e-3)              # the listed pixels
        pinhole = (optical / optical[:, 2:]) @ cam.camera_matrix.T
        # the particle's inner disc covers the nearest pixel centre (magnified by the
        # port's focal length: the best fit's)
        scale = 1.333 if cam.port.type == 'flat' else 1.0
        big = scale * cam.intrinsics[0] * rows[:, 4] / optical[:, 2] > 1.0
        for points, counter in ((uv, 'port'), (pinhole[:, :2], 'pinhole')):
            col, row = np.round(points[big]).astype(int).T
            inside = (col >= 0) & (col < 160) & (row >= 0) & (row < 120)
            found = int(mask[row[inside], col[inside]].sum())
            if counter == 'port':
                hits, total = hits + found, total + int(big.sum())
            else:
                pinhole_hits += found
        _, reach = water_field(cam.port, cam.intrinsics, cam.resolution)
        assert np.all(np.linalg.norm(optical, axis=1) - rows[:, 3] > reach)   # not in the housing
    assert total >= 20, total
    assert hits / total >= 0.97, (hits, total)
    if index == 0:                                   # the flat port magnifies by ~1.33
        assert pinhole_hits / total < 0.8, (pinhole_hits, total)


@pytest.mark.parametrize('index', [0, 1])
def test_first_hit_depth_and_the_image_agree_with_the_mask(dataset, index):
    for cam, stamp, _, _, mask, _ in _frames(dataset, index):
        mav = dataset / 'mav0'
        first = cv2.imread(str(mav / f'{cam.name}_snow_depth_exr' / 'data' / f'{stamp}.exr'),
                           cv2.IMREAD_UNCHANGED)
        surface = cv2.imread(str(mav / f'{cam.name}_depth_exr' / 'data' / f'{stamp}.exr'),
                             cv2.IMREAD_UNCHANGED)
        assert np.array_equal(np.isnan(first[~mask]), np.isnan(surface[~mask]))
        off = ~mask & np.isfinite(surface)
        assert np.allclose(first[off], surface[off], rtol=1e-6)
        on = mask & np.isfinite(surface)
        assert np.all(first[on] < surface[on])                       # the snow is in front
        image = cv2.imread(str(mav / cam.name / 'data' / f'{stamp}.png'),
                           cv2.IMREAD_GRAYSCALE).astype(float)
        # lit particles in A: brighter where the cast says, less so a few pixels off
        ratio = image[mask].mean() / image[~mask].mean()
        shifted = np.roll(mask, (3, 3), axis=(0, 1))
        assert ratio > 1.2 and ratio > image[shifted].mean() / image[~shifted].mean() + 0.2


@pytest.mark.parametrize('index', [0, 1])
def test_the_shadow_mask_is_the_lit_fraction_where_the_ports_rays_hit(dataset, index):
    from uw_dataset.config.scenario import load_scenario
    cams = load_scenario(dataset / 'scenario.resolved.yaml').vehicles[0].sensors.cameras
    cam, bare = cams[index], cams[2]
    mav = dataset / 'mav0'
    origin = np.load(mav / cam.name / 'rays_origin.npy').astype(float)
    direction = np.load(mav / cam.name / 'rays_direction.npy').astype(float)
    stamp = (mav / cam.name / 'data.csv').read_text().splitlines()[1].split(',')[0]

    def image(folder: str) -> np.ndarray:
        return cv2.imread(str(mav / folder / 'data' / f'{stamp}.exr'), cv2.IMREAD_UNCHANGED)
    depth, shadow = image(f'{cam.name}_depth_exr'), image(f'{cam.name}_shadow_exr')
    reference = image('cam2_shadow_exr')
    # the hit point along each pixel's ray (z-depth), seen by the bare camera (same pose)
    t = (depth - origin[..., 2]) / direction[..., 2]
    points = origin + t[..., None] * direction
    col = np.round(bare.intrinsics[0] * points[..., 0] / points[..., 2] + bare.intrinsics[2])
    row = np.round(bare.intrinsics[1] * points[..., 1] / points[..., 2] + bare.intrinsics[3])
    ok = np.isfinite(col) & np.isfinite(row) & np.isfinite(shadow)
    ok &= (col >= 0) & (col < 160) & (row >= 0) & (row < 120)
    expected = reference[row[ok].astype(int), col[ok].astype(int)]
    both = np.isfinite(expected)
    assert both.sum() > 0.5 * shadow.size
    assert 0.01 < np.mean(expected[both] < 0.9) < 0.9   # a shadow in view (~300 pixels)
    port, bare_e = shadow[ok][both], expected[both]
    dark = (port < 0.9) | (bare_e < 0.9)                 # in either's shadow or penumbra
    # the same points in shadow (the dome's E is a render of another size: its 16-sample
    # penumbra noise differs; the flat port's is the bare camera's to float precision)
    assert np.mean((port[dark] < 0.5) == (bare_e[dark] < 0.5)) > 0.9
    assert np.median(np.abs(port[dark] - bare_e[dark])) < 0.1

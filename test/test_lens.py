# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Lens models against OpenCV's, their inverse, the keys' checks, vignetting, the remap."""
from __future__ import annotations

import numpy as np
import pytest

from helpers import scenario
from uw_dataset.base.lens import distort, undistort
from uw_dataset.errors import ConfigError

cv2 = pytest.importorskip('cv2')
RADTAN = (-0.28, 0.07, 0.002, -0.0015)
FISHEYE = (-0.02, 0.004, 0.001, -0.0005)


def _points(n: int = 500) -> np.ndarray:
    rng = np.random.default_rng(4)
    return np.column_stack([rng.uniform(-0.8, 0.8, (n, 2)), np.ones(n)])


def test_radtan_is_opencvs_default_model():
    p = _points()
    k = np.eye(3)
    ours = np.column_stack(distort('radtan', RADTAN, p[:, 0], p[:, 1]))
    theirs, _ = cv2.projectPoints(p, np.zeros(3), np.zeros(3), k, np.array(RADTAN))
    np.testing.assert_allclose(ours, theirs.reshape(-1, 2), atol=1e-12)


def test_equidistant_is_opencvs_fisheye_model():
    p = _points()
    ours = np.column_stack(distort('equidistant', FISHEYE, p[:, 0], p[:, 1]))
    theirs, _ = cv2.fisheye.projectPoints(p.reshape(-1, 1, 3), np.zeros(3), np.zeros(3),
                                          np.eye(3), np.array(FISHEYE))
    np.testing.assert_allclose(ours, theirs.reshape(-1, 2), atol=1e-12)


@pytest.mark.parametrize('model, coefficients', [('radtan', RADTAN), ('equidistant', FISHEYE)])
def test_undistort_inverts_the_model(model, coefficients):
    p = _points()
    xd, yd = distort(model, coefficients, p[:, 0], p[:, 1])
    x, y, residual = undistort(model, coefficients, xd, yd)
    assert residual.max() < 1e-12
    np.testing.assert_allclose(np.column_stack([x, y]), p[:, :2], atol=1e-9)


def _camera(**keys):
    return scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], extra={'sensors': {'cameras': [
        {'name': 'cam0', 'resolution': [640, 360], **keys}]}}).vehicles[0].sensors.cameras[0]


@pytest.mark.parametrize('keys, message', [
    ({'distortion': {'coefficients': [-0.6, 0, 0, 0]}},
     r'distortion\.coefficients: \[-0\.6, 0\.0, 0\.0, 0\.0\]: no ray .* folds'),
    ({'distortion': {'coefficients': [0.3, -0.5, 0, 0]}}, 'fold'),
    ({'distortion': {'model': 'equidistant', 'coefficients': [-0.3, 0, 0, 0]}}, 'fold'),
    ({'distortion': {'model': 'equidistant', 'coefficients': [0.0, 0, 0, 0]},
      'lens_mm': 2.56}, r'reaches 8\d\.\d deg off axis; a perspective render reaches at most 80'),
    ({'distortion': {'model': 'kannala'}}, 'distortion.model'),
    ({'distortion': {'coefficients': [0.1, 0.0]}}, 'distortion.coefficients'),
    ({'distortion': {}, 'readout_s': 0.01}, 'rolling shutter'),
    ({'vignetting': {'coefficients': [0.5, 0, 0]}},
     r'vignetting\.coefficients: \[0\.5, 0\.0, 0\.0\] scale the light by 1\.\d+ .*must be in'),
    ({'vignetting': {'coefficients': [-2.0, 0, 0]}}, 'scale the light by -'),
])
def test_bad_lens_keys_name_the_field(keys, message):
    with pytest.raises(ConfigError, match=message):
        _camera(**keys)


def test_render_is_padded_to_hold_every_ray():
    cam = _camera(distortion={'coefficients': list(RADTAN)})
    assert cam.render_resolution[0] > 640 and cam.render_resolution[1] > 360
    assert all((r - s) % 2 == 0 for r, s in zip(cam.render_resolution, cam.resolution))
    assert cam.render_sensor_width_mm / cam.render_resolution[0] == \
        pytest.approx(cam.sensor_width_mm / 640)               # the same focal length in px
    assert cam.lens_model == ('radtan', RADTAN)
    assert _camera().render_resolution == (640, 360) and _camera().lens_model[1] == (0.0,) * 4


def test_remap_samples_the_render_at_the_undistorted_rays():
    from uw_dataset.pipeline.lens_remap import lens_remap
    cam = _camera(distortion={'coefficients': list(RADTAN)}, vignetting={'cos4': True})
    remap = lens_remap(cam)
    width, height = cam.render_resolution
    fx, fy, cx, cy = cam.intrinsics
    # a render whose value is its own column: the camera's pixel reads the ray's column
    render = np.tile(np.arange(width, dtype=np.float32), (height, 1))
    cols = remap.nearest(render)
    u, v = np.meshgrid(np.arange(640.0), np.arange(360.0))
    x, y, _ = undistort('radtan', RADTAN, (u - cx) / fx, (v - cy) / fy)
    assert np.abs(cols - (fx * x + (width - 1) / 2)).max() <= 0.5
    light = remap.light(np.dstack([render] * 3))
    np.testing.assert_allclose(light[:, :, 0] / remap.light_factor, fx * x + (width - 1) / 2,
                               atol=1e-3)
    np.testing.assert_allclose(remap.light_factor, 1 / (1 + x * x + y * y) ** 2, rtol=1e-6)
    # the particles' projection is the model: a render pixel at a camera pixel's ray
    pu, pv = remap.project(fx * x[10, 20] + (width - 1) / 2, fy * y[10, 20] + (height - 1) / 2)
    assert (pu, pv) == (pytest.approx(20, abs=1e-6), pytest.approx(10, abs=1e-6))


def test_lens_keys_round_trip_through_the_resolved_scenario():
    import yaml

    from uw_dataset.config.scenario import dump_scenario_yaml, parse_scenario
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], extra={'sensors': {'cameras': [
        {'name': 'cam0', 'distortion': {'model': 'equidistant', 'coefficients': list(FISHEYE)},
         'vignetting': {'coefficients': [-0.1, 0, 0]}}]}})
    again = parse_scenario(yaml.safe_load(dump_scenario_yaml(sc)), '<dump>')
    assert again.vehicles[0].sensors.cameras[0] == sc.vehicles[0].sensors.cameras[0]

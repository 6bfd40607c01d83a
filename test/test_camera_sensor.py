# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The image sensor model: RGGB RAW, noise, photon transfer, auto-exposure, keys.

The photon-transfer fit is the standard one (EMVA 1288): two frames of the same light,
var((a - b) / sqrt 2) against the mean above black over patches; slope = conversion
gain K (DN/e-), intercept = K^2 read_noise^2 + 1/12. The rendered case is in
test_render_sensor.py.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from helpers import scenario
from uw_dataset.config.camera_sensor import SensorNoise
from uw_dataset.core.camera_sensor import (AutoExposure, CameraSensor, SensorSettings,
                                           bayer_mosaic, demosaic_8bit, raw_level)

NOISE = SensorNoise(sensitivity_e_per_s=1e5, gain=4.0, read_noise_e=3.0, prnu=0.0,
                    dsnu_e_s=0.0, dark_current_e_s=0.0)


def photon_transfer(pairs: list[tuple[np.ndarray, np.ndarray]], black: float,
                    white: float = 4095, patch: int = 8) -> tuple[float, float]:
    """Return (conversion gain DN/e-, read noise e-) from pairs of RAWs of the same light.

    Each pair (e.g. one exposure time each, as EMVA 1288 sweeps the signal) gives the
    patch x patch blocks of each channel of the RGGB mosaic: their mean above black and
    the variance of (a - b) / sqrt 2; blocks touching the white level are left out. The
    line var = K mean + K^2 read^2 + 1/12 is fitted weighted by each variance's size.
    """
    means, variances = [], []
    for a, b in pairs:
        for dy, dx in ((0, 0), (0, 1), (1, 0), (1, 1)):
            ca, cb = (x[dy::2, dx::2].astype(np.float64) for x in (a, b))
            h, w = (s // patch * patch for s in ca.shape)
            blocks = [x[:h, :w].reshape(h // patch, patch, w // patch, patch).swapaxes(1, 2)
                      .reshape(-1, patch * patch) for x in (ca, cb)]
            full = np.maximum(blocks[0].max(axis=1), blocks[1].max(axis=1)) >= white
            means.append(((blocks[0] + blocks[1]) / 2).mean(axis=1)[~full] - black)
            variances.append(((blocks[0] - blocks[1]) / np.sqrt(2)).var(axis=1, ddof=1)[~full])
    mean, var = np.concatenate(means), np.concatenate(variances)
    slope, intercept = np.polyfit(mean, var, 1)
    for _ in range(3):
        predicted = np.maximum(slope * mean + intercept, 1.0)
        slope, intercept = np.polyfit(mean, var, 1, w=1.0 / predicted)
    return float(slope), float(np.sqrt(max(intercept - 1 / 12, 0.0)) / slope)


def _ramp(h: int = 240, w: int = 320) -> np.ndarray:
    """Scene-linear light from dark to ~80 % of the ADC at 10 ms (gain 4), mostly dark.

    Mostly dark so that the read-noise intercept is well determined (as in EMVA 1288).
    """
    x = np.linspace(0.0, 1.0, w)[None, :, None] * np.linspace(0.2, 1.0, h)[:, None, None]
    return np.repeat(x ** 2 * 2.0, 3, axis=2).astype(np.float32)


def test_bayer_mosaic_is_rggb_and_opencv_demosaics_it() -> None:
    rgb = np.zeros((4, 6, 3))
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 1.0, 2.0, 3.0
    m = bayer_mosaic(rgb)
    assert m[0, 0] == 1.0 and m[0, 1] == 2.0 and m[1, 0] == 2.0 and m[1, 1] == 3.0
    flat = SensorNoise()
    raw = np.zeros((6, 6), np.uint16)
    raw[0::2, 0::2] = flat.white_level_dn           # only the red sites lit
    rgb8 = demosaic_8bit(raw, flat)
    assert rgb8[2, 2, 0] == 255 and rgb8[2, 2, 1] == 0 and rgb8[2, 2, 2] == 0


def test_frames_are_pure_functions_of_seed_camera_and_index() -> None:
    light, s = _ramp(), SensorSettings(0.01, 4.0)
    one = CameraSensor(NOISE, 0.01, 7, '0', 'cam0')
    again = CameraSensor(NOISE, 0.01, 7, '0', 'cam0')
    assert np.array_equal(one.expose(light, 3, s), again.expose(light, 3, s))
    assert not np.array_equal(one.expose(light, 3, s), one.expose(light, 4, s))
    assert not np.array_equal(one.expose(light, 3, s),
                              CameraSensor(NOISE, 0.01, 7, '0', 'cam1').expose(light, 3, s))


def test_photon_transfer_recovers_gain_and_read_noise() -> None:
    sensor = CameraSensor(NOISE, 0.01, 1, '0', 'cam0')
    s = SensorSettings(0.01, NOISE.gain)
    a, b = sensor.expose(_ramp(), 0, s), sensor.expose(_ramp(), 1, s)
    gain, read = photon_transfer([(a, b)], NOISE.black_level_dn)
    assert gain == pytest.approx(NOISE.conversion_gain_dn_per_e(), rel=0.05)
    assert read == pytest.approx(NOISE.read_noise_e, rel=0.05)


def test_fixed_pattern_is_the_same_in_every_frame() -> None:
    noise = dataclasses.replace(NOISE, prnu=0.05, read_noise_e=0.0)
    sensor = CameraSensor(noise, 0.01, 1, '0', 'cam0')
    flat = np.full((200, 200, 3), 2.0, np.float32)
    frames = [sensor.expose(flat, k, SensorSettings(0.01, 4.0)).astype(float) for k in range(8)]
    pattern = [f[0::2, 1::2] - np.mean(f[0::2, 1::2]) for f in frames[:2]]
    # the 5 % PRNU (~160 DN) dominates the shot noise (~73 DN): frames correlate
    assert np.corrcoef(pattern[0].ravel(), pattern[1].ravel())[0, 1] > 0.7
    green = np.mean(frames, axis=0)[0::2, 1::2] - noise.black_level_dn
    assert np.std(green) / np.mean(green) == pytest.approx(0.05, rel=0.1)


def test_auto_exposure_settles_on_the_target_level() -> None:
    noise = dataclasses.replace(NOISE, gain=1.0, auto_exposure=True, max_gain=8.0)
    sensor = CameraSensor(noise, 0.02, 1, '0', 'cam0')
    auto = AutoExposure(noise, 0.02)
    dark = _ramp() * 0.5                   # needs more than the longest exposure at gain 1
    levels, settings = [], []
    for k in range(12):
        settings.append(auto.settings)
        raw = sensor.expose(dark, k, auto.settings)
        levels.append(raw_level(raw, noise))
        auto.update(levels[-1])
    assert settings[0] == SensorSettings(0.02, 1.0)           # frame 0: longest, lowest gain
    assert levels[-1] == pytest.approx(noise.target_level, rel=0.05)
    assert settings[-1].exposure_s == 0.02 and settings[-1].gain > 1.0   # time first, then gain
    bright = _ramp() * 5.0
    for k in range(12, 30):
        raw = sensor.expose(bright, k, auto.settings)
        auto.update(raw_level(raw, noise))
    assert auto.settings.gain == 1.0 and auto.settings.exposure_s < 0.02  # gain first, then time
    assert raw_level(sensor.expose(bright, 30, auto.settings), noise) == \
        pytest.approx(noise.target_level, rel=0.05)


@pytest.mark.parametrize('camera, message', [
    ({'noise': {}}, "sensors.cameras[0].noise: needs the camera's exposure_s > 0"),
    ({'exposure_s': 0.01, 'noise': {'bit_depth': 20}}, 'noise.bit_depth: must be <= 16'),
    ({'exposure_s': 0.01, 'noise': {'gain': 0.5}}, 'noise.gain: must be >= 1'),
    ({'exposure_s': 0.01, 'noise': {'black_level_dn': 600, 'bit_depth': 10}},
     'noise.black_level_dn: 600 DN is not below half'),
    ({'exposure_s': 0.01, 'noise': {'gain': 4, 'max_gain': 2}}, 'noise.max_gain: 2 is below'),
    ({'exposure_s': 0.01, 'noise': {'min_exposure_s': 0.02}}, 'noise.min_exposure_s:'),
    ({'exposure_s': 0.01, 'noise': {'gian': 2}}, 'noise.gian'),
])
def test_bad_noise_keys_name_the_field(camera, message) -> None:
    from uw_dataset.errors import ConfigError
    with pytest.raises(ConfigError, match=message.replace('[', r'\[').replace(']', r'\]')):
        scenario([[0] * 6, [1, 0, 0, 0, 0, 0]],
                 extra={'sensors': {'cameras': [{'name': 'cam0', **camera}]}})


def test_noise_round_trips_through_the_resolved_scenario() -> None:
    from uw_dataset.config.scenario import dump_scenario_yaml, parse_scenario
    import yaml
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], extra={'sensors': {'cameras': [
        {'name': 'cam0', 'exposure_s': 0.01, 'noise': {'gain': 2, 'auto_exposure': True}}]}})
    again = parse_scenario(yaml.safe_load(dump_scenario_yaml(sc)), '<dump>')
    noise = sc.vehicles[0].sensors.cameras[0].noise
    assert again.vehicles[0].sensors.cameras[0].noise == noise
    assert noise.gain == 2 and noise.auto_exposure and noise.bit_depth == 12

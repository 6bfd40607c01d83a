# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""PSNR against noisy references (the render benchmark's quality measure)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
from image_quality import band_pass, psnr_db, ReferenceSet  # noqa: E402 (tools/)


def _scene(rng):
    y, x = np.mgrid[0:180, 0:320] / 320.0
    return np.clip(np.stack([0.2 + 0.3 * x, 0.4 * y, 0.1 + 0.1 * np.sin(20 * x)], -1), 0, 1)


def test_corrected_psnr_recovers_the_error_against_the_noise_free_image():
    rng = np.random.default_rng(7)
    truth = _scene(rng)
    references = [truth + rng.normal(0, 0.01, truth.shape) for _ in range(4)]   # 40 dB each
    image = truth + rng.normal(0, 0.002, truth.shape)                           # 54 dB
    refs = ReferenceSet(references)
    plain, corrected = refs.psnr_db(image)
    assert psnr_db(refs.pair_mse) == pytest.approx(10 * np.log10(1 / (2 * 0.01 ** 2)), abs=0.05)
    assert plain < 46.0                      # capped by the references' noise
    assert corrected == pytest.approx(10 * np.log10(1 / 0.002 ** 2), abs=0.3)


def test_one_reference_gives_no_correction_and_bad_sets_are_refused():
    truth = _scene(None)
    plain, corrected = ReferenceSet([truth]).psnr_db(truth + 0.01)
    assert plain == pytest.approx(40.0) and corrected is None
    assert psnr_db(0.0) == float('inf')
    with pytest.raises(ValueError, match='at least one'):
        ReferenceSet([])
    with pytest.raises(ValueError, match='differ in shape'):
        ReferenceSet([truth, truth[:10]])


def _textured(rng, contrast: float = 1.0):
    """A smooth gradient plus a fine texture (rust / paint) of the given contrast."""
    y, x = np.mgrid[0:180, 0:320]
    texture = 0.05 * np.sin(x * 1.3) * np.sin(y * 0.9)
    smooth = 0.3 + 0.2 * x / 320.0
    return np.repeat((smooth + contrast * texture)[:, :, None], 3, axis=2)


def test_detail_gain_tells_exaggerated_from_smoothed_texture_despite_noisy_references():
    rng = np.random.default_rng(3)
    truth = _textured(rng)
    references = [band_pass(truth + rng.normal(0, 0.03, truth.shape)) for _ in range(2)]
    refs = ReferenceSet(references)
    assert band_pass(truth).std() > 0.015                    # the texture stays
    assert np.abs(band_pass(np.full((40, 60), 0.7))).max() < 1e-12
    # a reference's noise alone would inflate its own energy 1.4x; the pair product does not
    assert refs.energy == pytest.approx(np.mean(band_pass(truth) ** 2), rel=0.03)
    stamped = band_pass(_textured(rng, contrast=2.0))        # guided denoiser through haze
    smoothed = band_pass(_textured(rng, contrast=0.3))       # an over-smoothing denoiser
    right = band_pass(truth + rng.normal(0, 0.003, truth.shape))
    assert refs.gain(stamped) == pytest.approx(2.0, abs=0.05)
    assert refs.gain(smoothed) == pytest.approx(0.3, abs=0.05)
    assert refs.gain(right) == pytest.approx(1.0, abs=0.05)
    assert refs.relative_error(stamped) == pytest.approx(1.0, abs=0.1)   # (2 - 1)^2
    assert refs.relative_error(smoothed) == pytest.approx(0.49, abs=0.05)
    assert refs.relative_error(right) < 0.05


def test_a_mask_restricts_every_measure_to_its_pixels():
    rng = np.random.default_rng(5)
    truth = band_pass(_textured(rng))
    far = np.zeros(truth.shape[:2], bool)
    far[:, 160:] = True
    refs = ReferenceSet([truth + rng.normal(0, 0.01, truth.shape) for _ in range(2)], mask=far)
    near_wrong = truth.copy()
    near_wrong[:, :160] *= 5.0                  # only outside the mask
    assert refs.gain(near_wrong) == pytest.approx(1.0, abs=0.05)
    assert refs.relative_error(near_wrong) < 0.05
    with pytest.raises(ValueError, match='selects no pixel'):
        ReferenceSet([truth], mask=np.zeros_like(far))
    with pytest.raises(ValueError, match='mask shape'):
        ReferenceSet([truth], mask=far[:10])


def test_difference_of_two_images_and_its_sigma_match_repeated_reference_draws():
    rng = np.random.default_rng(3)
    truth = _scene(rng)
    better = truth + rng.normal(0, 0.0015, truth.shape)          # 56.5 dB
    worse = truth + rng.normal(0, 0.0020, truth.shape)           # 54.0 dB: 2.5 dB apart
    truth_diff = 10 * np.log10(np.mean((worse - truth) ** 2) / np.mean((better - truth) ** 2))
    for count in (2, 3):
        draws = []
        for _ in range(80):                                       # fresh references each time
            refs = ReferenceSet([truth + rng.normal(0, 0.01, truth.shape)
                                 for _ in range(count)])
            draws.append(refs.difference_db(better, worse))
        values, sigmas = np.array(draws).T
        # the stated sigma is the spread the references' noise really causes
        assert np.std(values) == pytest.approx(np.mean(sigmas), rel=0.25), count
        assert np.mean(values) == pytest.approx(truth_diff, abs=3 * np.std(values) / 8), count
    with pytest.raises(ValueError, match='two or more references'):
        ReferenceSet([truth]).difference_db(better, worse)

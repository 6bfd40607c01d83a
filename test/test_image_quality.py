# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""PSNR against noisy references (the render benchmark's quality measure)."""
from __future__ import annotations

import numpy as np
import pytest

from uw_dataset.core.image_quality import psnr_db, ReferenceSet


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

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Render quality against noisy references: PSNR, and PSNR corrected for the reference's noise.

A path-traced reference is itself noisy, and its noise caps the PSNR of every image
compared with it. With K >= 2 references of independent seeds, half the mean
squared difference of two of them is one reference's noise variance s2, and their
mean carries s2 / K. An image whose own error is independent of the references
(a different seed) has expected MSE = e2 + s2 / K against the mean, so
``MSE - s2 / K`` estimates e2, its error against the noise-free image. Values are
in [0, 1] (PSNR peak 1). Used by tools/bench_render.py.
"""
from __future__ import annotations

import itertools
from typing import Sequence

import numpy as np

__all__ = ['psnr_db', 'ReferenceSet']


def psnr_db(mse: float) -> float:
    """PSNR in dB of a mean squared error of values in [0, 1] (inf when 0)."""
    return float('inf') if mse <= 0 else float(10.0 * np.log10(1.0 / mse))


class ReferenceSet:
    """The mean of independent reference renders and the noise left in it."""

    def __init__(self, references: Sequence[np.ndarray]):
        if not references:
            raise ValueError('at least one reference image is needed')
        images = [np.asarray(r, dtype=np.float64) for r in references]
        if any(r.shape != images[0].shape for r in images):
            raise ValueError('reference images differ in shape')
        self.mean = np.mean(images, axis=0)
        pairs = [float(np.mean((a - b) ** 2)) for a, b in itertools.combinations(images, 2)]
        self.pair_mse = float(np.mean(pairs)) if pairs else None
        # one reference's noise variance is pair_mse / 2; the mean of K carries 1 / K of it
        self.noise_mse = self.pair_mse / 2 / len(images) if pairs else None

    def psnr_db(self, image: np.ndarray) -> tuple[float, float | None]:
        """(PSNR against the mean, PSNR corrected for its noise or None if unknown)."""
        mse = float(np.mean((np.asarray(image, dtype=np.float64) - self.mean) ** 2))
        if self.noise_mse is None:
            return psnr_db(mse), None
        return psnr_db(mse), (psnr_db(mse - self.noise_mse) if mse > self.noise_mse else None)

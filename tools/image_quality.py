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

PSNR is blind to a denoiser that draws surface texture through turbid water
(a crisp pattern a reference shows faint costs little squared error). The detail
measure: band-pass every image (it minus its Gaussian blur), restrict to a mask
(e.g. the hazed far field) and compare with the references' band-pass. The
*detail gain* <D(I), D(R)> / <D(R1), D(R2)> projects the image's detail onto the
true detail: 1 = right contrast, > 1 exaggerated, < 1 smoothed away. Reference
noise is independent of the image and of the other references, so it drops out of
both inner products on average; the relative detail error is the noise-corrected
MSE of D(I) over the true detail energy <D(R1), D(R2)>.
"""
from __future__ import annotations

import itertools
from typing import Sequence

import numpy as np

__all__ = ['psnr_db', 'band_pass', 'ReferenceSet']


def psnr_db(mse: float) -> float:
    """PSNR in dB of a mean squared error of values in [0, 1] (inf when 0)."""
    return float('inf') if mse <= 0 else float(10.0 * np.log10(1.0 / mse))


def band_pass(image: np.ndarray, sigma_px: float = 1.0) -> np.ndarray:
    """Fine detail of an (H, W) or (H, W, C) image: it minus its Gaussian blur per channel."""
    from scipy.ndimage import gaussian_filter
    image = np.asarray(image, dtype=np.float64)
    sigma = (sigma_px, sigma_px) + (0.0,) * (image.ndim - 2)
    return image - gaussian_filter(image, sigma, mode='nearest')


class ReferenceSet:
    """The mean of independent reference renders and the noise left in it.

    ``mask`` (H, W) bool restricts every measure to the pixels it selects.
    """

    def __init__(self, references: Sequence[np.ndarray], mask: np.ndarray | None = None):
        if not references:
            raise ValueError('at least one reference image is needed')
        images = [np.asarray(r, dtype=np.float64) for r in references]
        if any(r.shape != images[0].shape for r in images):
            raise ValueError('reference images differ in shape')
        if mask is not None:
            mask = np.asarray(mask, dtype=bool)
            if mask.shape != images[0].shape[:2]:
                raise ValueError(f'mask shape {mask.shape} is not the images\' '
                                 f'{images[0].shape[:2]}')
            if not mask.any():
                raise ValueError('mask selects no pixel')
        self.mask = mask
        self.count = len(images)
        self.mean = np.mean(images, axis=0)
        # per value: the variance of the noise left in the mean (None with one reference)
        self._noise_var = np.var(images, axis=0, ddof=1) / len(images) \
            if len(images) > 1 else None
        pairs = list(itertools.combinations(images, 2))
        self.pair_mse = float(np.mean([self._mean((a - b) ** 2) for a, b in pairs])) \
            if pairs else None
        # one reference's noise variance is pair_mse / 2; the mean of K carries 1 / K of it
        self.noise_mse = self.pair_mse / 2 / len(images) if pairs else None
        # energy of the noise-free image: the noise of two references is uncorrelated
        self.energy = float(np.mean([self._mean(a * b) for a, b in pairs])) if pairs \
            else self._mean(images[0] ** 2)

    def _mean(self, values: np.ndarray) -> float:
        return float(np.mean(values if self.mask is None else values[self.mask]))

    def _mse(self, image: np.ndarray) -> float:
        return self._mean((np.asarray(image, dtype=np.float64) - self.mean) ** 2)

    def psnr_db(self, image: np.ndarray) -> tuple[float, float | None]:
        """(PSNR against the mean, PSNR corrected for its noise or None if unknown)."""
        mse = self._mse(image)
        if self.noise_mse is None:
            return psnr_db(mse), None
        return psnr_db(mse), (psnr_db(mse - self.noise_mse) if mse > self.noise_mse else None)

    def difference_db(self, image: np.ndarray, base: np.ndarray) -> tuple[float, float]:
        """(corrected PSNR of ``image`` minus that of ``base``, its 1-sigma uncertainty, dB).

        The uncertainty is what the references' own noise leaves in the measured
        difference (both images against the same references): with m = t + N the
        references' mean and e the true errors, each measured error is e - 2 <x - t, N>
        + c, c the error of the noise correction (common to both), so the difference in
        dB moves by 10 / ln 10 * mean(-2 N w + c u), w = (base - t) / e_base - (image - t)
        / e_image, u = 1 / e_base - 1 / e_image. Its variance is estimated from the
        references' spread per value (unbiased for Gaussian noise independent between
        pixels; t is unknown, so w is taken with m and the bias that brings removed).
        Needs two or more references.
        """
        if self._noise_var is None:
            raise ValueError('a difference with its uncertainty needs two or more references')
        select = slice(None) if self.mask is None else self.mask
        image = np.asarray(image, dtype=np.float64)[select]
        base = np.asarray(base, dtype=np.float64)[select]
        mean, var = self.mean[select], self._noise_var[select]
        e_image, e_base = (float(np.mean((x - mean) ** 2)) - self.noise_mse
                           for x in (image, base))
        if min(e_image, e_base) <= 0.0:
            raise ValueError('an image is within the references\' noise: no difference in dB')
        k = self.count
        w = (base - mean) / e_base - (image - mean) / e_image     # holds -N u: see below
        u = 1.0 / e_base - 1.0 / e_image
        # E[var w^2] = v (w_t^2 + v u^2) (the spread of K Gaussian draws is independent
        # of their mean); the true variance is 4 v w_t^2 + 2 v^2 u^2 K / (K - 1), and
        # E[var^2] = v^2 (K + 1) / (K - 1): for K = 2 the u terms cancel exactly
        variance = np.sum(4.0 * var * w ** 2 - 2.0 * (k - 2) / (k + 1) * var ** 2 * u ** 2)
        return (10.0 * np.log10(e_base / e_image),
                10.0 / np.log(10.0) * float(np.sqrt(variance)) / image.size)

    def gain(self, image: np.ndarray) -> float:
        """<image, truth> / <truth, truth>: 1 = the references' contrast (see module doc)."""
        return self._mean(np.asarray(image, dtype=np.float64) * self.mean) / self.energy

    def relative_error(self, image: np.ndarray) -> float:
        """Noise-corrected MSE of the image over the energy of the noise-free reference."""
        return max(self._mse(image) - (self.noise_mse or 0.0), 0.0) / self.energy

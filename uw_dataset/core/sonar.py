# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Forward-looking imaging sonar: a polar image (range bins x beams) from ray casts.

Per frame, in the sonar frame (x along the middle beam, y left, z up): every beam j at
azimuth phi_j sends ``elevation_rays`` rays at elevations theta_k, the midpoints of equal
slices of the vertical aperture. A ray meeting the scene at range r on a face of
reflectivity rho with incidence cosine |d . n| returns

    s = gain rho |d . n| w(theta) 10^(-2 a r / 10) (1 m / r)^2,   w = cos^2(pi theta / fov_v)

into pixel (bin of r, beam j): all elevations of a beam land in the same pixel (the
elevation ambiguity of a real multibeam). Neighbouring beams leak a quarter each
(a [1/4, 1/2, 1/4] beam pattern across azimuth). Seeded Rayleigh speckle (mean 1) and an
absolute noise floor follow; the image is clipped to [0, 1]. Ground truth per pixel:
the exact range and elevation of its strongest ray (NaN where no ray fell).
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.nav_sensors import SonarConfig

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['SonarImage', 'sonar_rays', 'sonar_image', 'Hits']

# cast(origins, directions) -> (distance (inf: no hit), face index (-1: none))
Hits = Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]


@dataclasses.dataclass(frozen=True)
class SonarImage:
    """One ping: intensity (bins, beams) in [0, 1]; truth range and elevation per pixel."""

    intensity: FloatArray
    truth_range_m: FloatArray
    truth_elevation_rad: FloatArray


def sonar_rays(cfg: SonarConfig) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Ray directions (sonar frame), their beam index and elevation, beam-major."""
    phi = cfg.beam_azimuths_rad()
    half = np.radians(cfg.vertical_fov_deg) / 2
    edges = np.linspace(-half, half, cfg.elevation_rays + 1)
    theta = 0.5 * (edges[:-1] + edges[1:])
    p, t = np.meshgrid(phi, theta, indexing='ij')
    dirs = np.stack([np.cos(t) * np.cos(p), np.cos(t) * np.sin(p), np.sin(t)], axis=-1)
    beam = np.repeat(np.arange(cfg.beams), cfg.elevation_rays)
    return dirs.reshape(-1, 3), beam, t.reshape(-1)


def _strongest(pixel: FloatArray, value: FloatArray, n: int) -> FloatArray:
    """Index of the strongest ray per pixel (-1 where none), for pixels 0..n-1."""
    order = np.lexsort((value, pixel))
    last = np.r_[pixel[order][1:] != pixel[order][:-1], True]
    best = np.full(n, -1)
    best[pixel[order][last]] = order[last]
    return best


def sonar_image(cfg: SonarConfig, rotation: FloatArray, position: FloatArray, hits: Hits,
                normals: FloatArray, strength: FloatArray,
                rng: np.random.Generator | None,
                rays: tuple[FloatArray, FloatArray, FloatArray] | None = None) -> SonarImage:
    """Compute one ping of the sonar at pose (R_WS, p_WS); ``rng`` None: no noise."""
    dirs_s, beam, theta = rays if rays is not None else sonar_rays(cfg)
    dirs_w = dirs_s @ rotation.T
    dist, face = hits(np.repeat(position[None], len(dirs_w), axis=0), dirs_w)
    ok = np.isfinite(dist) & (dist >= cfg.min_range_m) & (dist < cfg.max_range_m) & (face >= 0)
    r, f, d = dist[ok], face[ok], dirs_w[ok]
    cos_inc = np.abs(np.einsum('ij,ij->i', d, normals[f]))
    weight = np.cos(np.pi * theta[ok] / np.radians(cfg.vertical_fov_deg)) ** 2
    value = cfg.gain * strength[f] * cos_inc * weight \
        * 10.0 ** (-0.2 * cfg.attenuation_db_per_m * r) / np.maximum(r, 1e-6) ** 2
    bins = np.minimum(((r - cfg.min_range_m) / cfg.bin_m).astype(np.int64), cfg.bins - 1)
    pixel = bins * cfg.beams + beam[ok]
    flat = np.bincount(pixel, weights=value, minlength=cfg.bins * cfg.beams)
    image = flat.reshape(cfg.bins, cfg.beams).astype(np.float32)
    if cfg.beams > 2:                       # [1/4, 1/2, 1/4] across neighbouring beams
        spread = 0.5 * image
        spread[:, 1:] += 0.25 * image[:, :-1]
        spread[:, :-1] += 0.25 * image[:, 1:]
        image = spread
    best = _strongest(pixel, value, cfg.bins * cfg.beams)
    have = best >= 0
    truth_r = np.full(cfg.bins * cfg.beams, np.nan)
    truth_e = np.full(cfg.bins * cfg.beams, np.nan)
    truth_r[have] = r[best[have]]
    truth_e[have] = theta[ok][best[have]]
    if rng is not None:
        shape = image.shape
        if cfg.speckle:          # Rayleigh, mean 1: sigma sqrt(-2 ln(1 - U)), sigma = sqrt(2/pi)
            u = rng.random(shape, dtype=np.float32)
            image *= np.float32(np.sqrt(2.0 / np.pi)) * np.sqrt(-2.0 * np.log1p(-u))
        image += np.float32(cfg.noise_floor) * np.abs(rng.standard_normal(shape,
                                                                          dtype=np.float32))
    return SonarImage(intensity=np.clip(image, 0.0, 1.0),
                      truth_range_m=truth_r.reshape(cfg.bins, cfg.beams).astype(np.float32),
                      truth_elevation_rad=truth_e.reshape(cfg.bins, cfg.beams).astype(
                          np.float32))

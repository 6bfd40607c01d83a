# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Seeded Perlin gradient noise and fractal sums in 2-D and 3-D (numpy only).

The scene geometry (terrain heights, rock displacement) is built from these, so
the same seed gives the same scene bit for bit on every machine: the lattice
hash is a permutation table drawn from ``numpy.random.default_rng(seed)`` and
everything else is plain float64 arithmetic. Values lie roughly in [-1, 1].
"""
from __future__ import annotations

import numpy as np

__all__ = ['GradientNoise']

_TABLE = 256


def _fade(t: np.ndarray) -> np.ndarray:
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


class GradientNoise:
    """Perlin noise with a seeded lattice; ``fbm2``/``fbm3`` sum octaves."""

    def __init__(self, seed: int) -> None:
        rng = np.random.default_rng(seed)
        perm = rng.permutation(_TABLE)
        self._perm = np.concatenate([perm, perm]).astype(np.int64)
        angles = rng.uniform(0.0, 2.0 * np.pi, _TABLE)
        self._grad2 = np.column_stack([np.cos(angles), np.sin(angles)])
        g3 = rng.normal(size=(_TABLE, 3))
        self._grad3 = g3 / np.linalg.norm(g3, axis=1, keepdims=True)
        self._offsets = rng.uniform(0.0, 1000.0, size=(16, 3))

    def _hash(self, *lattice: np.ndarray) -> np.ndarray:
        h = np.zeros_like(lattice[0])
        for axis in lattice:
            h = self._perm[(h + (axis & (_TABLE - 1))) & (_TABLE - 1)]
        return h

    def noise2(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Perlin noise at (x, y), lattice spacing 1."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        xi = np.floor(x).astype(np.int64)
        yi = np.floor(y).astype(np.int64)
        fx, fy = x - xi, y - yi
        out = []
        for dx in (0, 1):
            for dy in (0, 1):
                g = self._grad2[self._hash(xi + dx, yi + dy)]
                out.append(g[..., 0] * (fx - dx) + g[..., 1] * (fy - dy))
        u, v = _fade(fx), _fade(fy)
        a = out[0] + u * (out[2] - out[0])
        b = out[1] + u * (out[3] - out[1])
        return np.sqrt(2.0) * (a + v * (b - a))

    def noise3(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Perlin noise at (x, y, z), lattice spacing 1."""
        p = [np.asarray(c, dtype=np.float64) for c in (x, y, z)]
        lat = [np.floor(c).astype(np.int64) for c in p]
        frac = [c - i for c, i in zip(p, lat)]
        corner = {}
        for dx in (0, 1):
            for dy in (0, 1):
                for dz in (0, 1):
                    g = self._grad3[self._hash(lat[0] + dx, lat[1] + dy, lat[2] + dz)]
                    corner[dx, dy, dz] = (g[..., 0] * (frac[0] - dx) + g[..., 1] * (frac[1] - dy)
                                          + g[..., 2] * (frac[2] - dz))
        u, v, w = (_fade(f) for f in frac)

        def lerp(a, b, t):
            return a + t * (b - a)

        x00 = lerp(corner[0, 0, 0], corner[1, 0, 0], u)
        x10 = lerp(corner[0, 1, 0], corner[1, 1, 0], u)
        x01 = lerp(corner[0, 0, 1], corner[1, 0, 1], u)
        x11 = lerp(corner[0, 1, 1], corner[1, 1, 1], u)
        return 1.5 * lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)

    def fbm2(self, x: np.ndarray, y: np.ndarray, wavelength_m: float, octaves: int = 4,
             gain: float = 0.5) -> np.ndarray:
        """Fractal sum of ``octaves`` 2-D octaves, the first of ``wavelength_m``."""
        total = np.zeros(np.broadcast(x, y).shape)
        amplitude, norm = 1.0, 0.0
        for k in range(octaves):
            scale = (2.0 ** k) / wavelength_m
            off = self._offsets[k]
            total = total + amplitude * self.noise2(x * scale + off[0], y * scale + off[1])
            norm += amplitude
            amplitude *= gain
        return total / norm

    def fbm3(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, wavelength_m: float,
             octaves: int = 4, gain: float = 0.5) -> np.ndarray:
        """Fractal sum of ``octaves`` 3-D octaves, the first of ``wavelength_m``."""
        total = np.zeros(np.broadcast(x, y, z).shape)
        amplitude, norm = 1.0, 0.0
        for k in range(octaves):
            scale = (2.0 ** k) / wavelength_m
            off = self._offsets[8 + k % 8]
            total = total + amplitude * self.noise3(x * scale + off[0], y * scale + off[1],
                                                    z * scale + off[2])
            norm += amplitude
            amplitude *= gain
        return total / norm

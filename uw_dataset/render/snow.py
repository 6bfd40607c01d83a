# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine snow: a seeded particle field, as a pure function of seed, particle id and stamp.

The field is the render job's :class:`~uw_dataset.render.job.MarineSnow` (the
scenario's ``scene.marine_snow``). The water is cut into cubes of ``CELL_M`` that
drift with the water (``drift_m_s``: the current plus the sinking speed). Each cell holds a Poisson
number of particles, drawn from a generator seeded by (seed, cell index) alone:
uniform position in the cell, a radius from a truncated power law
(n(r) ~ r^-size_exponent), a shape (flake: oblate spheroid; aggregate: triaxial
ellipsoid), an orientation and a bounded turbulent wobble. At time t a particle
is at

    p(t) = cell origin + u CELL_M + drift_m_s t + turbulence_m sin(2 pi t / T + phase)

and turns at its own tumbling rate. A frame asks only for the cells that can reach
its camera's frustum near field (``range_m``), so the cost of a frame does not
grow with the sequence or the world, and a frame rendered alone, resumed or on
another worker gets the same particles. Particle ids pack the cell and the index
in it (:func:`particle_ids`). numpy and the standard library only: it runs inside
Blender's worker and in the export.
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from uw_dataset.render.job import MarineSnow

__all__ = ['CELL_M', 'SHAPES', 'INNER_RADIUS_FRACTION', 'MAX_PER_CELL', 'Particles',
           'particles_in_frustum', 'visible_particles', 'cell_particles', 'particle_ids',
           'camera_frustum']

CELL_M = 1.0
MAX_PER_CELL = 2 ** 15 - 1            # ids give the index in a cell 15 bits
_STREAM = 0x5C0C                      # keeps the snow's random streams apart from others
_OFFSET = 2 ** 15                     # cell indices -32768 ... 32767 in an id
# semi-axes of the unit shapes (scaled by the radius): 0 aggregate, 1 flake
SHAPES = {0: (1.0, 0.75, 0.6), 1: (1.0, 1.0, 0.35)}
# the largest ball about the centre inside the rendered shape, as a share of the radius:
# the smallest semi-axis, times the inradius of the 320-face ico sphere it is made of (0.98)
INNER_RADIUS_FRACTION = {kind: round(min(axes) * 0.98, 4) for kind, axes in SHAPES.items()}
RENDERED_MIN_DIAMETER_PX = 0.1       # particles_in_frustum renders particles this big
LISTED_MIN_DIAMETER_PX = 0.5         # visible_particles lists particles at least this big
_TUMBLE_RAD_S = 0.5                   # standard deviation of the tumbling rate per axis


@dataclasses.dataclass
class Particles:
    """Particles at one instant: ids, shapes, world positions, radii, orientations."""

    ids: np.ndarray            # int64 (N,)
    kind: np.ndarray           # int8 (N,): 0 aggregate, 1 flake
    position_m: np.ndarray     # float64 (N, 3), world
    radius_m: np.ndarray       # float64 (N,): the largest semi-axis
    rotation_rad: np.ndarray   # float64 (N, 3): XYZ Euler angles, world <- particle

    @property
    def inner_radius_m(self) -> np.ndarray:
        """Return the radius of the largest ball about each centre inside the particle."""
        fraction = np.array([INNER_RADIUS_FRACTION[0], INNER_RADIUS_FRACTION[1]])
        return self.radius_m * fraction[self.kind.astype(int)]

    def select(self, keep: np.ndarray) -> Particles:
        """Return the particles where ``keep`` is true."""
        return Particles(self.ids[keep], self.kind[keep], self.position_m[keep],
                         self.radius_m[keep], self.rotation_rad[keep])


def particle_ids(cell: tuple[int, int, int], count: int) -> np.ndarray:
    """Ids of the ``count`` particles of a cell: cell x, y, z (16 bits each) and the index."""
    x, y, z = (int(c) + _OFFSET for c in cell)
    if not all(0 <= c < 2 * _OFFSET for c in (x, y, z)):
        raise ValueError(f'marine snow: cell {cell} outside the id range (+-32768 cells)')
    return (x << 47 | y << 31 | z << 15) + np.arange(count, dtype=np.int64)


def _radii(rng: np.random.Generator, count: int, field: MarineSnow) -> np.ndarray:
    """Radii from the power law n(r) ~ r^-k truncated to [r_min, r_max] (inverse CDF)."""
    low, high = field.radius_m
    u = rng.random(count)
    k = field.size_exponent
    if high == low:
        return np.full(count, low)
    if abs(k - 1.0) < 1e-12:
        return low * (high / low) ** u
    a, b = low ** (1.0 - k), high ** (1.0 - k)
    return (a + u * (b - a)) ** (1.0 / (1.0 - k))


def cell_particles(field: MarineSnow, cell: tuple[int, int, int], t_s: float) -> Particles:
    """Return the particles of one cell at time ``t_s`` (seconds of the sequence's clock)."""
    rng = np.random.default_rng([field.seed, _STREAM] + [int(c) + _OFFSET for c in cell])
    count = int(min(rng.poisson(field.density_per_m3 * CELL_M ** 3), MAX_PER_CELL))
    u = rng.random((count, 3))
    radius = _radii(rng, count, field)
    kind = (rng.random(count) < field.flake_fraction).astype(np.int8)
    rotation0 = rng.random((count, 3)) * 2.0 * np.pi
    tumble = rng.normal(0.0, _TUMBLE_RAD_S, (count, 3))
    phase = rng.random((count, 3)) * 2.0 * np.pi
    period = field.turbulence_period_s * (0.5 + rng.random((count, 3)))
    origin = np.asarray(cell, dtype=float) * CELL_M
    wobble = field.turbulence_m * np.sin(2.0 * np.pi * t_s / period + phase)
    position = origin + u * CELL_M + np.asarray(field.drift_m_s) * t_s + wobble
    rotation = np.mod(rotation0 + tumble * t_s, 2.0 * np.pi)
    return Particles(particle_ids(cell, count), kind, position, radius, rotation)


def _frustum_corners(position_m: np.ndarray, rotation_world_optical: np.ndarray,
                     tan_half: tuple[float, float], range_m: float) -> np.ndarray:
    """Return the camera centre and the near-field frustum's four far corners (world)."""
    tx, ty = tan_half
    far = np.array([[sx * tx, sy * ty, 1.0] for sx in (-1, 1) for sy in (-1, 1)]) * range_m
    return np.vstack([position_m, position_m + far @ np.asarray(rotation_world_optical).T])


def particles_in_frustum(field: MarineSnow, t_s: float, position_m, rotation_world_optical,
                         tan_half: tuple[float, float], near_m: float = 0.02,
                         focal_px: float | None = None,
                         min_diameter_px: float = RENDERED_MIN_DIAMETER_PX) -> Particles:
    """Return every particle that can show in a camera's image, centre within ``range_m``.

    Args:
        position_m, rotation_world_optical: the camera's optical frame in the world.
        tan_half: tangents of the half fields of view (x, y) of the image.
        near_m: particles nearer than this to the camera centre are left out.
        focal_px, min_diameter_px: with a focal length, particles whose image is smaller
            than ``min_diameter_px`` are left out (left to the water volume: at 1280 px
            a 0.3 mm particle is kept out to 3.9 m).
    """
    position_m = np.asarray(position_m, dtype=float)
    rotation = np.asarray(rotation_world_optical, dtype=float)
    corners = _frustum_corners(position_m, rotation, tan_half, field.range_m)
    shift = np.asarray(field.drift_m_s) * t_s
    reach = field.turbulence_m + field.radius_m[1]
    low = np.floor((corners.min(axis=0) - shift - reach) / CELL_M).astype(int)
    high = np.floor((corners.max(axis=0) - shift + reach) / CELL_M).astype(int)
    parts = [cell_particles(field, (i, j, k), t_s)
             for i in range(low[0], high[0] + 1) for j in range(low[1], high[1] + 1)
             for k in range(low[2], high[2] + 1)]
    every = Particles(np.concatenate([p.ids for p in parts]),
                      np.concatenate([p.kind for p in parts]),
                      np.concatenate([p.position_m for p in parts]),
                      np.concatenate([p.radius_m for p in parts]),
                      np.concatenate([p.rotation_rad for p in parts]))
    optical = (every.position_m - position_m) @ rotation
    z, r = optical[:, 2], every.radius_m
    distance = np.linalg.norm(optical, axis=1)
    with np.errstate(divide='ignore', invalid='ignore'):
        inside = ((z > near_m) & (distance <= field.range_m) & (distance - r > near_m)
                  & (np.abs(optical[:, 0]) - r <= z * tan_half[0] + r)
                  & (np.abs(optical[:, 1]) - r <= z * tan_half[1] + r))
        if focal_px is not None:
            inside &= 2.0 * focal_px * r >= min_diameter_px * z
    return every.select(inside)


def camera_frustum(focal_px: float, size_px: tuple[int, int],
                   water: tuple[tuple[float, float], float] | None = None
                   ) -> tuple[tuple[float, float], float]:
    """Return the half-field tangents and near limit (m) a camera's particles come from.

    A pinhole: its image's field, 2 cm. Behind a port, ``water`` is core/port.py
    ``water_field``'s (tangents, reach): the water field's tangents with 10 % to spare
    (its rays start centimetres off the entrance pupil) and the reach plus 5 mm
    (nothing in the housing).
    """
    if water is None:
        width, height = size_px
        return (width / 2.0 / focal_px, height / 2.0 / focal_px), 0.02
    (tx, ty), reach_m = water
    return (1.1 * tx, 1.1 * ty), reach_m + 0.005


def visible_particles(field: MarineSnow, t_s: float, position_m, rotation_world_optical,
                      focal_px: float, size_px: tuple[int, int], surface_depth_m: np.ndarray,
                      min_diameter_px: float = LISTED_MIN_DIAMETER_PX,
                      through: tuple[Any, tuple[float, float], float] | None = None
                      ) -> tuple[Particles, np.ndarray]:
    """Return the particles whose centre is in the image, in front of the surface there.

    Only particles whose projected diameter is at least ``min_diameter_px`` count:
    the countless smaller ones are sub-pixel glints (and would make the list grow
    by ~10^5 rows a frame at the blizzard preset).

    Args:
        focal_px, size_px: the pinhole camera (principal point at the image centre,
            OpenCV's pixel-centre convention) and its (width, height).
        surface_depth_m: (H, W) z-depth of the snow-free surface, NaN where none.
        through: a camera behind a housing port: (the function of optical points to
            their pixels through the port, its water field's half tangents, its reach
            in m: core/port.py ``project``, ``water_field``); nothing nearer than the
            reach (in the housing) is listed.

    Returns:
        (the particles, (N, 3) their pixel u, v and z-depth in metres).
    """
    width, height = size_px
    tan_half, near_m = camera_frustum(focal_px, size_px,
                                      None if through is None else through[1:])
    near = particles_in_frustum(field, t_s, position_m, rotation_world_optical, tan_half,
                                near_m=near_m, focal_px=focal_px,
                                min_diameter_px=min_diameter_px)
    optical = (near.position_m - np.asarray(position_m)) @ np.asarray(rotation_world_optical)
    if through is not None and len(optical):
        u, v = through[0](optical).T
    else:
        u = focal_px * optical[:, 0] / optical[:, 2] + (width - 1) / 2.0
        v = focal_px * optical[:, 1] / optical[:, 2] + (height - 1) / 2.0
    col, row = np.round(u).astype(int), np.round(v).astype(int)
    inside = (col >= 0) & (col < width) & (row >= 0) & (row < height)
    surface = np.full(len(u), np.inf)
    surface[inside] = np.nan_to_num(surface_depth_m[row[inside], col[inside]], nan=np.inf)
    with np.errstate(divide='ignore', invalid='ignore'):
        diameter_px = 2.0 * focal_px * near.radius_m / optical[:, 2]
    keep = inside & (optical[:, 2] < surface) & (diameter_px >= min_diameter_px)
    return near.select(keep), np.column_stack([u, v, optical[:, 2]])[keep]

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The procedural seafloor: a seeded height field in zones, meshed in tiles (numpy only).

Zones along world x (u = (x - centre_x) / size_x): flat sand in the middle
(|u| < 0.12), rising rock slopes with near-vertical cliffs to the east
(u > 0.22, blended between), a rough floor for the boulder field and arches to
the west (u < -0.22). Regions listed in ``flatten`` (the pipeline corridor,
marker platforms) are levelled to z = 0.

Meshing: square tiles of ``tile_m``; a tile within ``detail_radius_m`` of any
vehicle path gets ``detail_resolution_m`` triangles, the others
``resolution_m``. Vertex x, y come from one global integer lattice, so shared
tile edges have identical coordinates; where a fine tile meets a coarse one,
the fine tile's edge vertices are put on the coarse edge (linear
interpolation), so there are no cracks, and the shading normals are the height
field's own (central differences), so there are no seams.
"""
from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from uw_dataset.world.gradient_noise import GradientNoise

__all__ = ['HeightField', 'TerrainMesh', 'mesh_terrain', 'Flatten']

_NORMAL_EPS_M = 0.02


def _smoothstep(a: float, b: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - a) / (b - a), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


@dataclasses.dataclass(frozen=True)
class Flatten:
    """Level the ground to z = 0 within ``radius_m`` of a segment, blending over ``blend_m``."""

    start: tuple[float, float]
    end: tuple[float, float]
    radius_m: float
    blend_m: float


def segment_distance(x: np.ndarray, y: np.ndarray, a: Sequence[float],
                     b: Sequence[float]) -> np.ndarray:
    """Distance of points (x, y) to the segment a-b."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return np.hypot(x - ax, y - ay)
    t = np.clip(((x - ax) * dx + (y - ay) * dy) / length2, 0.0, 1.0)
    return np.hypot(x - ax - t * dx, y - ay - t * dy)


class HeightField:
    """z = h(x, y) of the seafloor (metres, world frame)."""

    def __init__(self, seed: int, size_m: Sequence[float], center_m: Sequence[float],
                 height_m: float, flatten: Sequence[Flatten] = ()) -> None:
        self.noise = GradientNoise(seed)
        self.size_m = (float(size_m[0]), float(size_m[1]))
        self.center_m = (float(center_m[0]), float(center_m[1]))
        self.height_m = float(height_m)
        self.flatten = tuple(flatten)

    def zone_weights(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(rock, complex) zone weights in [0, 1]; sand is what is left."""
        u = (np.asarray(x, dtype=np.float64) - self.center_m[0]) / self.size_m[0]
        return _smoothstep(0.12, 0.22, u), _smoothstep(0.12, 0.22, -u)

    def height(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Seafloor height at (x, y)."""
        x, y = np.broadcast_arrays(np.atleast_1d(np.asarray(x, dtype=np.float64)),
                                   np.atleast_1d(np.asarray(y, dtype=np.float64)))
        n = self.noise
        u = (x - self.center_m[0]) / self.size_m[0]
        w_rock, w_complex = self.zone_weights(x)
        sand = 0.8 * n.fbm2(x, y, 14.0, 3)
        h = sand
        rock_mask = w_rock > 0.0
        if np.any(rock_mask):
            xr, yr, ur = x[rock_mask], y[rock_mask], u[rock_mask]
            ramp = _smoothstep(0.12, 0.5, ur)
            cliff = _smoothstep(-0.04, 0.04, n.fbm2(xr + 500.0, yr, 28.0, 3) + 0.5 * (ramp - 0.5))
            detail = 1.2 * n.fbm2(xr, yr + 500.0, 5.0, 4)
            rock = (self.height_m - 1.5) * (0.35 * ramp + 0.65 * cliff) + detail
            h = h.copy()
            h[rock_mask] += w_rock[rock_mask] * rock
        complex_mask = w_complex > 0.0
        if np.any(complex_mask):
            xc, yc = x[complex_mask], y[complex_mask]
            rough = 2.5 * n.fbm2(xc - 500.0, yc, 9.0, 5)
            h = h.copy()
            h[complex_mask] += w_complex[complex_mask] * rough
        if self.flatten:
            level = np.zeros_like(h)
            for f in self.flatten:
                d = segment_distance(x, y, f.start, f.end)
                edge = _smoothstep(f.radius_m, f.radius_m + f.blend_m, d)
                level = np.maximum(level, 1.0 - edge)
            h = h * (1.0 - level)
        return h

    def normal(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return unit surface normals (..., 3) by central differences."""
        e = _NORMAL_EPS_M
        dx = (self.height(x + e, y) - self.height(x - e, y)) / (2 * e)
        dy = (self.height(x, y + e) - self.height(x, y - e)) / (2 * e)
        out = np.stack([-dx, -dy, np.ones_like(dx)], axis=-1)
        return out / np.linalg.norm(out, axis=-1, keepdims=True)


@dataclasses.dataclass
class TerrainMesh:
    """Triangles of the meshed height field with per-vertex shading normals."""

    vertices: np.ndarray      # (N, 3) float64
    triangles: np.ndarray     # (M, 3) int64
    normals: np.ndarray       # (N, 3) float64
    tile_levels: np.ndarray   # (tiles_y, tiles_x) bool: True = detail resolution


def _paths_near(x0: float, y0: float, x1: float, y1: float,
                paths: Sequence[np.ndarray], radius: float) -> bool:
    for path in paths:
        if len(path) == 0:
            continue
        pts = np.asarray(path, dtype=np.float64)[:, :2]
        if len(pts) > 1:      # points every 0.5 m along the polyline
            dense = [pts[:1]]
            for a, b in zip(pts[:-1], pts[1:]):
                steps = max(1, int(np.ceil(np.hypot(*(b - a)) / 0.5)))
                t = np.linspace(0.0, 1.0, steps + 1)[1:, None]
                dense.append(a + t * (b - a))
            pts = np.concatenate(dense)
        dx = np.maximum(np.maximum(x0 - pts[:, 0], 0.0), pts[:, 0] - x1)
        dy = np.maximum(np.maximum(y0 - pts[:, 1], 0.0), pts[:, 1] - y1)
        if np.any(np.hypot(dx, dy) <= radius):
            return True
    return False


def mesh_terrain(field: HeightField, resolution_m: float, detail_resolution_m: float,
                 tile_m: float, detail_radius_m: float,
                 paths: Sequence[np.ndarray] = ()) -> TerrainMesh:
    """Mesh the height field over its extent in tiles (see the module docstring)."""
    ratio = int(round(resolution_m / detail_resolution_m))
    step = detail_resolution_m
    cells_x = int(round(field.size_m[0] / resolution_m))   # coarse cells
    cells_y = int(round(field.size_m[1] / resolution_m))
    tile_cells = int(round(tile_m / resolution_m))
    x_min = field.center_m[0] - field.size_m[0] / 2
    y_min = field.center_m[1] - field.size_m[1] / 2
    tiles_x = -(-cells_x // tile_cells)
    tiles_y = -(-cells_y // tile_cells)
    fine = np.zeros((tiles_y, tiles_x), dtype=bool)
    if ratio > 1:
        for ty in range(tiles_y):
            for tx in range(tiles_x):
                c0x, c0y = tx * tile_cells, ty * tile_cells
                c1x, c1y = min(c0x + tile_cells, cells_x), min(c0y + tile_cells, cells_y)
                fine[ty, tx] = _paths_near(x_min + c0x * resolution_m, y_min + c0y * resolution_m,
                                           x_min + c1x * resolution_m, y_min + c1y * resolution_m,
                                           paths, detail_radius_m)
    verts, tris, offset = [], [], 0
    for ty in range(tiles_y):
        for tx in range(tiles_x):
            c0x, c0y = tx * tile_cells, ty * tile_cells
            c1x, c1y = min(c0x + tile_cells, cells_x), min(c0y + tile_cells, cells_y)
            k = ratio if fine[ty, tx] else 1
            # global fine-lattice indices of this tile's vertices
            ix = np.arange(c0x * ratio, c1x * ratio + 1, ratio // k)
            iy = np.arange(c0y * ratio, c1y * ratio + 1, ratio // k)
            gx, gy = np.meshgrid(ix, iy)
            x = x_min + gx * step
            y = y_min + gy * step
            z = field.height(x, y)
            if k > 1:
                coarse_edges = {
                    'left': tx == 0 or not fine[ty, tx - 1],
                    'right': tx == tiles_x - 1 or not fine[ty, tx + 1],
                    'bottom': ty == 0 or not fine[ty - 1, tx],
                    'top': ty == tiles_y - 1 or not fine[ty + 1, tx]}
                for edge, coarse in coarse_edges.items():
                    if coarse:
                        _snap_edge(z, edge, k)
            rows, cols = z.shape
            idx = np.arange(rows * cols).reshape(rows, cols) + offset
            a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
            c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
            tris.append(np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])]))
            verts.append(np.column_stack([x.ravel(), y.ravel(), z.ravel()]))
            offset += rows * cols
    vertices = np.concatenate(verts)
    normals = field.normal(vertices[:, 0], vertices[:, 1])
    return TerrainMesh(vertices=vertices, triangles=np.concatenate(tris).astype(np.int64),
                       normals=normals, tile_levels=fine)


def _snap_edge(z: np.ndarray, edge: str, k: int) -> None:
    """Put the in-between vertices of one tile edge on the straight coarse edges."""
    line = {'left': z[:, 0], 'right': z[:, -1], 'bottom': z[0, :], 'top': z[-1, :]}[edge]
    n = len(line)
    coarse = np.arange(0, n, k)
    snapped = np.interp(np.arange(n), coarse, line[coarse])
    if edge == 'left':
        z[:, 0] = snapped
    elif edge == 'right':
        z[:, -1] = snapped
    elif edge == 'bottom':
        z[0, :] = snapped
    else:
        z[-1, :] = snapped

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Mesh primitives of the scene assets, in their local frames (numpy only).

A mesh is ``(vertices (N, 3) float64, faces)``: faces an (M, 3) or (M, 4) int
array or a list of index lists (n-gons), counter-clockwise seen from outside.
Sizes are thesis table 5.1 where it gives them; edge bevels are added when the
scene is built (render.scene_builder).
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from uw_dataset.world.gradient_noise import GradientNoise

__all__ = ['icosphere', 'rock', 'arch', 'tube', 'box', 'hex_bolt', 'bend_path', 'Mesh']

Mesh = tuple[np.ndarray, Any]          # vertices (N, 3); faces: (M, k) array or n-gon lists


def icosphere(subdivisions: int) -> Mesh:
    """Return the unit icosphere subdivided ``subdivisions`` times (triangles)."""
    t = (1.0 + 5 ** 0.5) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    v = np.array(verts, dtype=np.float64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(faces, dtype=np.int64)
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = v[unique[:, 0]] + v[unique[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = inverse.reshape(3, -1).T + len(v)        # midpoints of edges 01, 12, 20
        v = np.concatenate([v, mid])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        f = np.concatenate([np.column_stack([a, m[:, 0], m[:, 2]]),
                            np.column_stack([b, m[:, 1], m[:, 0]]),
                            np.column_stack([c, m[:, 2], m[:, 1]]),
                            m[:, [0, 1, 2]]])
    return v, f


def _displace(vertices: np.ndarray, normals: np.ndarray, noise: GradientNoise,
              amplitude_m: float, wavelength_m: float) -> np.ndarray:
    d = noise.fbm3(vertices[:, 0], vertices[:, 1], vertices[:, 2], wavelength_m, 5)
    return vertices + normals * (amplitude_m * d)[:, None]


def rock(noise: GradientNoise, radii_m: Sequence[float], subdivisions: int = 4,
         roughness: float = 0.25) -> Mesh:
    """Make a boulder or pillar: an ellipsoid displaced by 3-D fractal noise."""
    v, f = icosphere(subdivisions)
    radii = np.asarray(radii_m, dtype=np.float64)
    normals = v / radii
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    v = v * radii
    return _displace(v, normals, noise, roughness * float(radii.min()),
                     max(0.6, float(radii.min()))), f


def arch(noise: GradientNoise, span_m: float, thickness_m: float, segments: int = 48,
         sides: int = 20, roughness: float = 0.2) -> Mesh:
    """Make a rock arch: half a torus standing in the local x-z plane, feet at z = 0."""
    major = span_m / 2.0
    theta = np.linspace(0.0, np.pi, segments + 1)
    phi = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    th, ph = np.meshgrid(theta, phi, indexing='ij')
    r = thickness_m / 2.0
    centre = np.stack([major * np.cos(th), np.zeros_like(th), major * np.sin(th)], axis=-1)
    radial = np.stack([np.cos(th), np.zeros_like(th), np.sin(th)], axis=-1)
    normal = np.cos(ph)[..., None] * radial + np.sin(ph)[..., None] * np.array([0.0, 1.0, 0.0])
    v = (centre + r * normal).reshape(-1, 3)
    n = normal.reshape(-1, 3)
    v = _displace(v, n, noise, roughness * thickness_m, max(0.6, r))
    v[:, 2] -= 0.5 * r          # feet sunk into the floor
    idx = np.arange(len(v)).reshape(segments + 1, sides)
    nxt = np.roll(idx, -1, axis=1)
    quads = np.stack([idx[:-1], idx[1:], nxt[1:], nxt[:-1]], axis=-1).reshape(-1, 4)
    return v, quads


def _frames(path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation-minimising normal/binormal frames along a polyline (double reflection)."""
    tangents = np.gradient(path, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    t0 = tangents[0]
    helper = np.array([0.0, 0.0, 1.0]) if abs(t0[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    n = np.cross(helper, t0)
    n /= np.linalg.norm(n)
    normals = [n]
    for i in range(len(path) - 1):
        v1 = path[i + 1] - path[i]
        c1 = v1 @ v1
        r_l = normals[-1] - (2 / c1) * (v1 @ normals[-1]) * v1
        t_l = tangents[i] - (2 / c1) * (v1 @ tangents[i]) * v1
        v2 = tangents[i + 1] - t_l
        c2 = v2 @ v2
        nn = r_l - (2 / c2) * (v2 @ r_l) * v2 if c2 > 1e-20 else r_l
        normals.append(nn / np.linalg.norm(nn))
    normals_a = np.array(normals)
    return normals_a, np.cross(tangents, normals_a)


def tube(path: np.ndarray, outer_radius_m: float, inner_radius_m: float,
         sides: int = 40) -> Mesh:
    """Sweep a hollow tube along ``path`` (K, 3): outer and inner wall, annular ends (quads)."""
    path = np.asarray(path, dtype=np.float64)
    normals, binormals = _frames(path)
    ang = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.cos(ang)[None, :, None] * normals[:, None] + np.sin(ang)[None, :, None] * \
        binormals[:, None]
    outer = (path[:, None] + outer_radius_m * ring).reshape(-1, 3)
    inner = (path[:, None] + inner_radius_m * ring).reshape(-1, 3)
    k = len(path)
    idx_o = np.arange(k * sides).reshape(k, sides)
    idx_i = idx_o + k * sides
    faces = []
    for idx, flip in ((idx_o, False), (idx_i, True)):
        nxt = np.roll(idx, -1, axis=1)
        q = np.stack([idx[:-1], nxt[:-1], nxt[1:], idx[1:]], axis=-1).reshape(-1, 4)
        faces.append(q[:, ::-1] if flip else q)
    for end, flip in ((0, False), (k - 1, True)):
        o, i = idx_o[end], idx_i[end]
        q = np.stack([o, i, np.roll(i, -1), np.roll(o, -1)], axis=-1)
        faces.append(q[:, ::-1] if flip else q)
    return np.concatenate([outer, inner]), np.concatenate(faces)


def bend_path(leg_m: float, radius_m: float, steps: int = 16) -> np.ndarray:
    """Centre line of a 90 degree bend: from (-leg, 0, 0) to the corner, then to (0, leg, 0)."""
    straight_a = np.array([[-leg_m, 0.0, 0.0], [-radius_m, 0.0, 0.0]])
    ang = np.linspace(-np.pi / 2, 0.0, steps + 1)[1:-1]
    arc = np.column_stack([radius_m * np.cos(ang) - radius_m, radius_m * np.sin(ang)
                           + radius_m, np.zeros_like(ang)])
    straight_b = np.array([[0.0, radius_m, 0.0], [0.0, leg_m, 0.0]])
    return np.concatenate([straight_a, arc, straight_b])


def box(size_m: Sequence[float]) -> Mesh:
    """Make an axis-aligned box centred at the origin (quads)."""
    sx, sy, sz = (s / 2.0 for s in size_m)
    v = np.array([[x, y, z] for z in (-sz, sz) for y in (-sy, sy) for x in (-sx, sx)])
    f = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2],
                  [1, 3, 7, 5]], dtype=np.int64)
    return v, f


def _prism(radius: float, z0: float, z1: float, sides: int) -> Mesh:
    ang = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.column_stack([radius * np.cos(ang), radius * np.sin(ang)])
    v = np.concatenate([np.column_stack([ring, np.full(sides, z0)]),
                        np.column_stack([ring, np.full(sides, z1)])])
    i = np.arange(sides)
    j = np.roll(i, -1)
    sidef = np.column_stack([i, j, j + sides, i + sides])
    caps = [list(range(sides))[::-1], list(range(sides, 2 * sides))]   # n-gon ends
    faces = [list(f) for f in sidef] + caps
    return v, faces


def hex_bolt(length_m: float = 0.12, shank_radius_m: float = 0.012) -> Mesh:
    """Make a hex-head bolt along local +z: head (0..0.02 m), shank below it to -length."""
    head_v, head_f = _prism(shank_radius_m * 2.2, 0.0, 0.02, 6)
    shank_v, shank_f = _prism(shank_radius_m, -length_m, 0.0, 12)
    faces = [list(f) for f in head_f] + [[i + len(head_v) for i in f] for f in shank_f]
    return np.concatenate([head_v, shank_v]), faces

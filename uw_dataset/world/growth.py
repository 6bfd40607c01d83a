# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine growth: seeded barnacle clusters on the structures, as real geometry.

For every object whose kind is in ``scene.growth.on``, barnacles are scattered over
its mesh surface: a Poisson number (``barnacles_per_m2`` x the mesh area), each at
an area-uniform point of a triangle, standing on the triangle's normal, a seeded
share of them in clusters around a few seed points (barnacles settle near each
other, within 3 cm in the seed's tangent plane). A barnacle is an eight-sided
truncated cone (base radius r, top 0.55 r, height 0.8 r, a crater of 0.35 r) sunk
0.15 r into the surface, r drawn uniformly from ``barnacle_radius_m``. Each
object's barnacles form one mesh in the object's own frame (objects.csv row
``growth_<name>``, kind ``growth``), so the scene mesh (``scene.ply``), the depth
and the normals include them. The algae film is the
material's (render/materials.py ``fouled``). Pure numpy: runs in Blender's scene
builder, same seed, same barnacles.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from uw_dataset.base.rotations import euler_xyz_matrix

__all__ = ['GROWTH_KINDS', 'barnacle_mesh', 'scatter_barnacles', 'mesh_area_m2', 'triangles']

# the object kinds of the world (world/scene_layout.py) that growth can cover
GROWTH_KINDS = ('pipe', 'bend', 'flange', 'support', 'bolt', 'pillar', 'arch', 'boulder',
                'marker_platform')
_SIDES = 8
_CLUSTER_SHARE = 0.6             # barnacles that settle near a cluster seed
_CLUSTER_SPREAD_M = 0.03       # in the seed's tangent plane: 1.5 mm off a 0.3 m pipe


def barnacle_mesh() -> tuple[np.ndarray, np.ndarray]:
    """One barnacle of radius 1 standing on z = 0 (sunk 0.15 below it): vertices, faces."""
    angles = 2 * np.pi * np.arange(_SIDES) / _SIDES
    ring = np.column_stack([np.cos(angles), np.sin(angles)])
    base = np.column_stack([ring, np.full(_SIDES, -0.15)])
    rim = np.column_stack([0.55 * ring, np.full(_SIDES, 0.65)])
    crater = np.column_stack([0.35 * ring, np.full(_SIDES, 0.45)])
    vertices = np.vstack([base, rim, crater, [[0.0, 0.0, 0.4]]])
    faces = []
    for i in range(_SIDES):
        j = (i + 1) % _SIDES
        faces += [(i, j, _SIDES + j), (i, _SIDES + j, _SIDES + i)]          # wall
        faces += [(_SIDES + i, _SIDES + j, 2 * _SIDES + j),
                  (_SIDES + i, 2 * _SIDES + j, 2 * _SIDES + i)]             # rim top
        faces += [(2 * _SIDES + i, 2 * _SIDES + j, 3 * _SIDES)]             # crater
    return vertices, np.array(faces, dtype=np.int64)


def mesh_area_m2(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area of every triangle."""
    tri = vertices[faces]
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def _frames_on(normals: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3) whose z column is each normal."""
    helper = np.where(np.abs(normals[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    x = np.cross(helper, normals)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    return np.stack([x, np.cross(normals, x), normals], axis=2)


def _surface_points(rng: np.random.Generator, vertices: np.ndarray, faces: np.ndarray,
                    count: int) -> tuple[np.ndarray, np.ndarray]:
    """``count`` area-uniform points on the mesh and their faces' unit normals."""
    area = mesh_area_m2(vertices, faces)
    chosen = rng.choice(len(faces), size=count, p=area / area.sum())
    a, b = rng.random(count), rng.random(count)
    flip = a + b > 1.0
    a[flip], b[flip] = 1.0 - a[flip], 1.0 - b[flip]
    tri = vertices[faces[chosen]]
    points = tri[:, 0] + a[:, None] * (tri[:, 1] - tri[:, 0]) \
        + b[:, None] * (tri[:, 2] - tri[:, 0])
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return points, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _clustered(rng: np.random.Generator, vertices: np.ndarray, faces: np.ndarray,
               count: int) -> tuple[np.ndarray, np.ndarray]:
    """Surface points of which a share settles around cluster seeds (in the seed's plane)."""
    points, normals = _surface_points(rng, vertices, faces, count)
    clustered = rng.random(count) < _CLUSTER_SHARE
    seeds = rng.integers(0, count, max(1, count // 25))
    owner = seeds[rng.integers(0, len(seeds), count)]
    jitter = rng.normal(0.0, _CLUSTER_SPREAD_M, (count, 3))
    jitter -= np.sum(jitter * normals[owner], axis=1, keepdims=True) * normals[owner]
    points = np.where(clustered[:, None], points[owner] + jitter, points)
    normals = np.where(clustered[:, None], normals[owner], normals)
    return points, normals


def triangles(faces: Any) -> np.ndarray:
    """Return the faces as an (M, 3) array: triangles as they are, quads and n-gons fanned."""
    array = np.asarray(faces, dtype=object) if not isinstance(faces, np.ndarray) else faces
    if array.ndim == 2 and array.shape[1] == 3:
        return array.astype(np.int64)
    out = [(face[0], face[k], face[k + 1]) for face in faces for k in range(1, len(face) - 1)]
    return np.array(out, dtype=np.int64)


def scatter_barnacles(vertices: np.ndarray, faces: Any, growth: dict[str, Any],
                      seed: int, index: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Barnacles on one object's mesh (its own frame): vertices, faces; None if none."""
    faces = triangles(faces)
    rng = np.random.default_rng([seed, 0x6A0F, index])
    area = float(mesh_area_m2(vertices, faces).sum())
    count = int(rng.poisson(float(growth['barnacles_per_m2']) * area))
    if count == 0:
        return None
    points, normals = _clustered(rng, vertices, faces, count)
    low, high = growth['barnacle_radius_m']
    radius = rng.uniform(low, high, count)
    spin = rng.uniform(0.0, 2 * np.pi, count)
    unit_v, unit_f = barnacle_mesh()
    frames = _frames_on(normals)
    zero = np.zeros(count)
    rotation = frames @ euler_xyz_matrix(np.column_stack([zero, zero, spin]))
    shaped = np.einsum('nij,vj->nvi', rotation, unit_v) * radius[:, None, None]
    placed = points[:, None, :] + shaped
    offsets = (np.arange(count) * len(unit_v))[:, None, None]
    return placed.reshape(-1, 3), (unit_f[None, :, :] + offsets).reshape(-1, 3)

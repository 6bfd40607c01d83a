# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Blender meshes from numpy arrays, for the scene builder and the vegetation alike."""
from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ['new_mesh']


def new_mesh(name: str, vertices: np.ndarray, faces) -> Any:
    """Make a Blender mesh of vertices and faces (an (N, k) array or lists), validated."""
    import bpy
    mesh = bpy.data.meshes.new(name)
    if isinstance(faces, np.ndarray):
        sizes = np.full(len(faces), faces.shape[1], dtype=np.int64)
        flat = faces.ravel()
    else:
        sizes = np.array([len(f) for f in faces], dtype=np.int64)
        flat = np.array([i for f in faces for i in f], dtype=np.int64)
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set('co', np.asarray(vertices, dtype=np.float64).ravel())
    mesh.loops.add(len(flat))
    mesh.loops.foreach_set('vertex_index', flat.astype(np.int32))
    mesh.polygons.add(len(sizes))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int32)
    mesh.polygons.foreach_set('loop_start', starts)
    mesh.update()
    if mesh.validate():
        raise RuntimeError(f'mesh {name}: invalid geometry')
    return mesh

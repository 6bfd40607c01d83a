# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The observed surface: the part of the world the cameras saw, from the exact positions.

Every rendered frame has the world position of the surface at each pixel
(``<stamp>.positions.npy``, NaN where no surface). Their union, on a voxel grid
(default 5 mm, finer than the 1 cm threshold it serves), is the ground truth that a
reconstruction's completeness is measured against: the share of what the cameras
could see, not of the whole 191 m world. Each point is the mean of the positions in
its voxel and carries the number of frames that saw the voxel.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.render.job import frame_files

__all__ = ['observed_surface', 'write_observed', 'VOXEL_M']

VOXEL_M = 0.005


def observed_surface(layout: DatasetLayout, frames: list[tuple[str, int]],
                     voxel_m: float = VOXEL_M) -> tuple[np.ndarray, np.ndarray]:
    """Union of the surfaces seen in ``frames`` ((render key, stamp)): points and counts."""
    keys_all, sum_all, n_all = [], [], []
    for key, stamp in frames:
        positions = np.load(frame_files(layout.frames_raw, key, stamp)['positions.npy'])
        points = positions.reshape(-1, 3).astype(np.float64)
        points = points[np.all(np.isfinite(points), axis=1)]
        if not len(points):
            continue
        cells = np.floor(points / voxel_m).astype(np.int64)
        unique, inverse = np.unique(cells, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        total = np.zeros((len(unique), 3))
        np.add.at(total, inverse, points)
        keys_all.append(unique)
        sum_all.append(total)
        n_all.append(np.bincount(inverse, minlength=len(unique)))
    if not keys_all:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    cells = np.concatenate(keys_all)
    unique, inverse = np.unique(cells, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    total = np.zeros((len(unique), 3))
    np.add.at(total, inverse, np.concatenate(sum_all))
    count = np.bincount(inverse, weights=np.concatenate(n_all), minlength=len(unique))
    seen = np.bincount(inverse, minlength=len(unique))      # each frame lists a voxel once
    return total / count[:, None], seen.astype(np.int64)


def write_observed(layout: DatasetLayout, frames: list[tuple[str, int]], path: Path,
                   voxel_m: float = VOXEL_M) -> tuple[np.ndarray, np.ndarray]:
    """Compute the observed surface of ``frames`` and write it as a PLY point cloud."""
    from uw_dataset.io.ply import write_point_cloud
    points, counts = observed_surface(layout, frames, voxel_m)
    write_point_cloud(path, points, counts)
    return points, counts

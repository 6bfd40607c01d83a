# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The observed surface: the part of the world the cameras saw, from the exact positions.

Every rendered frame has the world position of the surface at each pixel
(``<stamp>.positions.npy``, NaN where no surface). Their union, on a voxel grid
(default 5 mm, finer than the 1 cm threshold it serves), is the ground truth that a
reconstruction's completeness is measured against: the share of what the cameras
could see, not of the whole 191 m world. Each point is the mean of the positions in
its voxel and carries the number of frames that saw the voxel.
:func:`write_sequence_observed` writes the union over every rendered frame of every
camera to ``OUT/scene/observed.ply``; ``reconstruct`` writes its own frames' union
next to its model.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.render.job import frame_files

__all__ = ['observed_surface', 'write_observed', 'write_sequence_observed', 'VOXEL_M']

VOXEL_M = 0.005


_BITS = 21                                  # per axis: +-2^20 voxels (+-5.2 km at 5 mm)
_OFFSET = 1 << (_BITS - 1)


def _keys(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """One int64 per point: its voxel's three indices packed into 21 bits each."""
    cells = np.floor(points / voxel_m).astype(np.int64) + _OFFSET
    if cells.min() < 0 or cells.max() >= 1 << _BITS:
        raise ValueError(f'observed surface: a point beyond +-{_OFFSET * voxel_m:g} m')
    return (cells[:, 0] << (2 * _BITS)) | (cells[:, 1] << _BITS) | cells[:, 2]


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
        unique, inverse = np.unique(_keys(points, voxel_m), return_inverse=True)
        keys_all.append(unique)
        sum_all.append(np.column_stack([np.bincount(inverse, points[:, k], len(unique))
                                        for k in range(3)]))
        n_all.append(np.bincount(inverse, minlength=len(unique)))
    if not keys_all:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    unique, inverse = np.unique(np.concatenate(keys_all), return_inverse=True)
    sums = np.concatenate(sum_all)
    total = np.column_stack([np.bincount(inverse, sums[:, k], len(unique)) for k in range(3)])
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


def write_sequence_observed(layout: DatasetLayout, voxel_m: float = VOXEL_M,
                            computed: tuple[list[tuple[str, int]], Path] | None = None
                            ) -> Path | None:
    """Write the union of every rendered frame's surface (all cameras); None if none here.

    ``computed``: (frames, file) of a surface already written; when its frames are
    every rendered frame, the file is hard-linked instead of computed again.
    """
    from uw_dataset.render.job import RenderJob
    if not layout.render_job.is_file():
        return None
    job = RenderJob.load(layout.render_job)
    frames = [(f.camera, f.stamp_ns) for f in job.frames
              if frame_files(layout.frames_raw, f.camera, f.stamp_ns)['positions.npy'].is_file()]
    if not frames:
        return None
    target = layout.observed_surface
    if computed is not None and set(computed[0]) == set(frames):
        target.unlink(missing_ok=True)
        os.link(computed[1], target)
    else:
        write_observed(layout, frames, target, voxel_m)
    return target

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The observed surface: the union of what the frames saw, counted per voxel, as PLY."""
from __future__ import annotations

import numpy as np
import pytest

from uw_dataset.io.ply import read_point_cloud, write_point_cloud
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.observed import observed_surface, write_observed
from uw_dataset.render.job import frame_files


def _frame(layout: DatasetLayout, stamp: int, x0: float) -> None:
    """A 20 x 10 pixel view of the floor z = 0 from x0 to x0 + 0.19 m (1 cm pixels)."""
    u, v = np.meshgrid(np.arange(20), np.arange(10))
    positions = np.stack([x0 + 0.01 * u + 0.005, 0.01 * v + 0.005, np.zeros_like(u)],
                         axis=2).astype(np.float32)
    positions[0, 0] = np.nan                            # a pixel that saw open water
    path = frame_files(layout.frames_raw, 'mav0_cam0', stamp)['positions.npy']
    path.parent.mkdir(parents=True, exist_ok=True)
    np.save(path, positions)


def test_union_counts_the_frames_that_saw_each_voxel(tmp_path):
    layout = DatasetLayout(tmp_path)
    _frame(layout, 0, 0.0)
    _frame(layout, 1, 0.10)                            # overlaps the first by 10 columns
    points, counts = observed_surface(layout, [('mav0_cam0', 0), ('mav0_cam0', 1)],
                                      voxel_m=0.01)
    assert len(points) == 30 * 10 - 1                  # 0.30 m x 0.10 m, one NaN corner
    assert np.allclose(points[:, 2], 0.0)
    overlap = (points[:, 0] > 0.10) & (points[:, 0] < 0.20)
    # both frames saw the overlap but for the second frame's NaN pixel
    assert np.sum(counts[overlap] == 2) == 99 and np.all(counts[~overlap] == 1)
    assert counts.sum() == 2 * 200 - 2


def test_point_cloud_ply_reads_back_and_in_trimesh(tmp_path):
    trimesh = pytest.importorskip('trimesh')
    layout = DatasetLayout(tmp_path)
    _frame(layout, 0, 0.0)
    points, counts = write_observed(layout, [('mav0_cam0', 0)], tmp_path / 'o.ply', 0.01)
    again, again_counts = read_point_cloud(tmp_path / 'o.ply')
    assert np.allclose(again, points, atol=1e-6) and np.array_equal(again_counts, counts)
    cloud = trimesh.load(tmp_path / 'o.ply')
    assert np.allclose(np.asarray(cloud.vertices), points, atol=1e-6)
    write_point_cloud(tmp_path / 'empty.ply', np.zeros((0, 3)), np.zeros(0))
    assert read_point_cloud(tmp_path / 'empty.ply')[0].shape == (0, 3)

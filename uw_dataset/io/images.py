# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Image codecs of the dataset: KITTI uint16 depth, 16-bit normals, Blender's pass EXRs."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.errors import DatasetError

U16Array = NDArray[np.uint16]

__all__ = ['KITTI_DEPTH_SCALE', 'depth_to_kitti', 'normals_to_png16', 'read_passes']

KITTI_DEPTH_SCALE = 256.0


def depth_to_kitti(depth_m: NDArray[np.floating[Any]]) -> U16Array:
    """uint16 KITTI depth: round(256 d), 0 where invalid or beyond 255.996 m."""
    scaled = np.round(np.nan_to_num(depth_m, nan=0.0) * KITTI_DEPTH_SCALE)
    scaled[(scaled < 1) | (scaled > 65535)] = 0
    kitti: U16Array = scaled.astype(np.uint16)
    return kitti


def normals_to_png16(normals: NDArray[np.floating[Any]]) -> U16Array:
    """(H, W, 3) unit normals -> uint16 (n + 1) / 2 * 65535; invalid pixels 0."""
    valid = np.all(np.isfinite(normals), axis=2)
    out = np.round((np.nan_to_num(normals) + 1.0) / 2.0 * 65535.0)
    out[~valid] = 0
    png16: U16Array = np.clip(out, 0, 65535).astype(np.uint16)
    return png16


def read_passes(path: Path) -> dict[str, NDArray[np.floating[Any]]]:
    """Read a Blender 5 multilayer EXR (one part per pass) into {pass name: (H, W, C)}."""
    import OpenEXR
    try:
        with OpenEXR.File(str(path)) as exr:
            out = {}
            for part in exr.parts:
                for name, channel in part.channels.items():   # 'ViewLayer.Volume Direct'
                    out[name.split('.', 1)[1] if '.' in name else name] = \
                        np.asarray(channel.pixels)
    except Exception as exc:  # noqa: BLE001 - OpenEXR raises plain RuntimeErrors
        raise DatasetError(f'{path}: cannot read the passes EXR: {exc}') from None
    return out

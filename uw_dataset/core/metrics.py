# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Figures of merit for a trajectory: step-response and smoothness measures."""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['settling_time_s', 'overshoot', 'max_step_change', 'closest_approach']


def settling_time_s(t_s: FloatArray, y: FloatArray, target: float, start: float,
                    band: float = 0.02) -> float:
    """First time after which |y - target| stays within band * |target - start|."""
    tolerance = band * abs(target - start)
    outside = np.nonzero(np.abs(y - target) > tolerance)[0]
    if outside.size == 0:
        return float(t_s[0])
    if outside[-1] + 1 >= y.size:
        return float('inf')
    return float(t_s[outside[-1] + 1])


def overshoot(y: FloatArray, target: float, start: float) -> float:
    """Largest excursion beyond the target as a fraction of the step size."""
    step = target - start
    beyond = (y - target) * np.sign(step)
    return float(max(0.0, np.max(beyond)) / abs(step))


def max_step_change(values: FloatArray) -> FloatArray:
    """Per column, the largest |x[k+1] - x[k]| (sample-to-sample jump)."""
    if values.shape[0] < 2:
        return np.zeros(values.shape[1])
    return np.asarray(np.max(np.abs(np.diff(values, axis=0)), axis=0), dtype=np.float64)


def closest_approach(poses: FloatArray, target: FloatArray) -> float:
    """Smallest 6-DOF L2 distance of any pose to ``target`` (m and rad mixed)."""
    return float(np.min(np.linalg.norm(poses - target[None, :], axis=1)))

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Waypoint handover (thesis section 2.5), compiled with numba.

Distances are L2 norms over the 6-vector pose [x, y, z, roll, pitch, yaw],
mixing metres and radians exactly as the thesis does.

Two decisions on top of the thesis text (see README, "Thesis errata"):

* Eq. (2.21) as printed, x = l(tau, r) / l(r-1, r), gives x = 1 at the start of a
  segment and would aim the vehicle at the *next* waypoint first -- the opposite
  of what section 2.5.2 and fig. 2.5 describe ("when eta_r is reached, the
  reference is almost completely weighted to eta_r+1"). We use the progress
  x = 1 - l(tau, r) / l(r-1, r), clamped to [0, 1]. A zero-length segment gives
  x = 1 instead of a division by zero.
* The second condition, eq. (2.23), fires when the vehicle *passes into* the
  sphere of radius l(r, r+1) around eta_r+1 (the wording of the text), i.e. on
  the step it crosses from outside to inside. Testing mere inside-ness would skip
  a waypoint whenever the path doubles back (the vehicle already starts inside).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from uw_dataset.core.jit_linalg import no_refcount_jit

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['REASON_THRESHOLD', 'REASON_DISTANCE', 'REASON_FINAL', 'REASON_NAMES',
           'distance', 'soft_reference', 'handover']

REASON_THRESHOLD = 1
REASON_DISTANCE = 2
REASON_FINAL = 3
REASON_NAMES = {REASON_THRESHOLD: 'threshold', REASON_DISTANCE: 'distance',
                REASON_FINAL: 'final'}

# Index of the fields of the integer handover state vector.
ACTIVE = 0          # index r of the waypoint currently aimed at
FINAL_REACHED = 1   # 1 once the last waypoint is within its threshold
OUTSIDE_NEXT = 2    # -1 unknown, 0 inside, 1 outside the eq. (2.23) sphere
STATE_SIZE = 3

_MIN_SEGMENT = 1e-12


@no_refcount_jit(error_model='python')
def distance(a: FloatArray, b: FloatArray) -> float:
    """L2 distance between two 6-vectors."""
    total = 0.0
    for i in range(a.shape[0]):
        diff = a[i] - b[i]
        total += diff * diff
    return float(np.sqrt(total))


@no_refcount_jit(error_model='python')
def soft_reference(waypoints: FloatArray, active: int, pose: FloatArray, degree: int,
                   out: FloatArray) -> None:
    """Write the blended reference of eq. (2.22) into ``out``.

    For the last waypoint (no successor) the reference is the waypoint itself.
    """
    n = waypoints.shape[0]
    if active >= n - 1:
        for i in range(6):
            out[i] = waypoints[active, i]
        return
    segment = distance(waypoints[active], waypoints[active - 1])
    if segment < _MIN_SEGMENT:
        x = 1.0
    else:
        x = 1.0 - distance(waypoints[active], pose) / segment
        x = min(max(x, 0.0), 1.0)
    weight = x ** degree
    for i in range(6):
        out[i] = (1.0 - weight) * waypoints[active, i] + weight * waypoints[active + 1, i]


@no_refcount_jit(error_model='python')
def handover(waypoints: FloatArray, thresholds: FloatArray, use_distance: bool,
             pose: FloatArray, state: IntArray) -> int:
    """Advance the active waypoint if a handover condition holds for ``pose``.

    Args:
        waypoints: (n, 6) poses; index 0 is the start pose.
        thresholds: (n,) e_threshold per waypoint.
        use_distance: Apply the second condition, eq. (2.23).
        pose: Current 6-vector pose.
        state: int64 state vector (ACTIVE, FINAL_REACHED, OUTSIDE_NEXT), updated.

    Returns:
        0 when nothing happened, else the REASON_* code of the handover.
    """
    if state[FINAL_REACHED] == 1:
        return 0
    n = waypoints.shape[0]
    active = state[ACTIVE]
    if distance(waypoints[active], pose) <= thresholds[active]:
        if active == n - 1:
            state[FINAL_REACHED] = 1
            return REASON_FINAL
        state[ACTIVE] = active + 1
        state[OUTSIDE_NEXT] = -1
        return REASON_THRESHOLD
    if use_distance and active < n - 1:
        radius = distance(waypoints[active + 1], waypoints[active])
        outside = 1 if distance(waypoints[active + 1], pose) > radius else 0
        was_outside = state[OUTSIDE_NEXT]
        state[OUTSIDE_NEXT] = outside
        if was_outside == 1 and outside == 0:
            state[ACTIVE] = active + 1
            state[OUTSIDE_NEXT] = -1
            return REASON_DISTANCE
    return 0

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Euler-angle kinematics of base.rotations for compiled loops (numba).

R = Rz Ry Rx of theta = [roll, pitch, yaw] (base.rotations.euler_xyz_matrix) and the
Euler rates of a body angular velocity, dtheta/dt = T(theta) omega_B (the inverse of the
E(theta) that base.rotations.body_rates applies). Shared by the Fossen vehicle and the
velocity reference, which integrate them per sim step.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from numba import njit

from uw_dataset.core.jit_linalg import no_refcount_jit

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['rotation', 'rotation_into', 'rotation_rates_into', 'euler_rates']


@njit(cache=True, error_model='numpy')
def rotation(theta: FloatArray) -> FloatArray:
    """R = Rz Ry Rx of three Euler angles (as base.rotations.euler_xyz_matrix)."""
    r = np.empty((3, 3))
    rotation_into(theta, r)
    return r


@no_refcount_jit(inline=True)
def _fill_rotation(cx: float, sx: float, cy: float, sy: float, cz: float, sz: float,
                   r: FloatArray) -> None:
    """Write Rz Ry Rx from the angles' cosines and sines into ``r`` (3, 3)."""
    r[0, 0], r[0, 1], r[0, 2] = cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx
    r[1, 0], r[1, 1], r[1, 2] = sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx
    r[2, 0], r[2, 1], r[2, 2] = -sy, cy * sx, cy * cx


@no_refcount_jit(inline=True)
def _fill_rates(cx: float, sx: float, cy: float, ty: float, omega: FloatArray,
                out: FloatArray) -> None:
    """Write T(theta) omega from cos, sin of roll and cos, tan of pitch into ``out``."""
    p, q, r = omega[0], omega[1], omega[2]
    out[0] = p + (sx * q + cx * r) * ty
    out[1] = cx * q - sx * r
    out[2] = (sx * q + cx * r) / cy


@no_refcount_jit(inline=True)
def rotation_into(theta: FloatArray, r: FloatArray) -> None:
    """Write R = Rz Ry Rx of three Euler angles into ``r`` (3, 3)."""
    _fill_rotation(math.cos(theta[0]), math.sin(theta[0]), math.cos(theta[1]),
                   math.sin(theta[1]), math.cos(theta[2]), math.sin(theta[2]), r)


@no_refcount_jit(inline=True)
def rotation_rates_into(theta: FloatArray, omega: FloatArray, r: FloatArray,
                        rates: FloatArray, trig: FloatArray) -> None:
    """Do rotation_into and euler_rates at once (their sines and cosines computed once).

    ``trig`` (>= 4,): cos and sin of roll and pitch are written there too.
    """
    cx, sx = math.cos(theta[0]), math.sin(theta[0])
    cy, sy = math.cos(theta[1]), math.sin(theta[1])
    trig[0], trig[1], trig[2], trig[3] = cx, sx, cy, sy
    _fill_rotation(cx, sx, cy, sy, math.cos(theta[2]), math.sin(theta[2]), r)
    _fill_rates(cx, sx, cy, math.tan(theta[1]), omega, rates)


@no_refcount_jit(inline=True)
def euler_rates(theta: FloatArray, omega: FloatArray, out: FloatArray) -> None:
    """Write dtheta/dt = T(theta) omega_B into ``out`` (3,)."""
    _fill_rates(math.cos(theta[0]), math.sin(theta[0]), math.cos(theta[1]),
                math.tan(theta[1]), omega, out)

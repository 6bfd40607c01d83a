# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The velocity reference: a body-velocity setpoint integrated into a moving pose reference.

A setpoint nu_ref = [surge, sway, heave (m/s), roll, pitch, yaw rate (rad/s)] is a
body velocity of the *reference* frame. The reference pose starts at the first
waypoint and moves, one sim step at a time (explicit Euler at f_sim, in sequence, so
any chunking gives the same numbers), by

    p_ref  += dt R(theta_ref) v_ref,     theta_ref += dt T(theta_ref) omega_ref

with R = Rz Ry Rx and T the Euler-rate matrix of that order. The controllers track the
moving pose (both models) and the Fossen controller also the velocity itself, so a
held setpoint becomes the vehicle's velocity once the transient has passed, and a
zero setpoint holds the pose (station keeping).

pilot.csv (core/pilot.py) holds the setpoints over time.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from numba import njit

from uw_dataset.core.euler_jit import euler_rates, rotation

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['VelocityReference']


@njit(cache=True)
def _integrate(pose: FloatArray, setpoints: FloatArray, dt: float, ref_pose: FloatArray,
               ref_vel: FloatArray) -> None:
    rates = np.empty(3)
    for k in range(setpoints.shape[0]):
        for i in range(6):
            ref_pose[k, i] = pose[i]
            ref_vel[k, i] = setpoints[k, i]
        r_wb = rotation(pose[3:6])
        euler_rates(pose[3:6], setpoints[k, 3:6], rates)
        for i in range(3):
            pose[i] += dt * (r_wb[i, 0] * setpoints[k, 0] + r_wb[i, 1] * setpoints[k, 1]
                             + r_wb[i, 2] * setpoints[k, 2])
        for i in range(3):
            pose[3 + i] += dt * rates[i]


class VelocityReference:
    """The moving pose reference of a velocity setpoint stream, advanced in steps."""

    def __init__(self, start_pose: FloatArray, sim_hz: int) -> None:
        self.pose = np.array(start_pose, dtype=float)
        self.dt = 1.0 / sim_hz

    def advance(self, setpoints: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Return the (n, 6) reference poses and velocities of the next n steps."""
        setpoints = np.ascontiguousarray(setpoints, dtype=float)
        ref_pose = np.empty_like(setpoints)
        ref_vel = np.empty_like(setpoints)
        _integrate(self.pose, setpoints, self.dt, ref_pose, ref_vel)
        return ref_pose, ref_vel

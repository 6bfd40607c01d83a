# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Fossen vehicle's closed loop, compiled (numba), one chunk of sim steps per call.

fossen_control.py's LQR flying fossen_dynamics.py's equations (as simulate._run_chunk).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uw_dataset.core import waypoints as wp
from uw_dataset.core.euler_jit import euler_rates, rotation_into, rotation_rates_into
from uw_dataset.core.fossen_dynamics import (TRIG, WORK_ROWS, coriolis_into, current_into,
                                             derivative_after_rotation, restoring_into,
                                             rk4_after_first)
from uw_dataset.core.jit_linalg import no_refcount_jit, cross_into, mat_t_mat, mat_t_vec, mat_vec

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['run_fossen_chunk', 'chunk_scratch', 'trajectory_row']


@no_refcount_jit(inline=True)
def _log_rotation_into(r: FloatArray, out: FloatArray) -> None:
    """Write the rotation vector of a rotation matrix (angle < pi) into ``out``."""
    cos_angle = min(1.0, max(-1.0, 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)))
    angle = math.acos(cos_angle)
    scale = 0.5 if angle < 1e-7 else angle / (2.0 * max(math.sin(angle), 1e-12))
    out[0] = scale * (r[2, 1] - r[1, 2])
    out[1] = scale * (r[0, 2] - r[2, 0])
    out[2] = scale * (r[1, 0] - r[0, 1])


@no_refcount_jit(inline=True)
def _clamp_norm(v: FloatArray, limit: float) -> None:
    """Scale ``v`` (3,) in place to length ``limit`` if it is longer."""
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if norm > limit:
        ratio = limit / norm
        for i in range(3):
            v[i] = v[i] * ratio


@no_refcount_jit(inline=True)
def _fit_limits(f_first: FloatArray, f_rest: FloatArray, f_max: FloatArray,
                out: FloatArray) -> None:
    """Write f_first + s f_rest with the largest s in [0, 1] inside the limits into ``out``.

    f_first is scaled down itself (in place) if it alone does not fit.
    """
    worst = 1.0
    for i in range(f_first.shape[0]):
        worst = max(worst, abs(f_first[i]) / f_max[i])
    for i in range(f_first.shape[0]):
        f_first[i] = f_first[i] / worst
    scale = 1.0
    for i in range(f_first.shape[0]):
        if f_rest[i] != 0.0:
            room = (math.copysign(f_max[i], f_rest[i]) - f_first[i]) / f_rest[i]
            scale = min(scale, max(room, 0.0))
    for i in range(f_first.shape[0]):
        out[i] = f_first[i] + scale * f_rest[i]


# rows of the controller's scratch (_CONTROL_ROWS x 12)
_X, _E, _REL, _TAU, _C1, _C2, _FIRST, _REST, _FA, _FB, _S1, _S2 = range(12)
_CONTROL_ROWS = 12


@no_refcount_jit()
def _command(state: FloatArray, ref: FloatArray, ref_vel: FloatArray, k_mat: FloatArray,
             alloc: FloatArray, f_max: FloatArray, limits: FloatArray, weight: float,
             buoyancy: float, cg: FloatArray, cb: FloatArray, d_lin: FloatArray,
             d_quad: FloatArray, m_rb: FloatArray, m_a: FloatArray, current_b: FloatArray,
             r_wb: FloatArray, mats: FloatArray, cw: FloatArray, f_cmd: FloatArray) -> None:
    """Write the thrust command of the LQR with feed-forward into ``f_cmd``.

    ``r_wb``: the vehicle's rotation (3, 3); ``mats`` (2, 3, 3) and ``cw`` (_CONTROL_ROWS,
    max(12, n)) scratch.
    """
    x, e = cw[_X], cw[_E]
    for i in range(3):
        e[i] = state[i] - ref[i]
    mat_t_vec(r_wb, e[:3], x[:3])
    _clamp_norm(x[:3], limits[0])
    rotation_into(ref[3:6], mats[0])
    mat_t_mat(mats[0], r_wb, mats[1])
    _log_rotation_into(mats[1], x[3:6])
    _clamp_norm(x[3:6], limits[1])
    for i in range(6):
        x[6 + i] = state[6 + i] - ref_vel[i]
    # feed-forward: what holds the reference velocity against the water (current known)
    rel = cw[_REL]
    for i in range(6):
        rel[i] = ref_vel[i]
    for i in range(3):
        rel[i] -= current_b[i]
    tau = cw[_TAU]
    mat_vec(k_mat, x, tau)
    coriolis_into(m_rb, ref_vel, cw[_S1], cw[_S2], cw[_C1])
    coriolis_into(m_a, rel, cw[_S1], cw[_S2], cw[_C2])
    for i in range(6):
        tau[i] = -tau[i] + cw[_C1, i] + cw[_C2, i] + (d_lin[i] + d_quad[i] * abs(rel[i])) * rel[i]
    # attitude and heave first (and the restoring forces), then surge, sway and yaw
    first, rest = cw[_FIRST], cw[_REST]
    restoring_into(r_wb, weight, buoyancy, cg, cb, first)
    for i in range(6):
        if i in (2, 3, 4):
            first[i] += tau[i]
            rest[i] = 0.0
        else:
            rest[i] = tau[i]
    n = alloc.shape[0]
    mat_vec(alloc, first[:6], cw[_FA, :n])
    mat_vec(alloc, rest[:6], cw[_FB, :n])
    _fit_limits(cw[_FA, :n], cw[_FB, :n], f_max, f_cmd)


@no_refcount_jit()
def _reference(k: int, k_base: int, use_ref: bool, waypoints: FloatArray, thresholds: FloatArray,
               soft: bool, degree: int, use_distance: bool, end_at_last: bool, hold_steps: int,
               hstate: IntArray, sstate: IntArray, state: FloatArray, ref_pose: FloatArray,
               ref_vel: FloatArray, ref: FloatArray, nu_ref: FloatArray, ev_k: IntArray,
               ev_index: IntArray, ev_reason: IntArray) -> None:
    """Write the reference pose (and velocity) of step k: the waypoints' or the given one."""
    if use_ref:
        for i in range(6):
            ref[i] = ref_pose[k - k_base, i]
            nu_ref[i] = ref_vel[k - k_base, i]
        return
    pose = state[:6]
    before = hstate[wp.ACTIVE]
    reason = wp.handover(waypoints, thresholds, use_distance, pose, hstate)
    if reason != 0:
        n = sstate[1]
        ev_k[n] = k
        ev_index[n] = before
        ev_reason[n] = reason
        sstate[1] = n + 1
        if reason == wp.REASON_FINAL and end_at_last:
            sstate[0] = min(sstate[0], k + hold_steps)
    active = hstate[wp.ACTIVE]
    if soft:
        wp.soft_reference(waypoints, active, pose, degree, ref)
    else:
        for i in range(6):
            ref[i] = waypoints[active, i]


Scratch = tuple[FloatArray, ...]


def chunk_scratch(n: int) -> Scratch:
    """Return the scratch arrays of :func:`run_fossen_chunk` for a state of ``n`` values."""
    return (np.empty(6), np.zeros(6), np.zeros((WORK_ROWS, 6)), np.zeros((3, 3)),
            np.zeros((6, n)), np.zeros((2, 3, 3)), np.zeros((_CONTROL_ROWS, max(12, n))),
            np.zeros(n - 12), np.zeros((4, 3)))


@no_refcount_jit()
def run_fossen_chunk(k_first: int, k_limit: int, state: FloatArray, hstate: IntArray,
                     sstate: IntArray, waypoints: FloatArray, thresholds: FloatArray, soft: bool,
                     degree: int, use_distance: bool, end_at_last: bool, hold_steps: int,
                     use_ref: bool, ref_pose: FloatArray, ref_vel: FloatArray, k_mat: FloatArray,
                     alloc: FloatArray, f_max: FloatArray, limits: FloatArray, dt: float,
                     m_rb: FloatArray, m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray,
                     d_quad: FloatArray, weight: float, buoyancy: float, cg: FloatArray,
                     cb: FloatArray, thrust: FloatArray, lag: FloatArray, field: FloatArray,
                     out: FloatArray, k_base: int, ev_k: IntArray, ev_index: IntArray,
                     ev_reason: IntArray, scratch: Scratch) -> int:
    """Advance the closed loop over steps k_first .. k_limit - 1 (as simulate._run_chunk).

    Row k of ``out`` (from k_base): TRAJECTORY_COLUMNS[1:] (:func:`trajectory_row`).
    Nothing is allocated: every product writes into ``scratch`` (:func:`chunk_scratch`).
    """
    ref, nu_ref, w, r_wb, stages, mats, cw, f_cmd, vec = scratch
    k = k_first
    while k < k_limit:
        _reference(k, k_base, use_ref, waypoints, thresholds, soft, degree, use_distance,
                   end_at_last, hold_steps, hstate, sstate, state, ref_pose, ref_vel, ref,
                   nu_ref, ev_k, ev_index, ev_reason)
        t = k * dt
        rate = stages[1]      # the step's derivative: its rotation first, for the command too
        rotation_rates_into(state[3:6], state[9:12], r_wb, rate[3:6], w[TRIG])
        mat_vec(r_wb, state[6:9], vec[0])
        current_into(field, state[:3], t, vec[0], vec[1], vec[2])
        mat_t_vec(r_wb, vec[1], vec[3])
        _command(state, ref, nu_ref, k_mat, alloc, f_max, limits, weight, buoyancy, cg, cb,
                 d_lin, d_quad, m_rb, m_a, vec[3], r_wb, mats, cw, f_cmd)
        for i in range(lag.shape[0]):
            if lag[i] <= 0.0:
                state[12 + i] = f_cmd[i]
        derivative_after_rotation(state, f_cmd, t, m_rb, m_a, m_inv, d_lin, d_quad, weight,
                                  buoyancy, cg, cb, thrust, lag, field, rate, w, r_wb)
        trajectory_row(state, rate, r_wb, thrust, vec, w[TRIG], out[k - k_base])
        if k >= sstate[0]:
            sstate[2] = 1
            return k + 1
        rk4_after_first(state, f_cmd, t, dt, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy,
                        cg, cb, thrust, lag, field, w, r_wb, stages)
        k += 1
    return k


@no_refcount_jit()
def trajectory_row(state: FloatArray, rate: FloatArray, r_wb: FloatArray, thrust: FloatArray,
                   vec: FloatArray, trig: FloatArray, row: FloatArray) -> None:
    """Write one TRAJECTORY_COLUMNS[1:] row from the state and its derivative.

    [p, theta, dp/dt = R v, dtheta/dt = T(theta) omega, d2p/dt2 = R (dv/dt + omega x v),
    d2theta/dt2, tau = B_thr f]. The Euler accelerations invert domega_B = E(theta)
    d2theta/dt2 + dE/dt dtheta/dt (the kinematics base.rotations.body_rates applies), with
    T = E^-1 in closed form, so the sensors recover omega_B and domega_B (to rounding).
    ``trig``: cos, sin of roll and pitch (what rotation_rates_into wrote); ``vec`` (4, 3):
    scratch.
    """
    for i in range(6):
        row[i] = state[i]
    for i in range(6):
        row[6 + i] = rate[i]
    cross_into(state[9:12], state[6:9], vec[0])
    for i in range(3):
        vec[1, i] = rate[6 + i] + vec[0, i]
    mat_vec(r_wb, vec[1], row[12:15])
    cx, sx, cy, sy = trig[0], trig[1], trig[2], trig[3]
    dx, dy, dz = rate[3], rate[4], rate[5]
    vec[2, 0] = rate[9] - (-cy * dy * dz)
    vec[2, 1] = rate[10] - (-sx * dx * dy + (cx * cy * dx - sx * sy * dy) * dz)
    vec[2, 2] = rate[11] - (-cx * dx * dy + (-sx * cy * dx - cx * sy * dy) * dz)
    euler_rates(state[3:6], vec[2], row[15:18])
    mat_vec(thrust, state[12:], row[18:24])

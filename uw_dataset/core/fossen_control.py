# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Fossen vehicle's controller and its stepper (the ``model: fossen`` VCS).

Controller (digital at f_sim): LQR on the model linearised at rest with the
restoring forces compensated, x = [e (6), nu - nu_ref (6)], A = [[0, I], [0,
-M^-1 D_l]], B = [0; M^-1], K = lqr(A, B, Q, R). The error is taken in the body frame,
e = [R^T (p - p_ref), log(R_ref^T R)], so the gains hold at any heading, each part
clamped to a length (``max_position_error_m``, ``max_attitude_error_rad``) so a far
waypoint asks for a cruise speed, not for full thrust; then

    tau_cmd = -K x + g(eta) + C_RB(nu_ref) nu_ref + C_A(nu_r*) nu_r* + D(nu_r*) nu_r*,
    f_cmd = B_thr^+ tau_cmd,    nu_r* = nu_ref - [R^T v_c; 0],

(the controller knows the current, as a DVL water-track estimate would give it, so
the vehicle holds a pose in a current without an offset). Thrust limits: the thrust for
the restoring forces, heave, roll and pitch is allocated first, and surge, sway and yaw
get the largest share of theirs that still fits every thruster's limit. The design is
refused if the linearised loop, thruster lags included, is not stable.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from numba import njit

from uw_dataset.config.fossen import FossenControllerConfig
from uw_dataset.core import waypoints as wp
from uw_dataset.core.controller import lqr
from uw_dataset.core.euler_jit import rotation
from uw_dataset.core.fossen import (FossenModel, coriolis_times, current_at, restoring,
                                    rk4_step, state_derivative)
from uw_dataset.base.rotations import body_rates, euler_xyz_matrix
from uw_dataset.errors import ConfigError

__all__ = ['FossenDesign', 'design_fossen', 'run_fossen_chunk', 'fossen_trajectory_rows']


@dataclasses.dataclass(frozen=True)
class FossenDesign:
    """LQR gain, thrust allocation and the poles of the linearised closed loop."""

    K: np.ndarray
    allocation: np.ndarray
    closed_loop_poles: np.ndarray
    error_limits: np.ndarray


def _closed_loop(model: FossenModel, k_mat: np.ndarray, alloc: np.ndarray) -> np.ndarray:
    n = model.thrust_matrix.shape[1]
    lagged = model.time_constant_s > 0.0
    a = np.zeros((12 + n, 12 + n))
    a[:6, 6:12] = np.eye(6)
    a[6:12, 6:12] = -model.M_inv @ np.diag(model.d_lin)
    # thrusters: df/dt = (alloc (-K x) - f) / T, or f = alloc (-K x) without lag
    direct = model.thrust_matrix[:, ~lagged] @ alloc[~lagged] @ -k_mat
    a[6:12, :12] += model.M_inv @ direct
    a[6:12, 12:] = model.M_inv @ model.thrust_matrix * lagged
    inv_lag = np.where(lagged, 1.0 / np.where(lagged, model.time_constant_s, 1.0), 0.0)
    a[12:, :12] = inv_lag[:, None] * (alloc @ -k_mat)
    a[12:, 12:] = -np.diag(np.where(lagged, inv_lag, 1.0))
    return a


def design_fossen(model: FossenModel, cfg: FossenControllerConfig) -> FossenDesign:
    """Design the LQR; ConfigError if it fails or the loop with thruster lags is unstable."""
    a = np.zeros((12, 12))
    a[:6, 6:] = np.eye(6)
    a[6:, 6:] = -model.M_inv @ np.diag(model.d_lin)
    b = np.vstack([np.zeros((6, 6)), model.M_inv])
    q = np.diag(list(cfg.Q[0::2]) + list(cfg.Q[1::2]))
    try:
        k_mat = lqr(a, b, q, np.diag(cfg.R))
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ConfigError(f'controller.Q: LQR design failed: {exc}') from None
    alloc = np.linalg.pinv(model.thrust_matrix)
    poles = np.linalg.eigvals(_closed_loop(model, k_mat, alloc))
    worst = float(np.max(poles.real))
    if worst >= 0.0:
        raise ConfigError(f'controller: the closed loop with the thruster lags is unstable '
                          f'(pole real part {worst:.4g}); lower Q, raise R or shorten '
                          'vehicle.time_constant_s')
    return FossenDesign(K=k_mat, allocation=alloc, closed_loop_poles=poles,
                        error_limits=np.array([cfg.max_position_error_m,
                                               cfg.max_attitude_error_rad]))


@njit(cache=True)
def _log_rotation(r: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix (angle < pi)."""
    cos_angle = min(1.0, max(-1.0, 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)))
    angle = math.acos(cos_angle)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    scale = 0.5 if angle < 1e-7 else angle / (2.0 * max(math.sin(angle), 1e-12))
    return scale * v


@njit(cache=True)
def _clamp_norm(v: np.ndarray, limit: float) -> np.ndarray:
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return v * (limit / norm) if norm > limit else v


@njit(cache=True)
def _fit_limits(f_first: np.ndarray, f_rest: np.ndarray, f_max: np.ndarray) -> np.ndarray:
    """Return f_first + s f_rest with the largest s in [0, 1] inside the limits.

    f_first is scaled down itself if it alone does not fit.
    """
    worst = 1.0
    for i in range(f_first.shape[0]):
        worst = max(worst, abs(f_first[i]) / f_max[i])
    f_first = f_first / worst
    scale = 1.0
    for i in range(f_first.shape[0]):
        if f_rest[i] != 0.0:
            room = (math.copysign(f_max[i], f_rest[i]) - f_first[i]) / f_rest[i]
            scale = min(scale, max(room, 0.0))
    return f_first + scale * f_rest


@njit(cache=True)
def _command(state, ref, ref_vel, k_mat, alloc, f_max, limits, weight, buoyancy, cg, cb,
             d_lin, d_quad, m_rb, m_a, current_b) -> np.ndarray:
    r_wb = rotation(state[3:6])
    x = np.empty(12)
    r_bw = np.ascontiguousarray(r_wb.T)
    x[:3] = _clamp_norm(r_bw @ (state[:3] - ref[:3]), limits[0])
    x[3:6] = _clamp_norm(_log_rotation(np.ascontiguousarray(rotation(ref[3:6]).T) @ r_wb),
                         limits[1])
    x[6:] = state[6:12] - ref_vel
    # feed-forward: what holds the reference velocity against the water (current known)
    rel = ref_vel.copy()
    rel[:3] -= current_b
    tau = -(k_mat @ x) + coriolis_times(m_rb, ref_vel) + coriolis_times(m_a, rel) \
        + (d_lin + d_quad * np.abs(rel)) * rel
    # attitude and heave first (and the restoring forces), then surge, sway and yaw
    first = restoring(r_wb, weight, buoyancy, cg, cb)
    rest = np.zeros(6)
    for i in range(6):
        if i in (2, 3, 4):
            first[i] += tau[i]
        else:
            rest[i] = tau[i]
    return _fit_limits(alloc @ first, alloc @ rest, f_max)


@njit(cache=True)
def run_fossen_chunk(k_first, k_limit, state, hstate, sstate, waypoints, thresholds, soft,
                     degree, use_distance, end_at_last, hold_steps, use_ref, ref_pose,
                     ref_vel, k_mat, alloc, f_max, limits, dt, m_rb, m_a, m_inv, d_lin, d_quad,
                     weight, buoyancy, cg, cb, thrust, lag, field, out, k_base, ev_k,
                     ev_index, ev_reason):
    """Advance the closed loop over steps k_first .. k_limit - 1 (as simulate._run_chunk).

    Row k of ``out`` (from k_base): p, theta, nu, dnu/dt, tau = B_thr f.
    """
    ref = np.empty(6)
    nu_ref = np.zeros(6)
    k = k_first
    while k < k_limit:
        pose = state[:6].copy()
        if not use_ref:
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
        else:
            for i in range(6):
                ref[i] = ref_pose[k - k_base, i]
                nu_ref[i] = ref_vel[k - k_base, i]
        t = k * dt
        r_wb = rotation(state[3:6])
        v_w, _ = current_at(field, state[:3], t, r_wb @ state[6:9])
        f_cmd = _command(state, ref, nu_ref, k_mat, alloc, f_max, limits, weight, buoyancy, cg,
                         cb, d_lin, d_quad, m_rb, m_a, np.ascontiguousarray(r_wb.T) @ v_w)
        for i in range(lag.shape[0]):
            if lag[i] <= 0.0:
                state[12 + i] = f_cmd[i]
        rate = state_derivative(state, f_cmd, t, m_rb, m_a, m_inv, d_lin, d_quad, weight,
                                buoyancy, cg, cb, thrust, lag, field)
        row = k - k_base
        out[row, 0:12] = state[0:12]
        out[row, 12:18] = rate[6:12]
        out[row, 18:24] = thrust @ state[12:]
        if k >= sstate[0]:
            sstate[2] = 1
            return k + 1
        state[:] = rk4_step(state, f_cmd, t, dt, m_rb, m_a, m_inv, d_lin, d_quad, weight,
                            buoyancy, cg, cb, thrust, lag, field)
        k += 1
    return k


def _euler_rate_matrix(theta: np.ndarray) -> np.ndarray:
    """E(theta) with omega_B = E dtheta/dt (the inverse of T), (N, 3, 3)."""
    cx, sx = np.cos(theta[:, 0]), np.sin(theta[:, 0])
    cy, sy = np.cos(theta[:, 1]), np.sin(theta[:, 1])
    e = np.zeros((theta.shape[0], 3, 3))
    e[:, 0, 0] = 1.0
    e[:, 0, 2] = -sy
    e[:, 1, 1], e[:, 1, 2] = cx, sx * cy
    e[:, 2, 1], e[:, 2, 2] = -sx, cx * cy
    return e


def fossen_trajectory_rows(rows: np.ndarray) -> np.ndarray:
    """Turn kernel rows [p, theta, nu, dnu, tau] into TRAJECTORY_COLUMNS[1:] rows.

    Rates and accelerations of the Euler angles are solved from the body rates with
    the same kinematics base.rotations.body_rates inverts, so the sensors recover
    omega_B and domega_B exactly (to rounding).
    """
    theta, nu, dnu = rows[:, 3:6], rows[:, 6:12], rows[:, 12:18]
    r_wb = euler_xyz_matrix(theta)
    e = _euler_rate_matrix(theta)
    dtheta = np.linalg.solve(e, nu[:, 3:, None])[:, :, 0]
    _, bias = body_rates(theta, dtheta, np.zeros_like(theta))
    ddtheta = np.linalg.solve(e, (dnu[:, 3:] - bias)[:, :, None])[:, :, 0]
    out = np.empty_like(rows)
    out[:, 0:6] = rows[:, 0:6]
    out[:, 6:9] = np.einsum('nij,nj->ni', r_wb, nu[:, :3])
    out[:, 9:12] = dtheta
    accel_b = dnu[:, :3] + np.cross(nu[:, 3:], nu[:, :3])
    out[:, 12:15] = np.einsum('nij,nj->ni', r_wb, accel_b)
    out[:, 15:18] = ddtheta
    out[:, 18:24] = rows[:, 18:24]
    return out

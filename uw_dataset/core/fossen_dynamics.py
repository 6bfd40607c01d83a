# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Fossen vehicle's equations of motion, compiled (numba): core/fossen.py's model.

Each function writes into arrays its caller gives (``..._into``; the per-step loops
allocate nothing); the allocating forms (``state_derivative``, ``rk4_step``,
``current_at``, ``restoring``, ``coriolis_times``) wrap them for tests and one-off use.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from numba import njit

from uw_dataset.core.euler_jit import rotation_rates_into
from uw_dataset.core.jit_linalg import no_refcount_jit, cross_into, mat_t_vec, mat_vec

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['state_derivative', 'derivative_into', 'rk4_step', 'rk4_into', 'rk4_after_first',
           'restoring', 'restoring_into', 'coriolis_times', 'coriolis_into', 'current_at',
           'current_into', 'derivative_after_rotation', 'WORK_ROWS', 'TRIG']


# rows of the derivative's scratch array (WORK_ROWS x 6)
(_DP, _VW, _DVW, _VC, _NUR, _DNUC, _TAU, _A, _B, _CRB, _CA, _G, _T1, _T2, _MADNU, _RHS,
 TRIG) = range(17)
WORK_ROWS = 17


@no_refcount_jit(inline=True)
def coriolis_into(mass: FloatArray, nu: FloatArray, a: FloatArray, b: FloatArray,
                  out: FloatArray) -> None:
    """Write C(nu) nu of a symmetric 6x6 mass matrix into ``out`` (Fossen 2021, thm 3.2).

    a, b: (>= 3,) scratch for M11 v + M12 omega and M21 v + M22 omega.
    """
    for i in range(3):
        sa = 0.0
        sb = 0.0
        for j in range(6):
            sa += mass[i, j] * nu[j]
            sb += mass[3 + i, j] * nu[j]
        a[i] = sa
        b[i] = sb
    w0, w1, w2 = nu[3], nu[4], nu[5]
    v0, v1, v2 = nu[0], nu[1], nu[2]
    out[0] = w1 * a[2] - w2 * a[1]
    out[1] = w2 * a[0] - w0 * a[2]
    out[2] = w0 * a[1] - w1 * a[0]
    out[3] = (v1 * a[2] - v2 * a[1]) + (w1 * b[2] - w2 * b[1])
    out[4] = (v2 * a[0] - v0 * a[2]) + (w2 * b[0] - w0 * b[2])
    out[5] = (v0 * a[1] - v1 * a[0]) + (w0 * b[1] - w1 * b[0])


@njit(cache=True, error_model='numpy')
def coriolis_times(mass: FloatArray, nu: FloatArray) -> FloatArray:
    """C(nu) nu of a symmetric 6x6 mass matrix (Fossen 2021, thm 3.2)."""
    out = np.empty(6)
    coriolis_into(mass, nu, np.empty(3), np.empty(3), out)
    return out


@no_refcount_jit(inline=True)
def restoring_into(r_wb: FloatArray, weight: float, buoyancy: float, cg: FloatArray,
                   cb: FloatArray, out: FloatArray) -> None:
    """Write g(eta), minus the force of gravity and buoyancy in the body frame, into out."""
    g0, g1, g2 = -weight * r_wb[2, 0], -weight * r_wb[2, 1], -weight * r_wb[2, 2]
    b0, b1, b2 = buoyancy * r_wb[2, 0], buoyancy * r_wb[2, 1], buoyancy * r_wb[2, 2]
    out[0] = -(g0 + b0)
    out[1] = -(g1 + b1)
    out[2] = -(g2 + b2)
    out[3] = -((cg[1] * g2 - cg[2] * g1) + (cb[1] * b2 - cb[2] * b1))
    out[4] = -((cg[2] * g0 - cg[0] * g2) + (cb[2] * b0 - cb[0] * b2))
    out[5] = -((cg[0] * g1 - cg[1] * g0) + (cb[0] * b1 - cb[1] * b0))


@njit(cache=True, error_model='numpy')
def restoring(r_wb: FloatArray, weight: float, buoyancy: float, cg: FloatArray,
              cb: FloatArray) -> FloatArray:
    """g(eta): minus the generalised force of gravity and buoyancy in the body frame."""
    out = np.empty(6)
    restoring_into(r_wb, weight, buoyancy, cg, cb, out)
    return out


@no_refcount_jit(inline=True)
def current_into(field: FloatArray, p: FloatArray, t: float, dp: FloatArray, v: FloatArray,
                 dv: FloatArray) -> None:
    """Write the world current and its rate along the path at (p, t) moving at dp.

    ``field`` row 0: the constant part; rows 1..: modes [k (3), a (3), omega, phase],
    v = v0 + sum a sin(k . p - omega t + phase) (a perpendicular to k: divergence free),
    dv/dt = sum a cos(...) (k . dp - omega).
    """
    for j in range(3):
        v[j] = field[0, j]
        dv[j] = 0.0
    for i in range(1, field.shape[0]):
        arg = field[i, 0] * p[0] + field[i, 1] * p[1] + field[i, 2] * p[2] \
            - field[i, 6] * t + field[i, 7]
        s, c = math.sin(arg), math.cos(arg)
        rate = c * (field[i, 0] * dp[0] + field[i, 1] * dp[1] + field[i, 2] * dp[2]
                    - field[i, 6])
        for j in range(3):
            v[j] += field[i, 3 + j] * s
            dv[j] += field[i, 3 + j] * rate


@njit(cache=True, error_model='numpy')
def current_at(field: FloatArray, p: FloatArray, t: float, dp: FloatArray
               ) -> tuple[FloatArray, FloatArray]:
    """World current and its rate along the path at (p, t) moving at dp (:func:`current_into`)."""
    v, dv = np.empty(3), np.empty(3)
    current_into(field, p, t, dp, v, dv)
    return v, dv


@no_refcount_jit()
def derivative_into(state: FloatArray, f_cmd: FloatArray, t: float, m_rb: FloatArray,
                    m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray, d_quad: FloatArray,
                    weight: float, buoyancy: float, cg: FloatArray, cb: FloatArray,
                    thrust: FloatArray, lag: FloatArray, field: FloatArray, out: FloatArray,
                    w: FloatArray, r_wb: FloatArray) -> None:
    """Write d/dt of [p (3), theta (3), nu (6), f (n)] (command held) into ``out``.

    ``w`` (WORK_ROWS, 6) and ``r_wb`` (3, 3): scratch; nothing is allocated.
    """
    rotation_rates_into(state[3:6], state[9:12], r_wb, out[3:6], w[TRIG])
    derivative_after_rotation(state, f_cmd, t, m_rb, m_a, m_inv, d_lin, d_quad, weight,
                              buoyancy, cg, cb, thrust, lag, field, out, w, r_wb)


@no_refcount_jit(inline=True)
def derivative_after_rotation(state: FloatArray, f_cmd: FloatArray, t: float, m_rb: FloatArray,
                              m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray,
                              d_quad: FloatArray, weight: float, buoyancy: float,
                              cg: FloatArray, cb: FloatArray, thrust: FloatArray,
                              lag: FloatArray, field: FloatArray, out: FloatArray,
                              w: FloatArray, r_wb: FloatArray) -> None:
    """Do the rest of :func:`derivative_into`, its rotation step done.

    ``r_wb``: the rotation of ``state``'s Euler angles, ``out[3:6]`` their rates (what
    ``rotation_rates_into`` writes; the closed loop has them from its command).
    """
    nu = state[6:12]
    dp, v_w, dv_w, v_c = w[_DP], w[_VW], w[_DVW], w[_VC]
    mat_vec(r_wb, nu[:3], dp)
    current_into(field, state[:3], t, dp, v_w, dv_w)
    mat_t_vec(r_wb, v_w, v_c)
    nu_r, dnu_c = w[_NUR], w[_DNUC]
    for i in range(6):
        nu_r[i] = nu[i]
        dnu_c[i] = 0.0
    for i in range(3):
        nu_r[i] -= v_c[i]
    cross_into(nu[3:], v_c, w[_T1])
    for i in range(3):
        dnu_c[i] = -w[_T1, i]
    if field.shape[0] > 1:
        mat_t_vec(r_wb, dv_w, w[_T2])
        for i in range(3):
            dnu_c[i] += w[_T2, i]
    tau = w[_TAU]
    mat_vec(thrust, state[12:], tau)
    coriolis_into(m_rb, nu, w[_A], w[_B], w[_CRB])
    coriolis_into(m_a, nu_r, w[_A], w[_B], w[_CA])
    restoring_into(r_wb, weight, buoyancy, cg, cb, w[_G])
    mat_vec(m_a, dnu_c, w[_MADNU])
    rhs = w[_RHS]
    for i in range(6):
        damping = (d_lin[i] + d_quad[i] * abs(nu_r[i])) * nu_r[i]
        rhs[i] = tau[i] - w[_CRB, i] - w[_CA, i] - damping - w[_G, i] + w[_MADNU, i]
    for i in range(3):
        out[i] = dp[i]
    mat_vec(m_inv, rhs, out[6:12])
    for i in range(state.shape[0] - 12):
        out[12 + i] = 0.0 if lag[i] <= 0.0 else (f_cmd[i] - state[12 + i]) / lag[i]


@njit(cache=True, error_model='numpy')
def state_derivative(state: FloatArray, f_cmd: FloatArray, t: float, m_rb: FloatArray,
                     m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray, d_quad: FloatArray,
                     weight: float, buoyancy: float, cg: FloatArray, cb: FloatArray,
                     thrust: FloatArray, lag: FloatArray, field: FloatArray) -> FloatArray:
    """d/dt of [p (3), theta (3), nu (6), f (n)] at time t with the thrust command held."""
    out = np.empty(state.shape[0])
    derivative_into(state, f_cmd, t, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy, cg,
                    cb, thrust, lag, field, out, np.empty((WORK_ROWS, 6)), np.empty((3, 3)))
    return out


@no_refcount_jit()
def rk4_into(state: FloatArray, f_cmd: FloatArray, t: float, dt: float, m_rb: FloatArray,
             m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray, d_quad: FloatArray,
             weight: float, buoyancy: float, cg: FloatArray, cb: FloatArray, thrust: FloatArray,
             lag: FloatArray, field: FloatArray, w: FloatArray, r_wb: FloatArray,
             stages: FloatArray) -> None:
    """Advance ``state`` in place by one classic Runge-Kutta step of ``dt`` (command held).

    Lag-free thrusters take the command at once. ``stages`` (6, len(state)): scratch.
    """
    for i in range(lag.shape[0]):
        if lag[i] <= 0.0:
            state[12 + i] = f_cmd[i]
    derivative_into(state, f_cmd, t, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy, cg,
                    cb, thrust, lag, field, stages[1], w, r_wb)
    rk4_after_first(state, f_cmd, t, dt, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy,
                    cg, cb, thrust, lag, field, w, r_wb, stages)


@no_refcount_jit()
def rk4_after_first(state: FloatArray, f_cmd: FloatArray, t: float, dt: float, m_rb: FloatArray,
                    m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray, d_quad: FloatArray,
                    weight: float, buoyancy: float, cg: FloatArray, cb: FloatArray,
                    thrust: FloatArray, lag: FloatArray, field: FloatArray, w: FloatArray,
                    r_wb: FloatArray, stages: FloatArray) -> None:
    """Do the rest of :func:`rk4_into`, its first stage given in ``stages[1]``.

    ``state``: lag-free thrusters already at the command; ``stages[1]``: its derivative at t.
    """
    s, k1, k2, k3, k4, x = stages[0], stages[1], stages[2], stages[3], stages[4], stages[5]
    n = state.shape[0]
    for i in range(n):
        s[i] = state[i]
    half = t + 0.5 * dt
    h = 0.5 * dt
    for i in range(n):
        x[i] = s[i] + h * k1[i]
    derivative_into(x, f_cmd, half, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy, cg,
                    cb, thrust, lag, field, k2, w, r_wb)
    for i in range(n):
        x[i] = s[i] + h * k2[i]
    derivative_into(x, f_cmd, half, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy, cg,
                    cb, thrust, lag, field, k3, w, r_wb)
    for i in range(n):
        x[i] = s[i] + dt * k3[i]
    derivative_into(x, f_cmd, t + dt, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy, cg,
                    cb, thrust, lag, field, k4, w, r_wb)
    sixth = dt / 6.0
    for i in range(n):
        state[i] = s[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, error_model='numpy')
def rk4_step(state: FloatArray, f_cmd: FloatArray, t: float, dt: float, m_rb: FloatArray,
             m_a: FloatArray, m_inv: FloatArray, d_lin: FloatArray, d_quad: FloatArray,
             weight: float, buoyancy: float, cg: FloatArray, cb: FloatArray, thrust: FloatArray,
             lag: FloatArray, field: FloatArray) -> FloatArray:
    """Return ``state`` advanced by one classic Runge-Kutta step of ``dt`` (:func:`rk4_into`)."""
    out = state.copy()
    rk4_into(out, f_cmd, t, dt, m_rb, m_a, m_inv, d_lin, d_quad, weight, buoyancy, cg, cb,
             thrust, lag, field, np.empty((WORK_ROWS, 6)), np.empty((3, 3)),
             np.empty((6, state.shape[0])))
    return out

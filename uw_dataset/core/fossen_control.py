# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Fossen vehicle's controller design (the ``model: fossen`` VCS); its loop: fossen_loop.py.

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

from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.fossen import FossenControllerConfig
from uw_dataset.core.controller import lqr
from uw_dataset.core.fossen import FossenModel
from uw_dataset.errors import ConfigError

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['FossenDesign', 'design_fossen']


@dataclasses.dataclass(frozen=True)
class FossenDesign:
    """LQR gain, thrust allocation and the poles of the linearised closed loop."""

    K: FloatArray
    allocation: FloatArray
    closed_loop_poles: NDArray[Any]                 # eigenvalues: real or complex
    error_limits: FloatArray


def _closed_loop(model: FossenModel, k_mat: FloatArray, alloc: FloatArray) -> FloatArray:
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

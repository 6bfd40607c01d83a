# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""LQR design, feed-forward and the literal input dynamics of eq. (2.16).

The controller of thesis section 2.4 is taken literally:

* K = lqr(A, B, Q, R) for the plant alone (6x12), P = (C (BK - A)^-1 B)^-1.
* v0 = P eta_ref - K eta drives the second-order input filter
  dv1/dt = V v1 + v0, du/dt = V u + v1, with |v1| <= v1_max.

K is python-control's ``lqr`` (its SciPy method, used when slycot is absent)
computed with the same SciPy calls in the same order, so it is bit-identical to
``control.lqr`` (test_controller) without importing python-control (1.5 s).

The filter's DC gain is 1/lambda^2, not 1; with the thesis weights that is what
keeps the loop stable (docs/design.md, section 2). Because the plant is decoupled and
Q, R are diagonal, K and P are block diagonal: each DOF closes its own
four-state loop z = [s, ds, v1, u]:

    dz/dt = M z + g ref,  M = [[0, 1, 0, 0], [0, a, 0, b], [-k1, -k2, lam, 0], [0, 0, 1, lam]],
    g = [0, 0, p, 0].
"""
from __future__ import annotations

import dataclasses

from typing import Any

import numpy as np
from numpy.typing import NDArray
import scipy.linalg

from uw_dataset.config.scenario import ControllerConfig
from uw_dataset.core.vehicle import ThesisModel, controllability_matrix
from uw_dataset.errors import ConfigError

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['ControllerDesign', 'design_controller', 'lqr', 'AxisDiscretisation', 'discretise_axes']

DOF_NAMES = ('s_x', 's_y', 's_z', 'theta_x', 'theta_y', 'theta_z')
# Off-block entries of K and P below this fraction of the largest entry are
# numerical noise of the Riccati solver, not coupling.
_COUPLING_TOLERANCE = 1e-8


@dataclasses.dataclass(frozen=True)
class ControllerDesign:
    """Gains and per-DOF closed-loop matrices.

    Attributes:
        K: 6x12 state feedback (:func:`lqr`, = control.lqr).
        P: 6x6 reference feed-forward.
        C: 6x12 output matrix (eq. 2.11).
        controllability_rank: Rank of [B AB ... A^11 B].
        k_pos, k_vel, p_ref: Per-DOF scalars of K and P.
        input_poles: Diagonal of V.
        v1_max: Symmetric limits on v1.
        closed_loop: Per DOF the 4x4 matrix M.
        closed_loop_poles: Per DOF the eigenvalues of M (6x4, complex).
    """

    K: FloatArray
    P: FloatArray
    C: FloatArray
    controllability_rank: int
    k_pos: FloatArray
    k_vel: FloatArray
    p_ref: FloatArray
    input_poles: FloatArray
    v1_max: FloatArray
    closed_loop: FloatArray
    closed_loop_poles: NDArray[Any]                 # eigenvalues: real or complex


def output_matrix() -> FloatArray:
    """C of eq. (2.11): picks the six pose states out of eta."""
    c_mat = np.zeros((6, 12))
    for i in range(6):
        c_mat[i, 2 * i] = 1.0
    return c_mat


def _diagonal_blocks(matrix: FloatArray, cols_per_dof: int, name: str) -> FloatArray:
    mask = np.zeros_like(matrix, dtype=bool)
    for i in range(6):
        mask[i, cols_per_dof * i:cols_per_dof * (i + 1)] = True
    scale = np.max(np.abs(matrix))
    if np.max(np.abs(matrix[~mask]), initial=0.0) > _COUPLING_TOLERANCE * scale:
        raise ConfigError(f'controller: {name} couples the degrees of freedom; the decoupled '
                          'simulation cannot represent it')
    return np.array([matrix[i, cols_per_dof * i:cols_per_dof * (i + 1)] for i in range(6)])


def lqr(a_mat: FloatArray, b_mat: FloatArray, q_mat: FloatArray,
        r_mat: FloatArray) -> FloatArray:
    """Return the state feedback K of the continuous LQR (python-control's ``lqr``).

    The steps of python-control 0.10's ``care(A, B, Q, R, method='scipy')``
    (no cross term, E = I): the stabilising Riccati solution X, then
    K = R^-1 B^T X.

    Raises:
        ValueError, numpy.linalg.LinAlgError: Weights without a stabilising solution.
    """
    a_mat, b_mat = (np.array(m, ndmin=2, dtype=float) for m in (a_mat, b_mat))
    q_mat, r_mat = (np.array(m, ndmin=2, dtype=float) for m in (q_mat, r_mat))
    x_mat = scipy.linalg.solve_continuous_are(a_mat, b_mat, q_mat, r_mat)
    return np.linalg.solve(r_mat, b_mat.T @ x_mat)


def design_controller(plant: ThesisModel, cfg: ControllerConfig) -> ControllerDesign:
    """Run the LQR design of thesis 2.4 and check the closed loop is stable.

    Raises:
        ConfigError: If the plant is not controllable or the loop is unstable.
    """
    ctrb = controllability_matrix(plant.A, plant.B)
    rank = int(np.linalg.matrix_rank(ctrb))
    if rank != plant.A.shape[0]:
        raise ConfigError(f'vehicle: plant is not controllable (rank {rank} of 12)')
    q_mat = np.diag(cfg.Q)
    r_mat = np.diag(cfg.R)
    try:
        k_mat = lqr(plant.A, plant.B, q_mat, r_mat)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ConfigError(f'controller.Q: LQR design failed: {exc}') from None
    k_mat = np.asarray(k_mat, dtype=float)
    c_mat = output_matrix()
    p_mat = np.linalg.inv(c_mat @ np.linalg.solve(plant.B @ k_mat - plant.A, plant.B))
    k_blocks = _diagonal_blocks(k_mat, 2, 'K')
    p_diag = _diagonal_blocks(p_mat, 1, 'P')[:, 0]
    poles = np.asarray(cfg.input_poles, dtype=float)
    closed = np.zeros((6, 4, 4))
    eig = np.zeros((6, 4), dtype=complex)
    for i in range(6):
        closed[i] = [[0.0, 1.0, 0.0, 0.0],
                     [0.0, plant.damping[i], 0.0, plant.gain[i]],
                     [-k_blocks[i, 0], -k_blocks[i, 1], poles[i], 0.0],
                     [0.0, 0.0, 1.0, poles[i]]]
        eig[i] = np.linalg.eigvals(closed[i])
        worst = float(np.max(eig[i].real))
        if worst >= 0.0:
            raise ConfigError(
                f'controller: closed loop for {DOF_NAMES[i]} is unstable with this vehicle '
                f'(pole real part {worst:.4g}); change Q, R or input_poles')
    return ControllerDesign(K=k_mat, P=p_mat, C=c_mat, controllability_rank=rank,
                            k_pos=k_blocks[:, 0].copy(), k_vel=k_blocks[:, 1].copy(),
                            p_ref=p_diag, input_poles=poles,
                            v1_max=np.asarray(cfg.v1_max, dtype=float),
                            closed_loop=closed, closed_loop_poles=eig)


@dataclasses.dataclass(frozen=True)
class AxisDiscretisation:
    """Exact zero-order-hold transition matrices for one sim step.

    Attributes:
        phi_free: (6, 4, 4) transition of z while v1 is inside its limits.
        gam_free: (6, 4) response of z to a reference held over the step.
        phi_sat: (6, 4, 4) transition while v1 is held at a limit.
    """

    phi_free: FloatArray
    gam_free: FloatArray
    phi_sat: FloatArray


def discretise_axes(design: ControllerDesign, step_s: float) -> AxisDiscretisation:
    """Exact discretisation z[k+1] = Phi z[k] + Gamma ref[k] by matrix exponential."""
    phi_free = np.zeros((6, 4, 4))
    gam_free = np.zeros((6, 4))
    phi_sat = np.zeros((6, 4, 4))
    for i in range(6):
        aug = np.zeros((5, 5))
        aug[:4, :4] = design.closed_loop[i]
        aug[2, 4] = design.p_ref[i]
        expm = scipy.linalg.expm(aug * step_s)
        phi_free[i] = expm[:4, :4]
        gam_free[i] = expm[:4, 4]
        frozen = design.closed_loop[i].copy()
        frozen[2, :] = 0.0
        phi_sat[i] = scipy.linalg.expm(frozen * step_s)
    return AxisDiscretisation(phi_free=phi_free, gam_free=gam_free, phi_sat=phi_sat)

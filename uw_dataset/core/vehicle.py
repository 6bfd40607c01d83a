# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The decoupled 6-DOF sphere with linear drag (thesis section 2.3).

State order (eq. 2.8): eta = [s_x, ds_x, s_y, ds_y, s_z, ds_z,
theta_x, dtheta_x, theta_y, dtheta_y, theta_z, dtheta_z]; input
u = [u_x, u_y, u_z, tau_x, tau_y, tau_z] in N and N m.
"""
from __future__ import annotations

import dataclasses
import math

from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.scenario import ThesisVehicleConfig

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['ThesisModel', 'vehicle_model', 'controllability_matrix']


@dataclasses.dataclass(frozen=True)
class ThesisModel:
    """Linear plant matrices and the per-DOF scalars they are built from.

    Attributes:
        A: 12x12 system matrix.
        B: 12x6 input matrix.
        damping: Per DOF, ds/dt coefficient a in dds = a ds + b u (1/s).
        gain: Per DOF, b (1/kg or 1/(kg m^2)).
        linear_damping_n_s_per_m: Translational drag coefficient d (N s/m).
        rotational_damping_n_m_s: Rotational drag coefficient (N m s/rad).
        inertia_kg_m2: Moment of inertia of the solid sphere.
    """

    A: FloatArray
    B: FloatArray
    damping: FloatArray
    gain: FloatArray
    linear_damping_n_s_per_m: float
    rotational_damping_n_m_s: float
    inertia_kg_m2: float

    @property
    def open_loop_poles(self) -> NDArray[Any]:
        """Eigenvalues of A in state order (1/s)."""
        return np.linalg.eigvals(self.A)


def vehicle_model(cfg: ThesisVehicleConfig) -> ThesisModel:
    """Build the plant of eq. (2.8) from physical parameters.

    Translational drag: the thesis's linearised drag d = 1/2 rho C_d A, generalised
    to the secant linearisation at a reference speed v_ref, d = 1/2 rho C_d A v_ref
    (the drag force is exact at v_ref; the thesis is v_ref = 1 m/s). Added mass
    enters the translational inertia only (a sphere has no added moment of inertia).

    Rotational drag (eq. 2.4-2.5): c = 6 pi zeta r, torque c r^2 dtheta, inertia
    I = 2/5 m r^2, so the pole is -c r^2 / I (the thesis prints -c/I; r = 1 there).
    """
    area_m2 = math.pi * cfg.radius_m ** 2
    d = 0.5 * cfg.fluid_density_kg_m3 * cfg.drag_coefficient * area_m2 \
        * cfg.drag_reference_speed_m_s
    m_eff = cfg.mass_kg + cfg.added_mass_kg
    inertia = 0.4 * cfg.mass_kg * cfg.radius_m ** 2
    c = 6.0 * math.pi * cfg.dynamic_viscosity_pa_s * cfg.radius_m
    k_rot = c * cfg.radius_m ** 2
    damping = np.array([-d / m_eff] * 3 + [-k_rot / inertia] * 3)
    gain = np.array([1.0 / m_eff] * 3 + [1.0 / inertia] * 3)
    a_mat = np.zeros((12, 12))
    b_mat = np.zeros((12, 6))
    for i in range(6):
        a_mat[2 * i, 2 * i + 1] = 1.0
        a_mat[2 * i + 1, 2 * i + 1] = damping[i]
        b_mat[2 * i + 1, i] = gain[i]
    return ThesisModel(A=a_mat, B=b_mat, damping=damping, gain=gain,
                       linear_damping_n_s_per_m=d, rotational_damping_n_m_s=k_rot,
                       inertia_kg_m2=inertia)


def controllability_matrix(a_mat: FloatArray, b_mat: FloatArray) -> FloatArray:
    """Return [B, AB, ..., A^(n-1) B] (eq. 2.9): 12x72 for the vehicle."""
    n = a_mat.shape[0]
    blocks = [b_mat]
    for _ in range(n - 1):
        blocks.append(a_mat @ blocks[-1])
    return np.hstack(blocks)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Fossen 6-DOF vehicle: rigid body, added mass, damping, restoring forces, thrusters.

Equations of motion (Fossen, Handbook of Marine Craft Hydrodynamics and Motion
Control, 2nd ed. 2021, eq. 6.1 and 10.138), body frame base_link (x forward, y left,
z up), eta = [p_W, theta] with R_WB = Rz Ry Rx (base.rotations), nu = [v_B, omega_B]:

    dp/dt = R v,   dtheta/dt = T(theta) omega
    M_RB dnu/dt + C_RB(nu) nu + M_A dnu_r/dt + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau

with nu_r = nu - [R^T v_c; 0] for the world current v_c(p, t) (constant, plus seeded
modes; dnu_r/dt = dnu/dt + [omega x R^T v_c - R^T dv_c/dt; 0], dv_c/dt along the path),
C(nu) of any symmetric M from its blocks (Fossen thm 3.2):
C(nu) nu = [omega x a; v x a + omega x b], a = M11 v + M12 omega, b = M21 v + M22 omega;
D(nu) = diag(D_l) + diag(D_q) |nu|; g(eta) = -[f_g + f_b; r_g x f_g + r_b x f_b], with
f_g = R^T [0, 0, -m g], f_b = R^T [0, 0, rho g V]; tau = B_thr f, f the thrust of each
thruster, df/dt = (f_cmd - f) / T_i (first-order lag; T_i = 0: f = f_cmd).

The state at sim step k is held with the thrust command of step k (the controller is
digital at f_sim) and advanced by classic RK4 over 1/f_sim (the compiled equations:
core/fossen_dynamics.py; this module builds the matrices and needs no compiler, so that
``uw-dataset check`` starts without numba).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from uw_dataset.config.fossen import FossenConfig
from uw_dataset.config.sensors import EnvironmentConfig
from uw_dataset.base.rotations import skew
from uw_dataset.errors import ConfigError

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['FossenModel', 'fossen_model', 'current_field', 'DOF_NAMES']

DOF_NAMES = ('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw')


@dataclasses.dataclass(frozen=True)
class FossenModel:
    """Matrices of one Fossen vehicle (body frame base_link, SI units).

    Attributes:
        M_rb, M_a: 6x6 rigid-body and added mass (about the body origin).
        M_inv: inverse of M_rb + M_a.
        d_lin, d_quad: (6,) damping diagonals.
        weight_n, buoyancy_n: m g and rho g V.
        cg_m, cb_m: centres of gravity and buoyancy in base_link.
        thrust_matrix: 6 x n, column i the generalised force of 1 N of thruster i.
        max_thrust_n, time_constant_s: (n,) per thruster.
        current_field: (K + 1, 8) world current: row 0 the constant part, rows 1.. the
            seeded modes of ``environment.current_field`` (see fossen_dynamics.current_at).
    """

    M_rb: FloatArray
    M_a: FloatArray
    M_inv: FloatArray
    d_lin: FloatArray
    d_quad: FloatArray
    weight_n: float
    buoyancy_n: float
    cg_m: FloatArray
    cb_m: FloatArray
    thrust_matrix: FloatArray
    max_thrust_n: FloatArray
    time_constant_s: FloatArray
    current_field: FloatArray

    @property
    def params(self) -> tuple[Any, ...]:
        """The arrays the compiled kernels take, in their order."""
        return (self.M_rb, self.M_a, self.M_inv, self.d_lin, self.d_quad, self.weight_n,
                self.buoyancy_n, self.cg_m, self.cb_m, self.thrust_matrix,
                self.time_constant_s, self.current_field)


def _rigid_body_mass(cfg: FossenConfig) -> FloatArray:
    m = cfg.mass_kg
    s_g = skew(np.array(cfg.cg_m))
    m_rb = np.zeros((6, 6))
    m_rb[:3, :3] = m * np.eye(3)
    m_rb[:3, 3:] = -m * s_g
    m_rb[3:, :3] = m * s_g
    m_rb[3:, 3:] = np.array(cfg.inertia_kg_m2) - m * s_g @ s_g   # parallel axes: about CO
    return m_rb


def _check_allocation(thrust: FloatArray) -> None:
    rank = int(np.linalg.matrix_rank(thrust))
    if rank == 6:
        return
    u, _, _ = np.linalg.svd(thrust)
    blind = np.linalg.norm(u[:, rank:], axis=1)     # the forces no thrust combination makes
    names = [DOF_NAMES[i] for i in np.flatnonzero(blind > 0.3 * blind.max())]
    raise ConfigError(f'vehicle.thrusters: the allocation matrix has rank {rank} of 6: the '
                      f'thrusters cannot produce force in {" + ".join(names)}, which the '
                      'controller controls')


def current_field(env: EnvironmentConfig) -> FloatArray:
    """Return the current as fossen_dynamics.current_at takes it: constant part, then seeded modes.

    Mode i: horizontal wave vector of length 2 pi / (wavelength U(0.5, 1.5)) at a uniform
    direction, amplitude amplitude / sqrt(modes) along the horizontal perpendicular (either
    sign), angular frequency 2 pi / (period U(0.5, 1.5)), phase U(0, 2 pi); drawn from
    SeedSequence([seed, 'current']) so the field is a pure function of its seed.
    """
    rows = [list(env.current_m_s) + [0.0] * 5]
    spec = env.current_field
    if spec is not None:
        key = int.from_bytes(b'current', 'little')
        rng = np.random.default_rng(np.random.SeedSequence([spec.seed, key]))
        for _ in range(spec.modes):
            heading = rng.uniform(0.0, 2 * math.pi)
            k = 2 * math.pi / (spec.wavelength_m * rng.uniform(0.5, 1.5))
            omega = 2 * math.pi / (spec.period_s * rng.uniform(0.5, 1.5))
            sign = 1.0 if rng.random() < 0.5 else -1.0
            amp = sign * spec.amplitude_m_s / math.sqrt(spec.modes)
            rows.append([k * math.cos(heading), k * math.sin(heading), 0.0,
                         -amp * math.sin(heading), amp * math.cos(heading), 0.0, omega,
                         rng.uniform(0.0, 2 * math.pi)])
    return np.array(rows, dtype=float)


def fossen_model(cfg: FossenConfig, env: EnvironmentConfig) -> FossenModel:
    """Build the matrices of a Fossen vehicle.

    Raises:
        ConfigError: A mass matrix that is not positive definite, or thrusters that cannot
            act on every degree of freedom.
    """
    m_rb = _rigid_body_mass(cfg)
    m_a = np.array(cfg.added_mass)
    mass = m_rb + m_a
    smallest = float(np.linalg.eigvalsh(0.5 * (mass + mass.T)).min())
    if smallest <= 0.0:
        raise ConfigError(f'vehicle.added_mass: the mass matrix M_RB + M_A is not positive '
                          f'definite (smallest eigenvalue {smallest:.4g})')
    thrust = np.zeros((6, len(cfg.thrusters)))
    for i, t in enumerate(cfg.thrusters):
        d = np.array(t.direction)
        thrust[:3, i] = d
        thrust[3:, i] = np.cross(np.array(t.position_m), d)
    _check_allocation(thrust)
    return FossenModel(
        M_rb=m_rb, M_a=m_a, M_inv=np.linalg.inv(mass), d_lin=np.array(cfg.linear_damping),
        d_quad=np.array(cfg.quadratic_damping), weight_n=cfg.mass_kg * env.gravity_m_s2,
        buoyancy_n=env.water_density_kg_m3 * env.gravity_m_s2 * cfg.volume_m3,
        cg_m=np.array(cfg.cg_m), cb_m=np.array(cfg.cb_m), thrust_matrix=thrust,
        max_thrust_n=np.array([t.max_thrust_n for t in cfg.thrusters]),
        time_constant_s=np.array([t.time_constant_s for t in cfg.thrusters]),
        current_field=current_field(env))

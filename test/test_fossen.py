# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The Fossen 6-DOF vehicle (vehicle: {model: fossen}) against independent physics.

The equations are written again here, in another form (the linear-velocity-
independent C_RB of Fossen 2021 eq. 3.63, SciPy's Euler rotations, the NED-free
restoring vector), and integrated with SciPy's DOP853 at tight tolerances: our RK4 at
1 kHz must follow it to 1e-6 over 60 s under a changing thrust command, with a CG
offset, full inertia, thruster lags and a current. The roll oscillation of the
unactuated BlueROV2 must have the period its metacentric height predicts.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from helpers import scenario
from uw_dataset.base.rotations import body_rates
from uw_dataset.config.presets import FOSSEN_PRESETS
from uw_dataset.core.fossen import fossen_model
from uw_dataset.core.fossen_dynamics import rk4_step
from uw_dataset.core.euler_jit import euler_rates, rotation
from uw_dataset.core.fossen_loop import trajectory_row
from uw_dataset.core.simulate import simulate

SIM_HZ = 1000


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _fossen(extra: dict | None = None, current=(0.0, 0.0, 0.0), field: dict | None = None):
    vehicle = {'model': 'fossen', 'preset': 'bluerov2_heavy', **(extra or {})}
    env = {'current_m_s': list(current), **({'current_field': field} if field else {})}
    return scenario([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]], duration_s=60.0,
                    extra={'vehicle': vehicle, 'controller': {'preset': 'bluerov2_heavy'},
                           'environment': env})


class Reference:
    """Fossen's equations, written independently of uw_dataset.core.fossen."""

    def __init__(self, sc):
        cfg, env = sc.vehicle, sc.environment
        self.m = cfg.mass_kg
        self.r_g, self.r_b = np.array(cfg.cg_m), np.array(cfg.cb_m)
        s_g = _skew(self.r_g)
        self.i_o = np.array(cfg.inertia_kg_m2) - self.m * s_g @ s_g
        self.m_rb = np.block([[self.m * np.eye(3), -self.m * s_g], [self.m * s_g, self.i_o]])
        self.m_a = np.array(cfg.added_mass)
        self.d_l, self.d_q = np.array(cfg.linear_damping), np.array(cfg.quadratic_damping)
        self.w = self.m * env.gravity_m_s2
        self.b = env.water_density_kg_m3 * env.gravity_m_s2 * cfg.volume_m3
        self.pos = np.array([t.position_m for t in cfg.thrusters])
        self.dirs = np.array([t.direction for t in cfg.thrusters])
        self.lag = np.array([t.time_constant_s for t in cfg.thrusters])
        self.current0 = np.array(env.current_m_s)
        # the seeded modes of environment.current_field (drawn by core.fossen.current_field)
        self.modes = fossen_model(cfg, env).current_field[1:]

    def current(self, p, t, dp):
        """v_c(p, t) = v0 + sum a sin(k.p - w t + phi) and its rate along the path."""
        v, dv = self.current0.copy(), np.zeros(3)
        for k0, k1, k2, a0, a1, a2, omega, phase in self.modes:
            k, a = np.array([k0, k1, k2]), np.array([a0, a1, a2])
            arg = k @ p - omega * t + phase
            v += a * math.sin(arg)
            dv += a * math.cos(arg) * (k @ dp - omega)
        return v, dv

    def c_rb_times(self, nu):
        """Fossen 2021 eq. (3.63): C_RB independent of the linear velocity."""
        w = nu[3:]
        s_w = _skew(w)
        c = np.block([[self.m * s_w, -self.m * s_w @ _skew(self.r_g)],
                      [self.m * _skew(self.r_g) @ s_w, -_skew(self.i_o @ w)]])
        return c @ nu

    def c_a_times(self, nu_r):
        a = self.m_a[:3] @ nu_r
        b = self.m_a[3:] @ nu_r
        c = np.block([[np.zeros((3, 3)), -_skew(a)], [-_skew(a), -_skew(b)]])
        return c @ nu_r

    def rhs(self, t, s, cmd):
        rot = Rotation.from_euler('xyz', s[3:6]).as_matrix()       # Rz Ry Rx
        phi, theta = s[3], s[4]
        t_mat = np.array([[1, math.sin(phi) * math.tan(theta), math.cos(phi) * math.tan(theta)],
                          [0, math.cos(phi), -math.sin(phi)],
                          [0, math.sin(phi) / math.cos(theta), math.cos(phi) / math.cos(theta)]])
        nu, f = s[6:12], s[12:]
        v_w, dv_w = self.current(s[:3], t, rot @ nu[:3])
        v_c = rot.T @ v_w
        nu_r = nu - np.concatenate([v_c, np.zeros(3)])
        weight_b = rot.T @ np.array([0, 0, -self.w])
        buoy_b = rot.T @ np.array([0, 0, self.b])
        g = -np.concatenate([weight_b + buoy_b,
                             np.cross(self.r_g, weight_b) + np.cross(self.r_b, buoy_b)])
        tau = np.concatenate([self.dirs.T @ f, np.cross(self.pos, self.dirs).T @ f])
        damping = self.d_l * nu_r + self.d_q * np.abs(nu_r) * nu_r
        # M_A dnu_r/dt with dnu_r/dt = dnu/dt + [w x v_c - R^T dv_c/dt, 0]
        extra = self.m_a @ np.concatenate([np.cross(nu[3:], v_c) - rot.T @ dv_w, np.zeros(3)])
        dnu = np.linalg.solve(self.m_rb + self.m_a,
                              tau - self.c_rb_times(nu) - self.c_a_times(nu_r) - damping - g
                              - extra)
        return np.concatenate([rot @ nu[:3], t_mat @ nu[3:], dnu, (cmd - f) / self.lag])


@pytest.mark.parametrize('field, seconds', [
    (None, 60),
    ({'amplitude_m_s': 0.3, 'period_s': 8.0, 'wavelength_m': 4.0, 'modes': 3, 'seed': 5}, 30)],
    ids=['constant_current', 'seeded_current_field'])
def test_rk4_follows_an_independent_integration_to_1e6(field, seconds):
    base = FOSSEN_PRESETS['bluerov2_heavy']
    sc = _fossen({'cg_m': [0.01, -0.005, -0.02], 'cb_m': [0.0, 0.0, 0.01],
                  'inertia_kg_m2': [[0.26, 0.01, -0.02], [0.01, 0.23, 0.005],
                                    [-0.02, 0.005, 0.37]],
                  'added_mass': [[v if i == j else (0.3 if {i, j} == {0, 4} else 0.0)
                                  for j in range(6)] for i, v in enumerate(base['added_mass'])],
                  'time_constant_s': 0.08},
                 current=(0.15, -0.1, 0.03), field=field)
    model = fossen_model(sc.vehicle, sc.environment)
    ref = Reference(sc)
    rng = np.random.default_rng(7)
    n_thr = model.thrust_matrix.shape[1]
    ours = np.zeros(12 + n_thr)
    theirs = ours.copy()
    dt = 1.0 / SIM_HZ
    worst = 0.0
    t = 0.0
    for second in range(seconds):
        cmd = rng.uniform(-15.0, 15.0, n_thr)
        for _ in range(SIM_HZ):
            ours = rk4_step(ours, cmd, t, dt, *model.params)
            t += dt
        sol = solve_ivp(ref.rhs, (second, second + 1.0), theirs, method='DOP853',
                        rtol=1e-9, atol=1e-10, args=(cmd,))
        theirs = sol.y[:, -1]
        worst = max(worst, float(np.max(np.abs(ours - theirs))))
    assert np.max(np.abs(ours[:3])) > 1.0           # it really went somewhere
    assert np.max(np.abs(ours[6:12])) > 0.05
    print(f'largest difference over {seconds} s: {worst:.3g}')
    assert worst < 1e-6, worst


def test_roll_oscillates_with_the_period_of_its_metacentric_height():
    # neutrally buoyant (the preset rises at 5 cm/s, and the added-mass Munk moment of
    # that heave changes the roll stiffness by 2 %)
    sc = _fossen({'volume_m3': 13.5 / 1025.0})
    model = fossen_model(sc.vehicle, sc.environment)
    cfg = sc.vehicle
    state = np.zeros(12 + model.thrust_matrix.shape[1])
    state[3] = 0.05                                   # rolled 2.9 deg, thrusters off
    off = np.zeros(model.thrust_matrix.shape[1])
    roll = []
    for _ in range(20 * SIM_HZ):
        roll.append(state[3])
        state = rk4_step(state, off, 0.0, 1.0 / SIM_HZ, *model.params)
    roll = np.array(roll)
    down = np.flatnonzero((roll[:-1] > 0) & (roll[1:] <= 0))
    # sub-sample crossing times by linear interpolation
    t = (down + roll[down] / (roll[down] - roll[down + 1])) / SIM_HZ
    period = float(np.mean(np.diff(t)))
    bg = cfg.cb_m[2] - cfg.cg_m[2]
    inertia = cfg.inertia_kg_m2[0][0] + cfg.added_mass[3][3]
    predicted = 2 * math.pi * math.sqrt(inertia / (model.buoyancy_n * bg))
    assert len(down) >= 4
    assert abs(period - predicted) / predicted < 0.01, (period, predicted)
    assert np.max(np.abs(roll[-2000:])) < 0.05       # and it stays bounded, damped


def test_trajectory_rows_give_back_the_body_rates_exactly():
    rng = np.random.default_rng(3)
    states = np.zeros((500, 20))
    states[:, 3:6] = rng.uniform(-1.2, 1.2, (500, 3))
    states[:, 6:12] = rng.normal(size=(500, 6))
    dnu = rng.normal(size=(500, 6))
    thrust = rng.normal(size=(6, 8))
    data = np.zeros((500, 24))
    for state, d, row in zip(states, dnu, data):
        r_wb = rotation(state[3:6])
        rate = np.zeros(20)
        rate[:3] = r_wb @ state[6:9]
        euler_rates(state[3:6], state[9:12], rate[3:6])
        rate[6:12] = d
        trig = np.array([math.cos(state[3]), math.sin(state[3]), math.cos(state[4]),
                         math.sin(state[4])])
        trajectory_row(state, rate, r_wb, thrust, np.zeros((4, 3)), trig, row)
    omega, domega = body_rates(data[:, 3:6], data[:, 9:12], data[:, 15:18])
    np.testing.assert_allclose(omega, states[:, 9:12], atol=1e-12)
    np.testing.assert_allclose(domega, dnu[:, 3:], atol=1e-11)
    # and the world velocity, acceleration and generalised force of the same rows
    r_all = np.array([rotation(t) for t in states[:, 3:6]])
    accel_b = dnu[:, :3] + np.cross(states[:, 9:12], states[:, 6:9])
    np.testing.assert_allclose(data[:, 6:9], np.einsum('nij,nj->ni', r_all, states[:, 6:9]),
                               atol=1e-12)
    np.testing.assert_allclose(data[:, 12:15], np.einsum('nij,nj->ni', r_all, accel_b),
                               atol=1e-12)
    np.testing.assert_allclose(data[:, 18:24], states[:, 12:] @ thrust.T, atol=1e-12)


def test_closed_loop_flies_the_waypoints_in_a_current_and_holds_the_last():
    sc = scenario([[0, 0, 2, 0, 0, 0], [3, 0, 2, 0, 0, 0], [3, 2, 1.5, 0, 0, 1.57],
                   {'pose': [0, 0, 2, 0, 0, 0], 'threshold': 0.05}], handover='hard',
                  threshold=0.3, duration_s=80.0,
                  extra={'vehicle': {'model': 'fossen', 'preset': 'bluerov2_heavy'},
                         'controller': {'preset': 'bluerov2_heavy'},
                         'environment': {'current_m_s': [0.1, 0.05, 0.0]},
                         'sequence': {'end_at_last_waypoint': True}})
    traj = simulate(sc)
    assert traj.end_reason == 'last_waypoint'
    assert [e.waypoint_index for e in traj.events] == [1, 2, 3]
    assert np.linalg.norm(traj.pose[-1, :3] - [0, 0, 2]) < 0.05
    assert np.max(np.abs(traj.inputs[:, :3])) < 8 * 40.0          # thrust limits held
    # a current moves the drifting vehicle: the controller must have pushed against it
    assert abs(np.mean(traj.inputs[-1000:, 0])) > 1.0


@pytest.mark.parametrize('axis', [0, 1])
def test_uncontrolled_vehicle_rolls_back_to_upright(axis):
    sc = _fossen()
    model = fossen_model(sc.vehicle, sc.environment)
    state = np.zeros(12 + model.thrust_matrix.shape[1])
    state[3 + axis] = 0.3
    for _ in range(60 * SIM_HZ):
        state = rk4_step(state, np.zeros(model.thrust_matrix.shape[1]), 0.0, 1.0 / SIM_HZ,
                         *model.params)
    assert abs(state[3 + axis]) < 0.3 * 0.25


def test_vehicle_holds_its_waypoint_in_a_seeded_current_field():
    sc = scenario([[0, 0, 2, 0, 0, 0], {'pose': [2, 1, 2, 0, 0, 0.5], 'threshold': 0.05}],
                  handover='hard', threshold=0.05, duration_s=60.0,
                  extra={'vehicle': {'model': 'fossen', 'preset': 'bluerov2_heavy'},
                         'controller': {'preset': 'bluerov2_heavy'},
                         'environment': {'current_field': {'amplitude_m_s': 0.15,
                                                           'period_s': 20.0, 'seed': 9}}})
    traj = simulate(sc)
    assert traj.events and traj.events[-1].reason == 'final'
    held = traj.pose[30_000:, :3] - [2, 1, 2]
    assert np.max(np.linalg.norm(held, axis=1)) < 0.05
    # the field really pushes: the thrust changes while the vehicle holds still
    assert np.ptp(traj.inputs[30_000:, 0]) > 2.0

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""LQR, feed-forward and input dynamics: thesis fig. 2.3 and docs/design.md, section 2."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

from conftest import simulated
from uw_dataset.config.scenario import load_scenario, parse_scenario, scenario_to_dict
from uw_dataset.core.controller import design_controller
from uw_dataset.core.metrics import overshoot, settling_time_s
from uw_dataset.core.simulate import build_system, simulate
from uw_dataset.core.vehicle import vehicle_model
from uw_dataset.errors import ConfigError

# docs/design.md, section 2: about 13 s (x, y), 21 s (z), 15 s (rotations)
EXPECTED_SETTLE_S = [13.0, 13.0, 21.0, 15.0, 15.0, 15.0]


def test_gains_have_thesis_shapes_and_feedforward_cancels_steady_state():
    scenario = load_scenario('config/unit_step.yaml')
    system = build_system(scenario)
    design = system.design
    assert design.K.shape == (6, 12)
    assert design.P.shape == (6, 6)
    plant = system.plant
    # P = (C (BK - A)^-1 B)^-1  <=>  C (BK - A)^-1 B P = I   (eq. 2.15)
    identity = design.C @ np.linalg.solve(plant.B @ design.K - plant.A, plant.B) @ design.P
    np.testing.assert_allclose(identity, np.eye(6), atol=1e-9)
    # LQR closed loop of the plant alone: the fast poles docs/design.md quotes
    fast = np.sort(np.linalg.eigvals(plant.A - plant.B @ design.K).real)[:6]
    np.testing.assert_allclose(fast[:3], -31.62, atol=0.01)
    np.testing.assert_allclose(fast[3:], -25.0, atol=0.01)


def test_unit_step_settles_like_thesis_fig_2_3():
    _, traj = simulated('unit_step.yaml')
    t_s = traj.stamps_ns / 1e9
    for i in range(6):
        y = traj.pose[:, i]
        settle = settling_time_s(t_s, y, 1.0, 0.0)
        assert abs(settle - EXPECTED_SETTLE_S[i]) < 0.5, (i, settle)
        assert overshoot(y, 1.0, 0.0) <= 0.035, i
        late = y[t_s >= 120.0]
        assert np.max(np.abs(late - 1.0)) < 1e-6, i


def test_input_filter_has_literal_dc_gain_one_over_lambda_squared():
    design = build_system(load_scenario('config/unit_step.yaml')).design
    for i in range(6):
        lam = design.input_poles[i]
        filt = design.closed_loop[i][2:, 2:]           # d[v1, u]/dt = filt [v1, u] + [v0, 0]
        np.testing.assert_array_equal(filt, [[lam, 0.0], [1.0, lam]])
        v1_ss, u_ss = np.linalg.solve(filt, [-1.0, 0.0])
        assert abs(u_ss - 1.0 / lam ** 2) < 1e-12
        # the force enters the plant through b = 1/m or 1/I (eq. 2.8)
        assert design.closed_loop[i][1, 3] > 0.0


def test_exact_discretisation_matches_an_independent_ode_solver():
    scenario = load_scenario('config/unit_step.yaml')
    data = scenario_to_dict(scenario)
    data['sequence']['duration_s'] = 20.0
    traj = simulate(parse_scenario(data))
    system = build_system(scenario)
    design = system.design

    def rhs(_t, z):
        out = np.empty(24)
        for i in range(6):
            zi = z[4 * i:4 * i + 4]
            out[4 * i:4 * i + 4] = design.closed_loop[i] @ zi
            out[4 * i + 2] += design.p_ref[i] * 1.0
        return out

    t_eval = np.array([1.0, 5.0, 10.0, 20.0])
    sol = scipy.integrate.solve_ivp(rhs, (0.0, 20.0), np.zeros(24), method='DOP853',
                                    t_eval=t_eval, rtol=1e-12, atol=1e-14)
    for j, t in enumerate(t_eval):
        k = int(round(t * 1000))
        for i in range(6):
            assert abs(traj.pose[k, i] - sol.y[4 * i, j]) < 1e-9
            assert abs(traj.rate[k, i] - sol.y[4 * i + 1, j]) < 1e-9
            assert abs(traj.inputs[k, i] - sol.y[4 * i + 3, j]) < 1e-9


def test_v1_limit_saturates_u_smoothly():
    data = scenario_to_dict(load_scenario('config/unit_step.yaml'))
    data['sequence']['duration_s'] = 30.0
    data['vehicles'][0]['waypoints']['poses'][1]['pose'] = [10.0, 0, 0, 0, 0, 0]
    scenario = parse_scenario(data)
    traj = simulate(scenario)
    limit = scenario.controller.v1_max[0] / abs(scenario.controller.input_poles[0])
    u_x = traj.inputs[:, 0]
    assert np.max(np.abs(u_x)) <= limit + 1e-9
    assert np.max(np.abs(u_x)) > 0.99 * limit  # the limit is actually reached
    # no jump in the force: it approaches the limit exponentially
    assert np.max(np.abs(np.diff(u_x))) < 0.05 * limit
    assert abs(traj.pose[-1, 0] - 10.0) < 0.05


def test_unstable_controller_is_refused_with_field_name():
    data = scenario_to_dict(load_scenario('config/unit_step.yaml'))
    data['vehicles'][0]['controller']['input_poles'] = [-0.5] * 6
    scenario = parse_scenario(data)
    with pytest.raises(ConfigError, match='controller: closed loop for s_x is unstable'):
        design_controller(vehicle_model(scenario.vehicle), scenario.controller)


def test_seawater_controller_gives_a_stable_well_damped_loop():
    data = scenario_to_dict(load_scenario('config/unit_step.yaml'))
    data['vehicles'][0]['vehicle'] = {'preset': 'seawater'}
    data['vehicles'][0]['controller'] = {'preset': 'seawater'}
    traj = simulate(parse_scenario(data))
    t_s = traj.stamps_ns / 1e9
    for i in range(6):
        assert settling_time_s(t_s, traj.pose[:, i], 1.0, 0.0) < 25.0
        assert overshoot(traj.pose[:, i], 1.0, 0.0) < 0.05


@pytest.mark.parametrize('preset', ['thesis', 'seawater'])
def test_lqr_is_bit_identical_to_python_control(preset):
    """Our SciPy steps give control.lqr's K to the last bit (outputs stay byte-identical)."""
    control = pytest.importorskip('control')
    from uw_dataset.core.controller import lqr
    data = scenario_to_dict(load_scenario('config/unit_step.yaml'))
    data['vehicles'][0]['vehicle'] = {'preset': preset}
    data['vehicles'][0]['controller'] = {'preset': preset}
    spec = parse_scenario(data, 'test').vehicles[0]
    plant = vehicle_model(spec.vehicle)
    q_mat, r_mat = np.diag(spec.controller.Q), np.diag(spec.controller.R)
    expected = np.asarray(control.lqr(plant.A, plant.B, q_mat, r_mat)[0])
    ours = lqr(plant.A, plant.B, q_mat, r_mat)
    assert ours.tobytes() == expected.tobytes()

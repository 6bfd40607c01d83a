# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Waypoint handover: eq. (2.18)-(2.23) and the double-waypoint experiment (2.24)."""
from __future__ import annotations

import numpy as np

from conftest import simulated
from uw_dataset.config.scenario import load_scenario, parse_scenario, scenario_to_dict
from uw_dataset.core import waypoints as wp
from uw_dataset.core.metrics import closest_approach, max_step_change
from uw_dataset.core.simulate import simulate

WPS = np.array([[0, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 0], [2, 2, 0, 0, 0, 0]], dtype=float)


def _ref(pose, active=1, degree=4, waypoints=WPS):
    out = np.empty(6)
    wp.soft_reference(waypoints, active, np.asarray(pose, dtype=float), degree, out)
    return out


def test_soft_reference_starts_at_current_and_ends_at_next_waypoint():
    np.testing.assert_allclose(_ref([0, 0, 0, 0, 0, 0]), WPS[1])          # x = 0
    np.testing.assert_allclose(_ref([2, 0, 0, 0, 0, 0]), WPS[2])          # x = 1
    half = _ref([1, 0, 0, 0, 0, 0])                                       # x = 0.5
    np.testing.assert_allclose(half, (1 - 0.5 ** 4) * WPS[1] + 0.5 ** 4 * WPS[2])
    eighth = _ref([1, 0, 0, 0, 0, 0], degree=8)
    np.testing.assert_allclose(eighth, (1 - 0.5 ** 8) * WPS[1] + 0.5 ** 8 * WPS[2])


def test_soft_reference_clamps_progress_to_unit_interval():
    behind = _ref([-3, 0, 0, 0, 0, 0])    # farther from eta_r than eta_r-1 is: x < 0
    np.testing.assert_allclose(behind, WPS[1])
    last = _ref([5, 5, 5, 0, 0, 0], active=2)
    np.testing.assert_allclose(last, WPS[2])


def test_zero_length_segment_does_not_divide_by_zero():
    same = np.array([[1, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0], [3, 0, 0, 0, 0, 0]], dtype=float)
    out = _ref([1, 0, 0, 0, 0, 0], waypoints=same)
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(out, same[2])


def _state(active=1):
    state = np.zeros(wp.STATE_SIZE, dtype=np.int64)
    state[wp.ACTIVE] = active
    state[wp.OUTSIDE_NEXT] = -1
    return state


def test_threshold_handover_then_final():
    thr = np.array([0.3, 0.3, 0.1])
    state = _state()
    pose = np.array([1.9, 0, 0, 0, 0, 0])
    assert wp.handover(WPS, thr, False, pose, state) == wp.REASON_THRESHOLD
    assert state[wp.ACTIVE] == 2
    near = np.array([2, 1.95, 0, 0, 0, 0])
    assert wp.handover(WPS, thr, False, near, state) == wp.REASON_FINAL
    assert wp.handover(WPS, thr, False, near, state) == 0   # only reported once


def test_distance_condition_fires_on_passing_into_the_sphere():
    thr = np.array([0.0, 0.05, 0.05])
    state = _state()
    outside = np.array([1.0, -0.5, 0, 0, 0, 0])   # |eta_2 - p| = 2.69 > |eta_2 - eta_1| = 2
    assert wp.handover(WPS, thr, True, outside, state) == 0
    inside = np.array([1.5, 0.2, 0, 0, 0, 0])     # |eta_2 - p| = 1.86 <= 2
    assert wp.handover(WPS, thr, True, inside, state) == wp.REASON_DISTANCE
    assert state[wp.ACTIVE] == 2
    # disabled: the same path does not hand over
    state = _state()
    wp.handover(WPS, thr, False, outside, state)
    assert wp.handover(WPS, thr, False, inside, state) == 0


def test_distance_condition_does_not_skip_a_waypoint_when_the_path_doubles_back():
    back = np.array([[0, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 0], [0.5, 0, 0, 0, 0, 0]], dtype=float)
    thr = np.array([0.1, 0.1, 0.1])
    state = _state()
    start = np.zeros(6)             # already inside the sphere of radius 1.5 around eta_2
    assert wp.handover(back, thr, True, start, state) == 0
    assert wp.handover(back, thr, True, start + [0.1, 0, 0, 0, 0, 0], state) == 0
    assert state[wp.ACTIVE] == 1


def _interior_distances(name):
    scenario, traj = simulated(name)
    targets = np.array([[1, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 1], [0, 1, 1, 1, 0, 1]], float)
    return [closest_approach(traj.pose, t) for t in targets], traj


def test_double_waypoints_converge_closer_than_single_ones():
    single, traj_s = _interior_distances('waypoints_single.yaml')
    double, traj_d = _interior_distances('waypoints_double.yaml')
    for s, d in zip(single, double):
        assert d < s
    # the thesis's s_z observation: the peak height near eta_3 (s_z = 1)
    assert abs(traj_d.pose[:, 2].max() - 1.0) < 0.06
    assert traj_s.last_waypoint_reached and traj_d.last_waypoint_reached


def test_soft_handover_is_smoother_than_hard_after_start():
    data = scenario_to_dict(load_scenario('config/demo.yaml'))
    jumps = {}
    for mode in ('soft', 'hard'):
        data['vehicles'][0]['waypoints']['handover'] = mode
        data['vehicles'][0]['waypoints']['distance_condition'] = mode == 'soft'
        traj = simulate(parse_scenario(data))
        jumps[mode] = max_step_change(traj.accel[1000:, :3]).max()
        # continuous acceleration: at 1 kHz no step exceeds 2 mm/s^2
        assert max_step_change(traj.accel).max() < 2e-3
    assert jumps['soft'] < 0.6 * jumps['hard']


def test_sequence_ends_hold_time_after_last_waypoint():
    scenario, traj = simulated('demo.yaml')
    final = [e for e in traj.events if e.reason == 'final']
    assert len(final) == 1
    hold_ns = int(scenario.sequence.hold_s * 1e9)
    assert traj.stamps_ns[-1] == final[0].stamp_ns + hold_ns
    assert traj.end_reason == 'last_waypoint'
    assert traj.stamps_ns[-1] < scenario.sequence.duration_s * 1e9

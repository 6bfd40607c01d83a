# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Scenario parsing: defaults, resolved round trip, bundled files."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from uw_dataset.config.scenario import (dump_scenario_yaml, load_scenario, parse_scenario,
                                        scenario_to_dict)

BUNDLED = sorted((Path(__file__).resolve().parents[1] / 'config').glob('*.yaml'))


def test_issue_example_shape_is_accepted_with_defaults():
    scenario = parse_scenario(yaml.safe_load('''
sequence: {id: "01", duration_s: 60}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: soft
  degree: 4
  threshold: 0.3
  poses:
    - [0, 0, 0, 0, 0, 0]
    - {pose: [1, 0, 0, 0, 0, 0], threshold: 0.125}
seed: 1
'''))
    assert scenario.waypoints.poses[0].threshold == 0.3
    assert scenario.waypoints.poses[1].threshold == 0.125
    assert scenario.waypoints.distance_condition is True
    assert scenario.vehicle.mass_kg == 20.0
    assert scenario.controller.Q == (100.0, 2000.0) * 6
    assert scenario.sequence.end_at_last_waypoint is True


@pytest.mark.parametrize('path', BUNDLED, ids=[p.name for p in BUNDLED])
def test_resolved_scenario_round_trips(path: Path):
    scenario = load_scenario(path)
    again = parse_scenario(yaml.safe_load(dump_scenario_yaml(scenario)))
    assert again == scenario
    assert scenario_to_dict(again) == scenario_to_dict(scenario)


def test_a_lamp_given_by_its_beam_angle_resolves_to_it_alone():
    data = scenario_to_dict(load_scenario(BUNDLED[0]))
    data['vehicles'][0]['sensors']['lights'] = [{'name': 'lumen', 'beam_angle_deg': 135}]
    scenario = parse_scenario(data)
    lamp = scenario.vehicles[0].sensors.lights[0]
    assert lamp.beam_angle_deg == 135.0
    resolved = scenario_to_dict(scenario)['vehicles'][0]['sensors']['lights'][0]
    assert resolved['beam_angle_deg'] == 135.0
    assert 'spot_angle_rad' not in resolved and 'blend' not in resolved
    assert parse_scenario(yaml.safe_load(dump_scenario_yaml(scenario))) == scenario


def test_hard_handover_defaults_to_no_distance_condition():
    data = scenario_to_dict(load_scenario(BUNDLED[0]))
    data['vehicles'][0]['waypoints']['handover'] = 'hard'
    del data['vehicles'][0]['waypoints']['distance_condition']
    assert parse_scenario(data).waypoints.distance_condition is False

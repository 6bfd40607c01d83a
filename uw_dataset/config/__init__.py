# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Scenario configuration: presets, strict YAML reading, typed dataclasses."""
from __future__ import annotations

from uw_dataset.config.scenario import (
    ControllerConfig, RatesConfig, Scenario, SequenceConfig, VehicleConfig, Waypoint,
    WaypointsConfig, dump_scenario_yaml, load_scenario, parse_scenario, scenario_to_dict,
)

__all__ = [
    'ControllerConfig', 'RatesConfig', 'Scenario', 'SequenceConfig', 'VehicleConfig',
    'Waypoint', 'WaypointsConfig', 'dump_scenario_yaml', 'load_scenario', 'parse_scenario',
    'scenario_to_dict',
]

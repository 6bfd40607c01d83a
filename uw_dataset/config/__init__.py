# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Scenario configuration: presets, strict YAML reading, typed dataclasses.

The names below load ``config.scenario`` (and PyYAML) on first use only, so that the
Blender-side render worker can import the small pure modules of this package
(``camera_port``, ``sensors``) without PyYAML (test/test_render_imports.py).
"""
from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    'ControllerConfig', 'RatesConfig', 'Scenario', 'SequenceConfig', 'ThesisVehicleConfig',
    'Waypoint', 'WaypointsConfig', 'dump_scenario_yaml', 'load_scenario', 'parse_scenario',
    'scenario_to_dict',
]


def __getattr__(name: str) -> Any:
    """Load a name of :data:`__all__` from ``config.scenario`` when it is first asked for."""
    if name in __all__:
        return getattr(importlib.import_module('uw_dataset.config.scenario'), name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')

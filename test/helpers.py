# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Scenario builders shared by the sensor tests."""
from __future__ import annotations

import copy
from typing import Any

from uw_dataset.config.scenario import Scenario, parse_scenario

# Thesis vehicle frame v (z forward, x right, y down) in base_link: columns are
# the v axes in B.
R_B_V = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]


def scenario(poses: list, *, duration_s: float = 30.0, handover: str = 'hard',
             threshold: float = 0.0, imu: dict | None = None, extra: dict | None = None,
             vehicle: str = 'thesis') -> Scenario:
    """Build a one-vehicle scenario; ``imu`` is the imu0 entry of ``sensors``."""
    data: dict[str, Any] = {
        'sequence': {'id': 't1', 'duration_s': duration_s, 'end_at_last_waypoint': False},
        'rates': {'sim_hz': 1000, 'imu_hz': 200, 'camera_hz': 10},
        'vehicle': {'preset': vehicle},
        'controller': {'preset': vehicle},
        'waypoints': {'handover': handover, 'threshold': threshold, 'poses': poses},
        'sensors': {'imu': [imu or {'name': 'imu0', 'noise': 'none'}]},
        'seed': 3,
    }
    if extra:
        data = _merge(data, extra)
    return parse_scenario(data, 'test')


def _merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def live_scenario(duration_s: float) -> Scenario:
    """Return a short tumbling run with a noisy, offset IMU, for the node tests."""
    return scenario([[0, 0, 0, 0, 0, 0], [0.5, -0.2, 0.1, 0.2, -0.1, 0.5]], handover='soft',
                    threshold=0.1, duration_s=duration_s,
                    imu={'name': 'imu0', 'noise': 'adis16448',
                         'mount': {'translation_m': [0.2, 0.0, -0.1]}})


def render_dataset(root, sc: Scenario, blend_script: str, samples: int):
    """Simulate ``sc`` into root/out, build a .blend with ``blend_script``, render; return out."""
    import subprocess
    import sys

    from uw_dataset.cli.main import main
    from uw_dataset.config.scenario import dump_scenario_yaml

    (root / 's.yaml').write_text(dump_scenario_yaml(sc))
    out = root / 'out'
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(out)]) == 0
    subprocess.run([sys.executable, '-c', blend_script, str(root / 'scene.blend')], check=True,
                   capture_output=True)
    assert main(['-q', 'render', str(out), '--scene-blend', str(root / 'scene.blend'),
                 '--samples', str(samples)]) == 0
    return out

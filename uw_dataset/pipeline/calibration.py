# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset calibration-sequence``: a checkerboard sequence for the scenario's cameras.

What a user would record to calibrate the rig before a dive: the scenario's first
vehicle with its own cameras (resolution, optics, mounts, timing), IMU, lamps, vehicle
model and water, in front of an upright checkerboard (``inner_corners`` 9 x 6 by
default, squares sized to the cameras' view) in an otherwise empty sea, flying a
scripted path that views the board from seven positions with roll, pitch and yaw, so
that OpenCV's ``calibrateCamera`` and Kalibr (``kalibr_calibrate_cameras``,
``kalibr_calibrate_imu_camera``) have what they need. The result is an ordinary dataset
(``generate``: EuRoC ``mav0/cam0/data``, ``sensor.yaml``, ``imu0``, bag, ground truth)
plus ``mav0/kalibr/checkerboard.yaml``, Kalibr's target description; the board's
corners in the world and on the board are ``scene/checkerboard_board.csv``.
"""
from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path
from typing import Any

import yaml

from uw_dataset.errors import ConfigError

__all__ = ['calibration_document', 'calibration_sequence', 'BOARD_DISTANCE_M']

BOARD_DISTANCE_M = 2.2
# vehicle poses [x, y, z, roll, pitch, yaw] relative to the start, the board ahead at
# BOARD_DISTANCE_M: near and far, left and right, above and below, each turned towards it
# and rolled and pitched up to 0.35 rad (a calibration wants tilted views; the whole board
# stays in view)
_VIEWS = ((0.5, 0.4, 0.2, 0.35, 0.2, -0.25), (-0.3, -0.4, -0.2, -0.35, -0.2, 0.25),
          (0.4, 0.35, -0.25, -0.3, -0.25, -0.2), (-0.2, -0.35, 0.25, 0.3, 0.25, 0.2),
          (0.6, -0.2, 0.1, 0.2, -0.2, 0.15), (0.0, 0.2, -0.1, -0.2, 0.2, -0.1),
          (0.4, 0.0, 0.0, 0.0, 0.0, 0.0))
_SECONDS_PER_VIEW = 6.0


def _square_m(document: dict) -> float:
    """Return a square size making the 9 x 6 board ~30 % of the narrowest view wide.

    A camera behind a port sees through its underwater focal length (a flat port
    narrows the view by the index ratio: core/port.py's best fit).
    """
    from uw_dataset.config.scenario import parse_scenario
    from uw_dataset.core.port import published_model
    scenario = parse_scenario(copy.deepcopy(document), '<calibration>')
    half_tan = min(c.sensor_width_mm / 2 / c.lens_mm
                   * (c.intrinsics[0] / published_model(c)[0][0] if c.port else 1.0)
                   for c in scenario.vehicles[0].sensors.cameras)
    width = 2 * BOARD_DISTANCE_M * half_tan
    return round(0.3 * width / 10, 3)


def calibration_document(document: dict, *, rate_hz: float | None = None,
                         source: str = '<scenario>') -> dict:
    """Return the calibration sequence's scenario for a user's scenario document."""
    doc = copy.deepcopy(document)
    vehicles = doc.pop('vehicles', None)
    if vehicles:
        first = vehicles[0]
        for key in ('sensors', 'vehicle', 'controller'):
            if key in first:
                doc[key] = first[key]
    sensors = doc.setdefault('sensors', {})
    if not sensors.get('cameras'):
        raise ConfigError(f'{source}: sensors.cameras: the calibration sequence needs a camera')
    if rate_hz is not None:
        for cam in sensors['cameras']:
            cam['rate_hz'] = rate_hz
    for key in ('reference', 'waypoints'):
        doc.pop(key, None)
    scene = doc.get('scene') or {}
    doc['scene'] = {'terrain': {'kind': 'none'}, 'pipeline': {'enabled': False},
                    **({'water': scene['water']} if 'water' in scene else {})}
    doc['sequence'] = {'id': str((doc.get('sequence') or {}).get('id', '01')),
                       'duration_s': _SECONDS_PER_VIEW * (len(_VIEWS) + 1),
                       'end_at_last_waypoint': False}
    doc['waypoints'] = {'handover': 'hard', 'threshold': 0.05,
                        'poses': [[0, 0, 0, 0, 0, 0]] + [list(v) for v in _VIEWS]}
    doc['scene']['markers'] = [{'name': 'board', 'pattern': 'checkerboard',
                                'inner_corners': [9, 6], 'square_m': _square_m(doc),
                                # upright, facing the start, its rows horizontal
                                'pose': [BOARD_DISTANCE_M, 0, 0, math.pi / 2, 0, -math.pi / 2]}]
    return doc


def _kalibr_target(platform: Any) -> str:
    cols, rows = platform.inner_corners
    return yaml.safe_dump({'target_type': 'checkerboard', 'targetCols': cols,
                           'targetRows': rows, 'rowSpacingMeters': platform.square_m,
                           'colSpacingMeters': platform.square_m}, sort_keys=False)


def calibration_sequence(scenario_path: Path, out: Path, options: Any, *,
                         rate_hz: float | None = None, progress: Any = None) -> Path:
    """Generate the calibration sequence of a scenario into ``out``; returns the report."""
    from uw_dataset.config.scenario import load_scenario, load_yaml_file
    from uw_dataset.io.output import atomic_write_text
    from uw_dataset.pipeline.generate import generate
    from uw_dataset.pipeline.layout import DatasetLayout
    load_scenario(scenario_path)                 # the user's scenario must be valid itself
    document = load_yaml_file(scenario_path)
    assert isinstance(document, dict)
    derived = calibration_document(document, rate_hz=rate_hz, source=str(scenario_path))
    with tempfile.TemporaryDirectory(prefix='uw_calibration_') as tmp:
        path = Path(tmp) / 'calibration.yaml'
        path.write_text(yaml.safe_dump(derived, sort_keys=False))
        scenario = load_scenario(path)           # checked before anything is written
        kwargs = {} if progress is None else {'progress': progress}
        report = generate(path, out, options, **kwargs)
    layout = DatasetLayout(out)
    spec = scenario.vehicles[0]
    atomic_write_text(layout.calibration_target(spec.id),
                      _kalibr_target(scenario.scene.markers[0]))
    return report

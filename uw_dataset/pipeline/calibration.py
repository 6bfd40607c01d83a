# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset calibration-sequence``: a checkerboard sequence for the scenario's cameras.

What a user would record to calibrate the rig before a dive: the scenario's first
vehicle with its own cameras (resolution, optics, mounts, timing), IMU, lamps, vehicle
model and water, in front of an upright checkerboard (``inner_corners`` 9 x 6 by
default, squares sized to the cameras' view) in an otherwise empty sea, flying a
path through eighteen views planned for the first camera (pipeline/calibration_views.py:
the board 40 deg, then 24 deg from the image plane, flush with each side and corner of
the image),
so that OpenCV's ``calibrateCamera`` and Kalibr (``kalibr_calibrate_cameras``,
``kalibr_calibrate_imu_camera``) have what they need. Lamps that leave part of the board
dark (pipeline/calibration_light.py) are replaced, with a warning, by a pair beside the
camera. The result is an ordinary dataset
(``generate``: EuRoC ``mav0/cam0/data``, ``sensor.yaml``, ``imu0``, bag, ground truth)
plus ``mav0/kalibr/checkerboard.yaml``, Kalibr's target description; the board's
corners in the world and on the board are ``scene/checkerboard_board.csv``.
"""
from __future__ import annotations

import copy
import logging
import math
import tempfile
from pathlib import Path
from typing import Any

import yaml

from uw_dataset.errors import ConfigError

__all__ = ['calibration_document', 'calibration_sequence', 'BOARD_DISTANCE_M']

LOG = logging.getLogger(__name__)

BOARD_DISTANCE_M = 2.2
# the vehicle passes each view within this distance of the pose (m and rad together) and
# goes on to the next; the sequence ends hold_s (2 s) after the last, or at the cap
_THRESHOLD = 0.08
_MAX_SECONDS_PER_VIEW = 20.0


def _square_m(camera: Any) -> float:
    """Return a square size making the 9 x 6 board ~30 % of the view wide at 2.2 m.

    A camera behind a port sees through its underwater focal length (a flat port
    narrows the view by the index ratio: core/port.py's best fit).
    """
    from uw_dataset.core.port import published_model
    half_tan = camera.sensor_width_mm / 2 / camera.lens_mm * (
        camera.intrinsics[0] / published_model(camera)[0][0] if camera.port else 1.0)
    return round(0.3 * 2 * BOARD_DISTANCE_M * half_tan / 10, 3)


def _parsed(doc: dict) -> Any:
    """Parse ``doc`` as it is so far (its waypoints not yet planned: a stand-in)."""
    from uw_dataset.config.scenario import parse_scenario
    draft = copy.deepcopy(doc)
    draft['waypoints'] = {'poses': [[0, 0, 0, 0, 0, 0], [0.1, 0, 0, 0, 0, 0]]}
    return parse_scenario(draft, '<calibration>')


def calibration_document(document: dict, *, rate_hz: float | None = None,
                         source: str = '<scenario>') -> dict:
    """Return the calibration sequence's scenario for a user's scenario document.

    The views are planned for the first camera (pipeline/calibration_views.py); the
    board's squares are sized by the narrowest camera's view.
    """
    from uw_dataset.pipeline.calibration_views import plan_views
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
                       'duration_s': 1.0, 'end_at_last_waypoint': True}
    cameras = _parsed(doc).vehicles[0].sensors.cameras
    doc['scene']['markers'] = [{'name': 'board', 'pattern': 'checkerboard',
                                'inner_corners': [9, 6],
                                'square_m': min(_square_m(c) for c in cameras),
                                # upright, facing the start, its rows horizontal
                                'pose': [BOARD_DISTANCE_M, 0, 0, math.pi / 2, 0, -math.pi / 2]}]
    planned = _parsed(doc)
    try:
        views = plan_views(planned.vehicles[0].sensors.cameras[0], planned.scene.markers[0])
    except ValueError as exc:
        raise ConfigError(f'{source}: sensors.cameras: {exc}') from None
    doc['sequence']['duration_s'] = _MAX_SECONDS_PER_VIEW * len(views)
    doc['waypoints'] = {'handover': 'hard', 'threshold': _THRESHOLD,
                        'poses': [[0, 0, 0, 0, 0, 0]] + views}
    _light_the_board(doc, planned, views[0], source)
    return doc


def _light_the_board(doc: dict, planned: Any, view: list[float], source: str) -> None:
    """Replace lamps that leave part of the board dark by a pair beside the camera (warned).

    pipeline/calibration_light.py says how evenness is estimated, and why.
    """
    from uw_dataset.pipeline.calibration_light import EVEN_RATIO, corner_irradiance, even_lamps
    sensors = planned.vehicles[0].sensors
    light = corner_irradiance(sensors.lights, view, planned.scene.markers[0])
    ratio = float(light.min() / light.max()) if light.max() > 0 else 0.0
    if ratio >= EVEN_RATIO:
        return
    doc['sensors']['lights'] = even_lamps(sensors.cameras[0], sensors.lights)
    LOG.warning('%s: sensors.lights: the lamps light the calibration board unevenly (its '
                'darkest inner corner gets %.0f %% of the brightest\'s light in the face-on '
                'view); the sequence flies with two lamps 0.25 m beside %s instead, as an '
                'operator lights a board evenly', source, 100 * ratio, sensors.cameras[0].name)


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

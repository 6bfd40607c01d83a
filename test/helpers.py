# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Scenario builders shared by the sensor tests."""
from __future__ import annotations

import copy
from typing import Any

import numpy as np

from uw_dataset.config.scenario import Scenario, parse_scenario

# Thesis vehicle frame v (z forward, x right, y down) in base_link: columns are
# the v axes in B.
R_B_V = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]


def scenario(poses: list, *, duration_s: float = 30.0, handover: str = 'hard',
             threshold: float = 0.0, imu: dict | None = None, extra: dict | None = None,
             vehicle: str = 'thesis') -> Scenario:
    """Build a one-vehicle scenario; ``imu`` is the imu0 entry of ``sensors``.

    Its stamps start at 0 (``start_time: 0``): the tests built on it name frames and
    samples by sim time; test_timebase.py checks the default start's shift.
    """
    data: dict[str, Any] = {
        'sequence': {'id': 't1', 'duration_s': duration_s, 'end_at_last_waypoint': False,
                     'start_time': 0},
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
    """Return a short tumbling run with a noisy, offset IMU, for the node tests.

    At the default start time (2025): the nodes' stamps are sim time + the start.
    """
    return scenario([[0, 0, 0, 0, 0, 0], [0.5, -0.2, 0.1, 0.2, -0.1, 0.5]], handover='soft',
                    threshold=0.1, duration_s=duration_s,
                    imu={'name': 'imu0', 'noise': 'adis16448',
                         'mount': {'translation_m': [0.2, 0.0, -0.1]}},
                    extra={'sequence': {'start_time': '2025-01-01T00:00:00Z'}})


def render_dataset(root, sc: Scenario, blend_script: str, samples: int, *extra: str):
    """Simulate ``sc`` into root/out, build a .blend with ``blend_script``, render; return out.

    ``extra``: further ``render`` options (e.g. ``--preset fast``).
    """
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
                 '--samples', str(samples), *extra]) == 0
    return out


def _fields(msg):
    """Return a rosbags message as nested plain values (arrays as float arrays)."""
    import dataclasses
    if dataclasses.is_dataclass(msg):
        return {f.name: _fields(getattr(msg, f.name)) for f in dataclasses.fields(msg)
                if f.name != '__msgtype__'}
    if isinstance(msg, list):
        return [_fields(m) for m in msg]
    if isinstance(msg, np.ndarray):
        return msg.astype(float)
    return msg


def _assert_same(a, b, where):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            _assert_same(a[key], b[key], f'{where}.{key}')
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f'{where}[{i}]')
    elif isinstance(a, (np.ndarray, float)):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12, err_msg=where)
    else:
        assert a == b, where


def _messages(bag) -> dict[str, tuple[str, list]]:
    from rosbags.highlevel import AnyReader
    out: dict[str, tuple[str, list]] = {}
    with AnyReader([bag]) as reader:
        for conn, _, raw in reader.messages():
            out.setdefault(conn.topic, (conn.msgtype, []))[1].append(
                _fields(reader.deserialize(raw, conn.msgtype)))
    return out


def _tf_static(messages: list) -> dict:
    return {t['child_frame_id']: t for m in messages for t in m['transforms']}


def _tf_key(msg: dict) -> tuple:
    stamp = msg['transforms'][0]['header']['stamp']
    return stamp['sec'], stamp['nanosec'], msg['transforms'][0]['child_frame_id']


def assert_live_equals_offline(live_bag, offline_bag) -> None:
    """Every topic of the offline bag is in the live one, same count, values to 1e-12."""
    live, ours = _messages(live_bag), _messages(offline_bag)
    assert set(ours) <= set(live), sorted(set(ours) - set(live))
    for topic, (msgtype, messages) in ours.items():
        assert live[topic][0] == msgtype, topic
        assert len(live[topic][1]) == len(messages), (topic, len(live[topic][1]),
                                                      len(messages))
        if topic == '/tf_static':           # the same transforms, in another order
            _assert_same(_tf_static(messages), _tf_static(live[topic][1]), topic)
            continue
        theirs = live[topic][1]
        if topic == '/tf':          # several vehicles' transforms of one instant: any order
            messages, theirs = (sorted(m, key=_tf_key) for m in (messages, theirs))
        for i, (a, b) in enumerate(zip(messages, theirs)):
            _assert_same(a, b, f'{topic}[{i}]')


def assert_same_bags(first_bag, second_bag) -> None:
    """Both bags hold the same topics, types and messages (floats to 1e-12)."""
    first, second = _messages(first_bag), _messages(second_bag)
    assert sorted(first) == sorted(second)
    for topic, (msgtype, messages) in first.items():
        assert second[topic][0] == msgtype, topic
        assert len(second[topic][1]) == len(messages), topic
        for i, (a, b) in enumerate(zip(messages, second[topic][1])):
            _assert_same(a, b, f'{topic}[{i}]')


def detect_aruco(bgr):
    """Return the ArUco corners and ids (DICT_4X4_50, sub-pixel refined) of a BGR image."""
    import cv2
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50),
                                       params)
    corners, ids, _ = detector.detectMarkers(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
    return corners, ids


def csv_stamps(path) -> np.ndarray:
    """Read the first column of an EuRoC-style CSV as exact int64 ns (floats: 256 ns steps)."""
    return np.loadtxt(path, delimiter=',', comments='#', usecols=0, dtype=np.int64, ndmin=1)


def start_ns(out) -> int:
    """Return a dataset's ``sequence.start_time`` in ns (its stamps are sim time + this)."""
    from pathlib import Path

    from uw_dataset.config.scenario import resolved_start_ns
    return resolved_start_ns(Path(out) / 'scenario.resolved.yaml')

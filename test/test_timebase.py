# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``sequence.start_time``: every stamp a dataset is written with is sim time + the start.

The same scenario simulated with ``start_time: 0`` and with a start in 2024 must give the
same files, every stamp (and each exposure instant) larger by exactly the start, compared
as decimal text (a float holds an epoch stamp to 256 ns only); trajectory.csv keeps sim
time. The default start is a real date, so no stamp is 0 (tf2's "latest", ROS 1's
rosbag refuses it). A converted bag, read by rosbags, starts at the start time, and its
ROS 1 conversion too.
"""
from __future__ import annotations

from decimal import Decimal
from pathlib import Path

import pytest
import yaml

from uw_dataset.base.timebase import DEFAULT_START_TIME_NS, iso_of_ns, start_time_ns
from uw_dataset.cli.main import main

START = '2024-06-01T12:00:00.000000125Z'
START_NS = 1_717_243_200 * 10 ** 9 + 125
SCENARIO = {
    'sequence': {'id': '07', 'duration_s': 3.0, 'end_at_last_waypoint': False},
    'waypoints': {'poses': [[0, 0, 0, 0, 0, 0], [1.0, 0.5, 0.2, 0.1, 0.0, 1.0]]},
    'sensors': {'cameras': [{'resolution': [32, 18], 'rate_hz': 10, 'exposure_s': 0.01,
                             'time_offset_s': 0.003, 'jitter_s': 0.0002,
                             'clock_drift_ppm': 40.0}],
                'magnetometer': [{'rate_hz': 50}]},
    'seed': 5,
}
# the streams whose first column is a stamp in ns (all CSV files under mav0 and thesis)
SKIP = {'sensor.yaml'}


def _simulate(root: Path, start: object) -> Path:
    doc = yaml.safe_load(yaml.safe_dump(SCENARIO))
    if start is not None:
        doc['sequence']['start_time'] = start
    root.mkdir(parents=True, exist_ok=True)
    (root / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(root / 'out')]) == 0
    return root / 'out'


@pytest.fixture(scope='module')
def pair(tmp_path_factory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp('timebase')
    return _simulate(root / 'zero', 0), _simulate(root / 'dated', START)


def test_start_time_reads_iso_dates_and_nanoseconds():
    assert start_time_ns(START) == START_NS
    assert start_time_ns(START_NS) == START_NS
    assert start_time_ns('2024-06-01T14:00:00.000000125+02:00') == START_NS
    assert iso_of_ns(START_NS) == START
    assert iso_of_ns(DEFAULT_START_TIME_NS) == '2025-01-01T00:00:00Z'
    for bad in ('2024-06-01T12:00:00', 'noon', -1, 1.5, True):
        with pytest.raises(ValueError):
            start_time_ns(bad)


def test_bad_start_time_is_one_line_naming_the_field(tmp_path, capsys):
    doc = yaml.safe_load(yaml.safe_dump(SCENARIO))
    doc['sequence']['start_time'] = '2024-06-01 12:00'           # no time zone
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'sequence.start_time' in err[0] and 'time zone' in err[0]
    assert not (tmp_path / 'out').exists()


def _shifted_line(zero: str, dated: str, columns: tuple[int, ...], scale: Decimal) -> bool:
    """Whether ``dated`` is ``zero`` with START added to ``columns`` (decimal text)."""
    a, b = zero.split(','), dated.split(',')
    if len(a) != len(b):
        return False
    for c, (x, y) in enumerate(zip(a, b)):
        if c in columns:
            if Decimal(y) - Decimal(x) != Decimal(START_NS) / scale:
                return False
        elif x != y:
            return False
    return True


def _assert_shifted(zero: Path, dated: Path, columns: tuple[int, ...],
                    scale: Decimal = Decimal(1), separator: str = ',') -> None:
    a = zero.read_text().splitlines()
    b = dated.read_text().splitlines()
    header = 'timestamp' in a[0]                    # TUM files have none
    assert len(a) == len(b) and (not header or a[0] == b[0]), dated
    for x, y in zip(a[header:], b[header:]):
        if separator != ',':
            x, y = x.replace(separator, ','), y.replace(separator, ',')
        assert _shifted_line(x, y, columns, scale), f'{dated}: {x!r} -> {y!r}'


def test_every_stamp_is_sim_time_plus_the_start(pair):
    zero, dated = pair
    tables = sorted(p.relative_to(zero) for p in zero.rglob('*.csv')
                    if p.relative_to(zero).parts[0] in ('mav0', 'thesis'))
    assert len(tables) >= 10
    for rel in tables:
        columns = (0, 1) if rel.name == 'data.csv' and 'cam0' in rel.parts else (0,)
        if rel.name == 'exposure.csv':
            columns = (0, 1, 2, 3)              # the stamp and its three instants
        if rel.name == 'data.csv' and 'cam0' in rel.parts:
            a = (zero / rel).read_text().splitlines()[1:]
            b = (dated / rel).read_text().splitlines()[1:]
            assert [f'{int(s) + START_NS},{int(s) + START_NS}.png'
                    for s, _ in (line.split(',') for line in a)] == b
            continue
        _assert_shifted(zero / rel, dated / rel, columns)
    for tum in sorted((zero / 'tum').glob('*.txt')):
        _assert_shifted(tum, dated / 'tum' / tum.name, (0,), Decimal(10 ** 9), separator=' ')
    # the simulation's own record keeps sim time; the resolved scenario says the start
    assert (zero / 'trajectory.csv').read_bytes() == (dated / 'trajectory.csv').read_bytes()
    resolved = yaml.safe_load((dated / 'scenario.resolved.yaml').read_text())
    assert resolved['sequence']['start_time'] == START_NS


def test_validate_passes_with_a_start_time(pair):
    assert main(['-q', 'validate', str(pair[1])]) == 0


def test_default_start_is_a_date_and_no_stamp_is_zero(tmp_path):
    out = _simulate(tmp_path, None)
    first = (out / 'mav0' / 'imu0' / 'data.csv').read_text().splitlines()[1].split(',')[0]
    assert int(first) == DEFAULT_START_TIME_NS


def _bag_stamps(bag: Path) -> tuple[list[int], list[int]]:
    """(log times, header stamps) of every message, read by rosbags."""
    from rosbags.highlevel import AnyReader
    logs, headers = [], []
    with AnyReader([bag]) as reader:
        for connection, log_ns, raw in reader.messages():
            logs.append(log_ns)
            msg = reader.deserialize(raw, connection.msgtype)
            header = getattr(msg, 'header', None)
            if header is None and getattr(msg, 'transforms', None):
                header = msg.transforms[0].header
            if header is not None:
                headers.append(header.stamp.sec * 10 ** 9 + header.stamp.nanosec)
    return logs, headers


def test_converted_bags_start_at_the_start_time(pair, tmp_path):
    dated = pair[1]
    assert main(['-q', 'bag', str(dated)]) == 0
    logs, headers = _bag_stamps(dated / 'bag')
    assert min(logs) == START_NS and min(headers) == START_NS
    assert main(['-q', 'convert', str(dated / 'bag'), str(tmp_path / 'seq.bag'),
                 '--to', 'ros1']) == 0
    logs1, headers1 = _bag_stamps(tmp_path / 'seq.bag')
    assert min(logs1) == START_NS and sorted(headers1) == sorted(headers)
    # and back into a folder: the stamps stay exact
    assert main(['-q', 'convert', str(dated / 'bag'), str(tmp_path / 'back')]) == 0
    for folder in ('imu0', 'pressure0', 'mag0', 'state_groundtruth_estimate0'):
        stamps = [[line.split(',')[0] for line in (root / 'mav0' / folder / 'data.csv')
                   .read_text().splitlines()[1:]] for root in (tmp_path / 'back', dated)]
        assert stamps[0] == stamps[1], folder


@pytest.mark.parametrize('sim_hz', [1000, 200, 3])
def test_the_stamps_of_a_later_run_of_steps_are_those_counted_from_step_0(sim_hz):
    """stamps_ns(n, hz, first): the live vehicle's chunk stamps, without those before it."""
    import numpy as np
    from uw_dataset.base.timebase import stamp_ns, stamps_ns
    for first, count in ((0, 7), (12345, 200), (10 ** 6 // 3, 1), (5, 0)):
        np.testing.assert_array_equal(stamps_ns(count, sim_hz, first),
                                      stamps_ns(first + count, sim_hz)[first:])
        assert [stamp_ns(first + k, sim_hz) for k in range(count)] == \
            stamps_ns(count, sim_hz, first).tolist()

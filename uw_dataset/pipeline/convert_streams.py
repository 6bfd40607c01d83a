# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Bag -> EuRoC: the sampled sensor streams, one table entry per message type.

Each :class:`StreamKind` says how one message becomes a CSV row, which of io/euroc.py's
writers takes the rows, and what the folder's ``sensor.yaml`` holds (from the stamps and
the last message); :func:`write_streams` is the one loop every kind shares. A new stream
is one entry in :data:`STREAMS` (docs/development.md has a worked example).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from uw_dataset.base.naming import PLAIN_NAME
from uw_dataset.config.sensors import ATMOSPHERE_PA, GRAVITY_M_S2, WATER_DENSITY_KG_M3
from uw_dataset.errors import DatasetError
from uw_dataset.io.euroc import (ALT_HEADER, dvl_header, write_imu_csv, write_magnetometer_csv,
                                 write_pressure_csv, write_sensor_yaml)
from uw_dataset.io.fast_csv import write_table_file
from uw_dataset.io.opencv_yaml import matrix_node

__all__ = ['StreamKind', 'STREAMS', 'IMU', 'write_streams', 'deserialized', 'folder_name',
           'columns', 'stamp_of', 'rate_of', 'write_converted_yaml', 'raw_messages',
           'RawMessages']


def columns(stamps: list[int], rows: list) -> tuple[np.ndarray, np.ndarray]:
    """Return (int64 stamps, float rows) of a stream's samples."""
    return (np.array(stamps, dtype=np.int64),
            np.array(rows, dtype=float).reshape(len(stamps), -1))


def stamp_of(msg: Any) -> int:
    """Return a message's header stamp in integer nanoseconds."""
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def rate_of(stamps: list[int]) -> float:
    """Return the mean rate of a stream's stamps (0 for fewer than two), 6 decimals."""
    if len(stamps) < 2:
        return 0.0
    return float(round(1e9 * (len(stamps) - 1) / (stamps[-1] - stamps[0]), 6))


def deserialized(reader: Any, conn: Any) -> Iterator[Any]:
    """Yield every message of one connection, deserialized."""
    for c2, _, raw in reader.messages(connections=[conn]):
        yield reader.deserialize(raw, c2.msgtype)


def folder_name(topic: str) -> str:
    """Return the folder of a topic (``/cam0/depth`` -> ``cam0_depth``), never a path out.

    A name from a bag is untrusted: it must be letters, digits, ``_ . -`` and must not
    start with a dot (no ``..``, no hidden or absolute names).
    """
    name = topic.strip('/').replace('/', '_')
    if not PLAIN_NAME.fullmatch(name):
        raise DatasetError(f'topic {topic!r}: not usable as a folder name (letters, digits, '
                           '_ . - only, not starting with a dot)')
    return name


def write_converted_yaml(folder: Path, kind: str, mounts: dict[str, np.ndarray], frame: str,
                         body: str | None, extra: list) -> None:
    """``sensor.yaml`` of a converted folder: ``T_BS`` from /tf_static's mounts."""
    t_base_s = mounts.get(frame, np.eye(4))
    t_base_b = mounts.get(body or '', np.eye(4))
    t_bs = np.linalg.inv(t_base_b) @ t_base_s
    write_sensor_yaml(folder, kind, f'converted from a rosbag2 bag, frame {frame}', t_bs,
                      t_base_s, extra)


@dataclass(frozen=True)
class StreamKind:
    """How the topics of one message type become EuRoC folders.

    Attributes:
        msgtype: The ROS 2 message type.
        kind: ``sensor_type`` of the folder's sensor.yaml.
        row: One message -> its CSV row (without the stamp).
        write: (folder, int64 stamps, rows) -> the folder's data.csv (io/euroc.py).
        fields: (stamps, last message or None) -> sensor.yaml entries beyond ``T_BS``.
        name: (folder named after the topic, index among the kind's topics) -> folder.
        defines_body: Its first topic's frame is the body frame B (the IMU).
        by_topic: Topics in name order (else in the bag's order).
    """

    msgtype: str
    kind: str
    row: Callable[[Any], list]
    write: Callable[[Path, np.ndarray, np.ndarray], None]
    fields: Callable[[list[int], Any], list]
    name: Callable[[str, int], str] = lambda folder, index: folder
    defines_body: bool = False
    by_topic: bool = False
    # the rows from the float64 block of io/bag/cdr_arrays.py (None: deserialise each)
    block_rows: Callable[[np.ndarray], np.ndarray] | None = None


def write_streams(reader: Any, conns: list, stream: StreamKind, mav: Path, mounts: dict,
                  body_frame: str | None, rename: dict, written: dict[str, int],
                  cache: RawMessages | None = None) -> str | None:
    """Write every topic of one kind into ``mav``; returns the body frame after them."""
    for index, conn in enumerate(sorted(conns, key=lambda c: c.topic) if stream.by_topic
                                 else conns):
        times, table, last = _stream_rows(reader, conn, stream, cache)
        frame = last.header.frame_id if last is not None else ''
        if stream.defines_body:
            body_frame = body_frame or frame
        name = stream.name(folder_name(rename.get(conn.topic, conn.topic)), index)
        stream.write(mav / name, times, table)
        stamps = times.tolist()
        write_converted_yaml(mav / name, stream.kind, mounts, frame, body_frame,
                             stream.fields(stamps, last))
        written[name] = len(stamps)
    return body_frame


class RawMessages:
    """The serialised messages of a bag's sample topics, read in one pass, then by topic.

    rosbags' MCAP reader walks every record of the file for each call of ``messages``;
    one pass over all the IMU, pressure, ground-truth ... topics instead of one per topic
    (images are left to their own pass: they do not fit in memory together).
    """

    def __init__(self, reader: Any, conns: list) -> None:
        self._raws: dict[int, list[bytes]] = {c.id: [] for c in conns}
        raws_of = getattr(reader, 'raws_of', None)      # the recorder's messages in memory
        kept = [raws_of(c) for c in conns] if raws_of is not None else []
        if conns and kept and all(k is not None for k in kept):
            self._raws = {c.id: k for c, k in zip(conns, kept)}
        elif conns:
            for conn, _, raw in reader.messages(connections=conns):
                self._raws[conn.id].append(bytes(raw))

    def of(self, conn: Any) -> list[bytes] | None:
        """Return one connection's messages, or None if it was not in the pass."""
        return self._raws.get(conn.id)


def raw_messages(reader: Any, conn: Any, cache: RawMessages | None = None) -> list[bytes]:
    """Return the serialised messages of one connection, in the bag's order."""
    cached = cache.of(conn) if cache is not None else None
    if cached is not None:
        return cached
    return [bytes(raw) for _, _, raw in reader.messages(connections=[conn])]


def _stream_rows(reader: Any, conn: Any, stream: StreamKind, cache: RawMessages | None
                 ) -> tuple[np.ndarray, np.ndarray, Any]:
    """(int64 stamps, rows, the last message deserialised or None) of one connection."""
    from uw_dataset.io.bag.cdr_arrays import decode_fixed
    raws = raw_messages(reader, conn, cache)
    block_rows = stream.block_rows
    fast = decode_fixed(raws, conn.msgtype) if block_rows is not None else None
    if fast is not None and block_rows is not None:
        stamps, block = fast
        last = reader.deserialize(raws[-1], conn.msgtype)
        return stamps, block_rows(block), last
    stamps_list, rows, last = [], [], None
    for raw in raws:
        last = reader.deserialize(raw, conn.msgtype)
        stamps_list.append(stamp_of(last))
        rows.append(stream.row(last))
    times, table = columns(stamps_list, rows)
    return times, table, last


def _density(variance: float, rate: float) -> float:
    """Return the density N of a per-sample variance N^2 rate (messages.imu_covariances)."""
    return float(np.sqrt(max(variance, 0.0) / rate)) if rate else 0.0


def _imu_fields(stamps: list[int], m: Any) -> list:
    gyro, accel = ((float(m.angular_velocity_covariance[0]),
                    float(m.linear_acceleration_covariance[0])) if m is not None else (0.0, 0.0))
    rate = rate_of(stamps)
    return [('rate_hz', rate, ''), ('gyroscope_noise_density', _density(gyro, rate), ''),
            ('accelerometer_noise_density', _density(accel, rate), '')]


def _pressure_name(folder: str, index: int) -> str:
    match = re.fullmatch(r'pressure(\d*)(_clean)?', folder)
    return f'pressure{match.group(1) or 0}{match.group(2) or ""}' if match \
        else f'pressure{index}'


def _pressure_fields(stamps: list[int], m: Any) -> list:
    variance = float(m.variance) if m is not None else 0.0
    return [('rate_hz', rate_of(stamps), ''),
            ('noise_pa', float(np.sqrt(max(variance, 0.0))), ''),
            ('comment_depth', f'depth assumes {ATMOSPHERE_PA:g} Pa, '
                              f'{WATER_DENSITY_KG_M3:g} kg/m^3, {GRAVITY_M_S2:g} m/s^2', '')]


def _magnetometer_fields(stamps: list[int], m: Any) -> list:
    variance = float(m.magnetic_field_covariance[0]) if m is not None else 0.0
    rate = rate_of(stamps)
    return [('rate_hz', rate, ''),
            ('noise_density', float(np.sqrt(max(variance, 0.0) / rate)) if rate > 0 else 0.0,
             '[ T / sqrt(Hz) ] from the covariance')]


def _dvl_row(m: Any) -> list:
    v = m.velocity
    return [v.x, v.y, v.z, m.velocity_mode, m.altitude, *m.range,
            *np.asarray(m.beam_velocity, dtype=float)]


def _dvl_fields(stamps: list[int], m: Any) -> list:
    beams = np.array([[b.x, b.y, b.z] for b in m.beam_unit_vec]) if m is not None \
        else np.zeros((4, 3))
    return [('rate_hz', rate_of(stamps), ''),
            ('beam_unit_vectors', matrix_node(beams), 'DVL frame')]


def _altimeter_row(m: Any) -> list:
    valid = bool(np.isfinite(m.range) and m.min_range <= m.range <= m.max_range)
    return [float(m.range) if valid else -1.0, float(valid)]


def _altimeter_fields(stamps: list[int], m: Any) -> list:
    limits = (float(m.min_range), float(m.max_range), float(m.field_of_view)) \
        if m is not None else (0.0, 0.0, 0.0)
    return [('rate_hz', rate_of(stamps), ''), ('min_range_m', limits[0], ''),
            ('max_range_m', limits[1], ''), ('field_of_view_rad', limits[2], '')]


def _depth_m(pressure_pa: Any) -> Any:
    """Depth of an absolute pressure (one or an array) at the standard sea constants."""
    return (pressure_pa - ATMOSPHERE_PA) / (WATER_DENSITY_KG_M3 * GRAVITY_M_S2)


IMU = StreamKind(
    'sensor_msgs/msg/Imu', 'imu',
    row=lambda m: [m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                   m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z],
    write=lambda folder, t, rows: write_imu_csv(folder, t, rows[:, :3], rows[:, 3:]),
    fields=_imu_fields, defines_body=True, by_topic=True,
    block_rows=lambda v: v[:, [13, 14, 15, 25, 26, 27]])

# the streams after the IMUs (which define the body frame) and the ground truth
STREAMS = (
    StreamKind('sensor_msgs/msg/FluidPressure', 'pressure',
               row=lambda m: [m.fluid_pressure, _depth_m(m.fluid_pressure)],
               write=lambda folder, t, rows: write_pressure_csv(folder, t, rows[:, 0],
                                                                rows[:, 1]),
               fields=_pressure_fields, name=_pressure_name,
               block_rows=lambda v: np.column_stack([v[:, 0], _depth_m(v[:, 0])])),
    StreamKind('sensor_msgs/msg/MagneticField', 'magnetometer',
               row=lambda m: [m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z],
               write=write_magnetometer_csv, fields=_magnetometer_fields,
               block_rows=lambda v: v[:, 0:3]),
    StreamKind('marine_acoustic_msgs/msg/Dvl', 'dvl', row=_dvl_row,
               write=lambda folder, t, rows: write_table_file(folder / 'data.csv',
                                                              dvl_header(), t, rows),
               fields=_dvl_fields),
    StreamKind('sensor_msgs/msg/Range', 'altimeter', row=_altimeter_row,
               write=lambda folder, t, rows: write_table_file(folder / 'data.csv', ALT_HEADER,
                                                              t, rows),
               fields=_altimeter_fields),
)

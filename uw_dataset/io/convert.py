# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset convert``: EuRoC folder -> bag, bag -> EuRoC folder, rosbag2 -> ROS 1.

* EuRoC -> rosbag2 (MCAP): our datasets and real EuRoC sequences in the standard
  layout (``mav0/imu0``, ``cam0``, ``state_groundtruth_estimate0`` ...), through
  :func:`uw_dataset.io.bag_export.build_bag`.
* rosbag2 -> EuRoC: sensor_msgs/Imu topics become ``imu<k>/``,
  ``/ground_truth/pose`` (with ``/ground_truth/odom`` for velocity) becomes
  ``state_groundtruth_estimate0/``, FluidPressure ``pressure<k>/`` and Image
  topics with their CameraInfo ``cam<k>/`` (rgb8/mono8/16-bit PNGs); static tf
  gives each sensor's ``T_BS``.
* rosbag2 -> ROS 1 bag: rosbags' converter.

Topic selection (``--topics``) and renaming (``--rename OLD:NEW``) apply to every
direction; an unknown topic is an error.
"""
from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.core.rotations import quaternion_wxyz_matrix
from uw_dataset.errors import ConfigError, DatasetError, OutputError
from uw_dataset.io.bag_export import build_bag, check_topics
from uw_dataset.io.euroc import CAM_HEADER, GT_HEADER, IMU_HEADER, PRESSURE_HEADER
from uw_dataset.io.fast_csv import write_table_file
from uw_dataset.io.opencv_yaml import matrix_node, write_opencv_yaml

__all__ = ['convert', 'bag_to_euroc', 'bag_to_ros1', 'parse_renames']


def parse_renames(items: list[str] | None) -> dict[str, str]:
    """``['/a:/b']`` -> ``{'/a': '/b'}``; malformed entries are ConfigErrors."""
    out: dict[str, str] = {}
    for item in items or []:
        old, sep, new = item.partition(':')
        if not sep or not old.startswith('/') or not new.startswith('/'):
            raise ConfigError(f'--rename {item}: expected OLD:NEW with both topics starting '
                              'with /')
        out[old] = new
    return out


def bag_to_ros1(src: Path, dst: Path, *, select: list[str] | None = None) -> None:
    """Convert a rosbag2 bag into a ROS 1 ``.bag`` file with rosbags."""
    from rosbags.convert import convert as rosbags_convert
    from rosbags.highlevel import AnyReader

    with AnyReader([src]) as reader:
        check_topics({c.topic for c in reader.connections}, select, {}, 'the bag')
    rosbags_convert([Path(src)], Path(dst), dst_storage='sqlite3', dst_version=None,
                    compress=None, compress_mode='file', default_typestore=None,
                    typestore=None, exclude_topics=[], include_topics=list(select or []),
                    exclude_msgtypes=[], include_msgtypes=[])


def _table(path: Path, header: str, stamps: list[int], rows: list) -> None:
    write_table_file(path, header, np.array(stamps, dtype=np.int64),
                     np.array(rows, dtype=float).reshape(len(stamps), -1))


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _tf_mounts(reader: Any, conns: list) -> dict[str, np.ndarray]:
    """Pose of every frame in base_link (or the root parent) from /tf_static."""
    edges: dict[str, tuple[str, np.ndarray]] = {}
    for conn, _, raw in reader.messages(connections=conns):
        for t in reader.deserialize(raw, conn.msgtype).transforms:
            q = np.array([t.transform.rotation.w, t.transform.rotation.x,
                          t.transform.rotation.y, t.transform.rotation.z])
            m = np.eye(4)
            m[:3, :3] = quaternion_wxyz_matrix(q / np.linalg.norm(q))
            m[:3, 3] = [t.transform.translation.x, t.transform.translation.y,
                        t.transform.translation.z]
            edges[t.child_frame_id] = (t.header.frame_id, m)
    mounts: dict[str, np.ndarray] = {}
    for child in edges:
        m = np.eye(4)
        frame = child
        for _ in range(32):
            if frame not in edges:
                break
            parent, step = edges[frame]
            m = step @ m
            frame = parent
        mounts[child] = m
    return mounts


def bag_to_euroc(src: Path, dst: Path, *, select: list[str] | None = None,
                 rename: dict[str, str] | None = None) -> dict[str, int]:
    """Write a rosbag2 bag as an EuRoC folder ``dst/mav0``; returns rows per folder."""
    import cv2
    from rosbags.highlevel import AnyReader

    rename = rename or {}
    mav = Path(dst) / 'mav0'
    written: dict[str, int] = {}
    with AnyReader([Path(src)]) as reader:
        topics = {c.topic: c for c in reader.connections}
        check_topics(set(topics), select, rename, 'the bag')
        keep = [c for c in reader.connections if not select or c.topic in select]
        mounts = _tf_mounts(reader, [c for c in reader.connections if c.topic == '/tf_static'])
        imu_topics = sorted(c.topic for c in keep if c.msgtype == 'sensor_msgs/msg/Imu')
        cams = sorted(c.topic for c in keep if c.msgtype == 'sensor_msgs/msg/Image')
        infos = {c.topic.rsplit('/', 1)[0]: c for c in reader.connections
                 if c.msgtype == 'sensor_msgs/msg/CameraInfo'}
        body_frame = None
        for k, topic in enumerate(imu_topics):
            stamps, rows, frame = [], [], ''
            for conn, _, raw in reader.messages(connections=[topics[topic]]):
                m = reader.deserialize(raw, conn.msgtype)
                frame = m.header.frame_id
                stamps.append(_stamp(m))
                rows.append([m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                             m.linear_acceleration.x, m.linear_acceleration.y,
                             m.linear_acceleration.z])
            name = rename.get(topic, topic).strip('/').replace('/', '_')
            _table(mav / name / 'data.csv', IMU_HEADER, stamps, rows)
            body_frame = body_frame or frame
            written[name] = len(stamps)
            _write_sensor_yaml(mav / name, 'imu', mounts, frame, body_frame,
                               [('rate_hz', _rate(stamps), '')])
        gt_topic = next((t for t in ('/ground_truth/pose',) if t in topics and
                         (not select or t in select)), None)
        if gt_topic:
            odom = {}
            if '/ground_truth/odom' in topics:
                for conn, _, raw in reader.messages(connections=[topics['/ground_truth/odom']]):
                    m = reader.deserialize(raw, conn.msgtype)
                    odom[_stamp(m)] = m
            stamps, rows = [], []
            for conn, _, raw in reader.messages(connections=[topics[gt_topic]]):
                m = reader.deserialize(raw, conn.msgtype)
                s = _stamp(m)
                o = m.pose.orientation
                r = quaternion_wxyz_matrix(np.array([o.w, o.x, o.y, o.z]))
                v = np.zeros(3)
                if s in odom:
                    tw = odom[s].twist.twist.linear
                    v = r @ np.array([tw.x, tw.y, tw.z])
                p = m.pose.position
                rows.append([p.x, p.y, p.z, o.w, o.x, o.y, o.z, *v, 0, 0, 0, 0, 0, 0])
                stamps.append(s)
            _table(mav / 'state_groundtruth_estimate0' / 'data.csv', GT_HEADER, stamps, rows)
            written['state_groundtruth_estimate0'] = len(stamps)
        for k, conn in enumerate(c for c in keep if c.msgtype == 'sensor_msgs/msg/FluidPressure'):
            stamps, rows, frame = [], [], ''
            for c2, _, raw in reader.messages(connections=[conn]):
                m = reader.deserialize(raw, c2.msgtype)
                frame = m.header.frame_id
                stamps.append(_stamp(m))
                rows.append([m.fluid_pressure, (m.fluid_pressure - 101325.0) / (1025.0 * 9.81)])
            name = rename.get(conn.topic, conn.topic).strip('/').replace('/', '_')
            match = re.fullmatch(r'pressure(\d*)(_clean)?', name)
            name = (f'pressure{match.group(1) or 0}{match.group(2) or ""}' if match
                    else f'pressure{k}')
            _table(mav / name / 'data.csv', PRESSURE_HEADER, stamps, rows)
            _write_sensor_yaml(mav / name, 'pressure', mounts, frame, body_frame,
                               [('rate_hz', _rate(stamps), ''),
                                ('comment_depth', 'depth assumes 101325 Pa, 1025 kg/m^3, '
                                                  '9.81 m/s^2', '')])
            written[name] = len(stamps)
        for k, topic in enumerate(cams):
            name = f'cam{k}'
            folder = mav / name
            (folder / 'data').mkdir(parents=True, exist_ok=True)
            stamps, frame = [], ''
            for conn, _, raw in reader.messages(connections=[topics[topic]]):
                m = reader.deserialize(raw, conn.msgtype)
                frame = m.header.frame_id
                s = _stamp(m)
                pixels = _image_pixels(m)
                if not cv2.imwrite(str(folder / 'data' / f'{s}.png'), pixels):
                    raise DatasetError(f'{topic}: cannot write image {s}')
                stamps.append(s)
            (folder / 'data.csv').write_text(CAM_HEADER + '\n'
                                             + ''.join(f'{s},{s}.png\n' for s in stamps))
            extra = [('rate_hz', _rate(stamps), '')]
            info_conn = infos.get(topic.rsplit('/', 1)[0])
            if info_conn is not None:
                for c2, _, raw in reader.messages(connections=[info_conn]):
                    info = reader.deserialize(raw, c2.msgtype)
                    coeffs = [float(v) for v in list(info.d)[:4]]
                    extra += [('resolution', [int(info.width), int(info.height)], ''),
                              ('camera_model', 'pinhole', ''),
                              ('intrinsics', [float(info.k[0]), float(info.k[4]),
                                              float(info.k[2]), float(info.k[5])], ''),
                              ('distortion_model', 'radial-tangential', ''),
                              ('distortion_coefficients', coeffs + [0.0] * (4 - len(coeffs)),
                               '')]
                    break
            _write_sensor_yaml(folder, 'camera', mounts, frame, body_frame, extra)
            written[name] = len(stamps)
    if not written:
        raise DatasetError(f'{src}: no topic that maps to an EuRoC folder')
    return written


def _rate(stamps: list[int]) -> float:
    if len(stamps) < 2:
        return 0.0
    return float(round(1e9 * (len(stamps) - 1) / (stamps[-1] - stamps[0]), 6))


def _image_pixels(msg: Any) -> np.ndarray:
    import cv2
    shapes = {'rgb8': (np.uint8, 3), 'bgr8': (np.uint8, 3), 'mono8': (np.uint8, 1),
              'rgb16': (np.uint16, 3), 'mono16': (np.uint16, 1)}
    if msg.encoding not in shapes:
        raise DatasetError(f'image encoding {msg.encoding} has no PNG mapping')
    dtype, channels = shapes[msg.encoding]
    row_items = msg.step // np.dtype(dtype).itemsize
    pixels = np.frombuffer(bytes(msg.data), dtype=dtype).reshape(msg.height, row_items)
    pixels = pixels[:, :msg.width * channels].reshape(msg.height, msg.width, channels)
    if channels == 1:
        return pixels[:, :, 0]
    return pixels if msg.encoding == 'bgr8' else cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR)


def _write_sensor_yaml(folder: Path, kind: str, mounts: dict[str, np.ndarray], frame: str,
                       body: str | None, extra: list) -> None:
    t_base_s = mounts.get(frame, np.eye(4))
    t_base_b = mounts.get(body or '', np.eye(4))
    t_bs = np.linalg.inv(t_base_b) @ t_base_s
    write_opencv_yaml(folder / 'sensor.yaml', [
        ('sensor_type', kind, ''), ('comment', f'converted from a rosbag2 bag, frame {frame}', ''),
        ('T_BS', matrix_node(t_bs), ''), ('T_base_link_S', matrix_node(t_base_s), '')] + extra)


def convert(src: Path, dst: Path, *, to: str | None = None, select: list[str] | None = None,
            rename: dict[str, str] | None = None, compression: str = 'zstd') -> str:
    """Convert between an EuRoC folder, a rosbag2 bag and a ROS 1 bag; returns what it did."""
    src, dst = Path(src), Path(dst)
    if not src.exists():
        raise DatasetError(f'{src}: no such file or folder')
    if dst.exists():
        raise OutputError(f'{dst}: exists; refusing to overwrite')
    is_bag = (src / 'metadata.yaml').exists()
    is_euroc = src.is_dir() and any(src.glob('mav*/imu0'))
    if not is_bag and not is_euroc:
        raise DatasetError(f'{src}: neither a rosbag2 bag (metadata.yaml) nor an EuRoC folder '
                           '(mav0/imu0)')
    if to is None:
        to = 'ros1' if dst.suffix == '.bag' else ('euroc' if is_bag else 'bag')
    if is_euroc:
        if to != 'bag':
            raise ConfigError(f'--to {to}: an EuRoC folder converts to a bag only')
        build_bag(src, dst, compression=compression, select=select, rename=rename)
        return f'EuRoC folder {src} -> rosbag2 bag {dst}'
    if to == 'ros1':
        if rename:
            raise ConfigError('--rename: not supported for ROS 1 output')
        bag_to_ros1(src, dst, select=select)
        return f'rosbag2 bag {src} -> ROS 1 bag {dst}'
    if to == 'euroc':
        staging = dst.parent / f'.{dst.name}.partial'
        shutil.rmtree(staging, ignore_errors=True)
        try:
            bag_to_euroc(src, staging, select=select, rename=rename)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        staging.rename(dst)
        return f'rosbag2 bag {src} -> EuRoC folder {dst}'
    raise ConfigError(f'--to {to}: a rosbag2 bag converts to euroc or ros1')

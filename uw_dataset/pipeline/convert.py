# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset convert``: EuRoC folder -> bag, bag -> EuRoC folder, rosbag2 -> ROS 1.

* EuRoC -> rosbag2 (MCAP): our datasets and real EuRoC sequences in the standard
  layout (``mav0/imu0``, ``cam0``, ``state_groundtruth_estimate0`` ...), through
  :func:`uw_dataset.io.bag.export.build_bag`.
* rosbag2 -> EuRoC: sensor_msgs/Imu topics become ``imu<k>/``,
  ``/ground_truth/pose`` (with ``/ground_truth/odom`` for velocity) becomes
  ``state_groundtruth_estimate0/``, the sampled streams of convert_streams.STREAMS
  (FluidPressure ``pressure<k>/``, MagneticField, Dvl, Range) their folders, and
  Image topics with their CameraInfo ``cam<k>/`` (rgb8/mono8/16-bit PNGs); static tf
  gives each sensor's ``T_BS``.
* rosbag2 -> ROS 1 bag: rosbags' converter into ROS 1 Noetic's message types.

Topic selection (``--topics``) and renaming (``--rename OLD:NEW``) apply to every
direction; an unknown topic is an error.
"""
from __future__ import annotations

import logging
import re
import shutil
from pathlib import Path
from typing import Any, Iterator, Literal

import numpy as np

from uw_dataset.base.naming import GROUND_TRUTH_TF, mav_name
from uw_dataset.base.rotations import matrix_quaternion_wxyz, quaternion_wxyz_matrix
from uw_dataset.errors import ConfigError, DatasetError, OutputError
from uw_dataset.io.bag.export import build_bag, check_topics
from uw_dataset.io.bag.info import reading_bag, reading_folder
from uw_dataset.io.euroc import GROUND_TRUTH_FOLDER, write_ground_truth, write_image_list
from uw_dataset.io.opencv_yaml import matrix_node
from uw_dataset.pipeline.convert_cameras import write_cameras, write_png
from uw_dataset.pipeline.convert_streams import (IMU, STREAMS, deserialized,
                                                 RawMessages, folder_name, rate_of,
                                                 raw_messages, stamp_of, write_converted_yaml,
                                                 write_streams)
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['convert', 'bag_to_euroc', 'bag_to_ros1', 'ros1_typestore', 'parse_renames']

LOG = logging.getLogger(__name__)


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


def ros1_typestore() -> Any:
    """ROS 1 Noetic's message types, the destination of :func:`bag_to_ros1`.

    A ROS 1 subscriber accepts a connection only if its md5 is ROS 1's: the ROS 2
    definitions differ for some types (CameraInfo's ``d k r p`` are ``D K R P`` in ROS 1),
    so every type Noetic knows is written with Noetic's definition and the messages are
    converted field by field (rosbags matches renamed fields by type, in order); a type
    Noetic lacks (tf2_msgs, marine_acoustic_msgs) is copied from the bag in ROS 1 form.
    """
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS1_NOETIC)


def bag_to_ros1(src: Path, dst: Path, *, select: list[str] | None = None) -> None:
    """Convert a rosbag2 bag into a ROS 1 ``.bag`` file with ROS 1 Noetic's message types."""
    import contextlib
    import io

    from rosbags.convert import convert as rosbags_convert
    from rosbags.highlevel import AnyReader

    with AnyReader([src]) as reader:
        check_topics({c.topic for c in reader.connections}, select, {}, 'the bag')
    # rosbags takes dst_version None (its newest) though its annotation says int; it
    # prints each type it migrates ("Msgtype will be migrated: ...") on stdout
    with contextlib.redirect_stdout(io.StringIO()):
        rosbags_convert([Path(src)], Path(dst), dst_storage='sqlite3',
                        dst_version=None,  # type: ignore[arg-type]
                        compress=None, compress_mode='file', default_typestore=None,
                        typestore=ros1_typestore(), exclude_topics=[],
                        include_topics=list(select or []),
                        exclude_msgtypes=[], include_msgtypes=[])


def _tf_mounts(reader: Any, conns: list) -> dict[str, np.ndarray]:
    """Pose of every frame in base_link (or the root parent) from /tf_static."""
    edges: dict[str, tuple[str, np.ndarray]] = {}
    if not conns:                  # (rosbags reads every message for an empty list)
        return {}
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


def _pose_block(reader: Any, conn: Any, cache: RawMessages) -> tuple[np.ndarray, np.ndarray]:
    """(stamps, float64 block) of a PoseStamped or Odometry topic (io/bag/cdr_arrays.py).

    Position, orientation x y z w first; an Odometry's twist at 43:49. Messages that do not
    share one layout are deserialised one by one into the same columns.
    """
    from uw_dataset.io.bag.cdr_arrays import decode_fixed
    raws = raw_messages(reader, conn, cache)
    fast = decode_fixed(raws, conn.msgtype)
    if fast is not None:
        return fast
    stamps, rows = [], []
    for raw in raws:
        m = reader.deserialize(raw, conn.msgtype)
        pose = m.pose.pose if hasattr(m, 'twist') else m.pose
        p, o = pose.position, pose.orientation
        row = [p.x, p.y, p.z, o.x, o.y, o.z, o.w] + [0.0] * 36
        if hasattr(m, 'twist'):
            lin, ang = m.twist.twist.linear, m.twist.twist.angular
            row += [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]
        stamps.append(stamp_of(m))
        rows.append(row)
    return np.array(stamps, dtype=np.int64), np.array(rows, dtype=float).reshape(len(rows), -1)


def _write_ground_truth(reader: Any, topics: dict, mav: Path, t_base_body: np.ndarray,
                        written: dict[str, int], cache: RawMessages) -> None:
    """/ground_truth/pose (+ /ground_truth/odom) -> the body (first IMU) frame's ground truth.

    The bag holds base_link's pose; EuRoC's ground truth is that of B, the IMU
    frame: T_WS = T_WB T_BS, v_S = v_B + w x (R_WB t_BS).
    """
    pose_stamps, pose = _pose_block(reader, topics['/ground_truth/pose'], cache)
    n = pose_stamps.size
    twist = np.zeros((n, 6))                  # [linear, angular] in base_link, 0 where none
    has_twist = np.zeros(n, dtype=bool)
    if '/ground_truth/odom' in topics:
        odom_stamps, odom = _pose_block(reader, topics['/ground_truth/odom'], cache)
        row_of = dict(zip(odom_stamps.tolist(), range(odom_stamps.size)))   # last one wins
        rows_in = np.array([row_of.get(s, -1) for s in pose_stamps.tolist()], dtype=np.int64)
        has_twist = rows_in >= 0
        twist[has_twist] = odom[rows_in[has_twist], 43:49]
    # every pose at once: the rotations, cross products and quaternions elementwise, the
    # products with a matrix as numpy's stacked matmul does them (the BLAS call of one
    # product per pose, so the same bits as one at a time)
    r_wb = np.ascontiguousarray(np.moveaxis(quaternion_wxyz_matrix(pose[:, [6, 3, 4, 5]].T),
                                            -1, 0)) if n else np.zeros((0, 3, 3))
    lever = np.matmul(r_wb, t_base_body[:3, 3])
    omega_w = np.matmul(r_wb, np.ascontiguousarray(twist[:, 3:6])[:, :, None])[:, :, 0]
    v_lin = np.matmul(r_wb, np.ascontiguousarray(twist[:, 0:3])[:, :, None])[:, :, 0]
    r_ws = np.matmul(r_wb, t_base_body[:3, :3])
    v_w = v_lin + np.cross(omega_w, lever)
    v_w[~has_twist] = 0.0
    q_ws = matrix_quaternion_wxyz(r_ws) if n else np.zeros((0, 4))
    times = pose_stamps.astype(np.int64)
    table = np.column_stack([pose[:, 0:3] + lever, q_ws, v_w, np.zeros((n, 6))]).reshape(n, -1)
    write_ground_truth(mav / GROUND_TRUTH_FOLDER, times, table[:, 0:3], table[:, 3:7],
                       table[:, 7:10], table[:, 10:13], table[:, 13:16],
                       'converted from a rosbag2 bag: /ground_truth/pose (+ odom twist) moved '
                       'from base_link to B (the first IMU); biases unknown (0)')
    written[GROUND_TRUTH_FOLDER] = n


_SONAR_TYPE = 'marine_acoustic_msgs/msg/ProjectedSonarImage'
_SONAR_DTYPES = {0: np.uint8, 2: np.uint16}      # SonarImageData.DTYPE_UINT8 / _UINT16


def _sonar_pixels(m: Any, topic: str) -> np.ndarray:
    """Return the polar image (bins x beams) of a ProjectedSonarImage."""
    image = m.image
    if image.dtype not in _SONAR_DTYPES:
        raise DatasetError(f'{topic}: sonar image dtype {image.dtype} has no PNG mapping '
                           '(supported: 0 uint8, 2 uint16); leave the topic out with --topics')
    order: Literal['<', '>'] = '>' if image.is_bigendian else '<'
    dtype = np.dtype(_SONAR_DTYPES[image.dtype]).newbyteorder(order)
    data = np.frombuffer(bytes(image.data), dtype=dtype)
    beams, bins = int(image.beam_count), len(m.ranges)
    if beams < 1 or data.size != beams * bins:
        raise DatasetError(f'{topic}: sonar image of {data.size} values is not {bins} ranges x '
                           f'{beams} beams')
    return data.reshape(bins, beams).astype(_SONAR_DTYPES[image.dtype])


def _sonar_fields(m: Any, pixels: np.ndarray, stamps: list[int]) -> list:
    """sensor.yaml geometry of a sonar from its last message (io.bag.acoustic's inverse)."""
    azimuths = np.array([np.arctan2(-d.y, d.z) for d in m.beam_directions])
    ranges = np.asarray(m.ranges, dtype=float)
    # the bin from the span of the (float32) centres, not one difference of them
    bin_m = float(ranges[-1] - ranges[0]) / (ranges.size - 1) if ranges.size > 1 else 1.0
    low = float(ranges[0]) - bin_m / 2
    rx = np.asarray(m.ping_info.rx_beamwidths, dtype=float)
    tx = np.asarray(m.ping_info.tx_beamwidths, dtype=float)
    return [('rate_hz', rate_of(stamps), ''), ('beams', int(pixels.shape[1]), ''),
            ('bins', int(pixels.shape[0]), ''),
            ('beam_azimuths_rad', matrix_node(azimuths[None]), 'left positive'),
            ('horizontal_fov_deg', float(np.degrees(rx[0] * pixels.shape[1])) if rx.size
             else 0.0, ''),
            ('vertical_fov_deg', float(np.degrees(tx[0])) if tx.size else 0.0, ''),
            ('min_range_m', low, ''), ('max_range_m', low + bin_m * pixels.shape[0], ''),
            ('bin_m', bin_m, 'row r covers min_range_m + [r, r + 1) bin_m'),
            ('intensity_scale', float(np.iinfo(pixels.dtype).max),
             'png value = intensity x scale')]


def _write_sonars(reader: Any, conns: list, mav: Path, mounts: dict, body_frame: str | None,
                  rename: dict, written: dict[str, int]) -> None:
    for conn in conns:
        name = folder_name(rename.get(conn.topic, conn.topic))
        (mav / name / 'data').mkdir(parents=True, exist_ok=True)
        stamps: list[int] = []
        m, pixels = None, np.zeros((0, 0), np.uint16)
        for m in deserialized(reader, conn):
            pixels = _sonar_pixels(m, conn.topic)
            stamps.append(stamp_of(m))
            write_png(mav / name / 'data' / f'{stamps[-1]}.png', pixels, conn.topic)
        if m is None:
            continue
        write_image_list(mav / name, stamps)
        # the message's frame is <sonar>_acoustic (z forward): the folder's is the sonar's
        frame = m.header.frame_id.removesuffix('_acoustic')
        write_converted_yaml(mav / name, 'sonar', mounts,
                             frame if frame in mounts else m.header.frame_id, body_frame,
                             _sonar_fields(m, pixels, stamps))
        written[name] = len(stamps)


_VEHICLE_TOPIC = re.compile(r'^/(mav[0-9A-Za-z]+)(/.+)$')


def _vehicle_groups(conns: list, rename: dict[str, str]) -> dict[str, tuple[list, dict]]:
    """Return the connections per vehicle folder, with the names their folders come from.

    A bag of several vehicles names their topics ``/mav<id>/...`` (as ours do): each
    goes to ``mav<id>/`` under its name without the prefix; otherwise every topic is
    vehicle 0's. Global topics (``/tf_static``, ``/tf``, ``/clock``) belong to none.
    """
    prefixed = {c.topic: _VEHICLE_TOPIC.match(c.topic) for c in conns}
    if not any(prefixed.values()):
        return {mav_name('0'): (list(conns), dict(rename))}
    groups: dict[str, tuple[list, dict]] = {}
    for conn in conns:
        match = prefixed[conn.topic]
        if match is None:
            continue
        members, names = groups.setdefault(match.group(1), ([], {}))
        members.append(conn)
        names[conn.topic] = rename.get(conn.topic, match.group(2))
    return groups


class _KeptReader:
    """A rosbags reader whose messages of the topics its writer kept come from memory.

    ``kept``: topic -> (stamp, serialised message) in the order written
    (:attr:`BagWriter.kept`), the same bytes the file holds; a request for any other
    topic reads the file. A topic's messages come in stamp order, as rosbags gives them.
    """

    def __init__(self, reader: Any, kept: dict[str, list[tuple[int, bytes]]]) -> None:
        self._reader, self._kept = reader, kept

    def __getattr__(self, name: str) -> Any:
        return getattr(self._reader, name)

    def messages(self, connections: Any = ()) -> Iterator[tuple[Any, int, bytes]]:
        conns = list(connections)
        if not conns or any(c.topic not in self._kept for c in conns):
            yield from self._reader.messages(connections=conns)
            return
        merged = [(stamp, conn, data) for conn in conns for stamp, data in self._kept[conn.topic]]
        merged.sort(key=lambda item: item[0])            # stable: equal stamps as written
        for stamp, conn, data in merged:
            yield conn, stamp, data

    def raws_of(self, conn: Any) -> list[bytes] | None:
        """Return one kept topic's messages in :meth:`messages`' order (None: not kept)."""
        kept = self._kept.get(conn.topic)
        if kept is None:
            return None
        stamps = np.fromiter((stamp for stamp, _ in kept), dtype=np.int64, count=len(kept))
        if stamps.size > 1 and np.any(np.diff(stamps) < 0):     # stable, as messages sorts
            return [kept[i][1] for i in np.argsort(stamps, kind='stable').tolist()]
        return [data for _, data in kept]


def bag_to_euroc(src: Path, dst: Path, *, select: list[str] | None = None,
                 rename: dict[str, str] | None = None,
                 kept: dict[str, list[tuple[int, bytes]]] | None = None) -> dict[str, int]:
    """Write a rosbag2 bag as an EuRoC folder ``dst/mav0`` (``mav<id>`` each of several).

    ``kept``: the messages its writer kept in memory (:attr:`BagWriter.kept`), read from
    there instead of the file (the recorder's export at the end of a live run).

    Returns rows per folder (``mav<id>/<folder>`` with several vehicles).
    Images: ``/camK/image_raw`` -> ``camK/``, ``/camK/<kind>`` -> ``camK_<kind>/``
    (8/16-bit PNGs); 32FC1 depth -> KITTI uint16 PNG (256 per metre, 0 = invalid)
    in ``camK_depth/`` and the exact float32 metres as EXR in ``camK_depth_exr/``.
    """
    from rosbags.highlevel import AnyReader

    written: dict[str, int] = {}
    with AnyReader([Path(src)]) as opened:
        reader: Any = _KeptReader(opened, kept) if kept else opened
        topics = {c.topic: c for c in reader.connections}
        check_topics(set(topics), select, rename or {}, 'the bag')
        keep = [c for c in reader.connections if not select or c.topic in select]
        mounts = _tf_mounts(reader, [c for c in reader.connections if c.topic == '/tf_static'])
        groups = _vehicle_groups(reader.connections, rename or {})
        for mav, (conns, names) in sorted(groups.items()):
            rows = _vehicle_to_euroc(reader, conns, [c for c in conns if c in keep],
                                     DatasetLayout(dst).root / mav, mounts, names)
            written.update({(f'{mav}/{k}' if len(groups) > 1 else k): n
                            for k, n in rows.items()})
    if not written:
        raise DatasetError(f'{src}: no topic that maps to an EuRoC folder')
    return written


def _vehicle_to_euroc(reader: Any, conns: list, keep: list, mav: Path, mounts: dict,
                      names: dict[str, str]) -> dict[str, int]:
    """Write one vehicle's topics (``conns``; ``keep``: those selected) into ``mav``.

    ``names``: the name each topic's folder comes from (the topic, or its rename).
    """
    written: dict[str, int] = {}
    by_name = {names.get(c.topic, c.topic): c for c in conns}
    gt_pose, gt_odom = '/ground_truth/pose', '/ground_truth/odom'
    samples = {IMU.msgtype, *(s.msgtype for s in STREAMS)}
    cache = RawMessages(reader, [c for c in keep if c.msgtype in samples or
                                 names.get(c.topic, c.topic) in (gt_pose, gt_odom)])
    body_frame = write_streams(reader, [c for c in keep if c.msgtype == IMU.msgtype], IMU,
                               mav, mounts, None, names, written, cache)
    if gt_pose in {names.get(c.topic, c.topic) for c in keep}:
        _write_ground_truth(reader, {k: by_name[k] for k in (gt_pose, gt_odom) if k in by_name},
                            mav, mounts.get(body_frame or '', np.eye(4)), written, cache)
    for stream in STREAMS:
        write_streams(reader, [c for c in keep if c.msgtype == stream.msgtype], stream,
                      mav, mounts, body_frame, names, written, cache)
    _write_sonars(reader, [c for c in keep if c.msgtype == _SONAR_TYPE], mav, mounts,
                  body_frame, names, written)
    infos = {c.topic.rsplit('/', 1)[0]: c for c in conns
             if c.msgtype == 'sensor_msgs/msg/CameraInfo'}
    names = {**{space: names.get(c.topic, c.topic).rsplit('/', 1)[0]      # a camera's folder
                for space, c in infos.items()}, **names}
    images = [c for c in keep if c.msgtype == 'sensor_msgs/msg/Image' and c.msgcount]
    write_cameras(reader, images, infos, mav, mounts, body_frame, names, written)
    return written


def convert(src: Path, dst: Path, *, to: str | None = None, select: list[str] | None = None,
            rename: dict[str, str] | None = None, compression: str = 'zstd',
            ground_truth_tf: str = GROUND_TRUTH_TF,
            kept: dict[str, list[tuple[int, bytes]]] | None = None) -> str:
    """Convert between an EuRoC folder, a rosbag2 bag and a ROS 1 bag; returns what it did.

    ``ground_truth_tf``: EuRoC -> bag, the frame the ground truth moves on ``/tf``.
    ``kept``: bag -> EuRoC, the messages the bag's writer kept (:func:`bag_to_euroc`).
    """
    src, dst = Path(src), Path(dst)
    if not src.exists():
        raise DatasetError(f'{src}: no such file or folder')
    if dst.exists():
        raise OutputError(f'{dst}: exists; refusing to overwrite')
    is_bag = (src / 'metadata.yaml').exists()
    is_euroc = src.is_dir() and any((p / 'imu0').is_dir()
                                    for p in DatasetLayout(src).mav_folders())
    if not is_bag and not is_euroc:
        raise DatasetError(f'{src}: neither a rosbag2 bag (metadata.yaml) nor an EuRoC folder '
                           '(mav0/imu0)')
    if to is None:
        to = 'ros1' if dst.suffix == '.bag' else ('euroc' if is_bag else 'bag')
    if is_euroc:
        if to != 'bag':
            raise ConfigError(f'--to {to}: an EuRoC folder converts to a bag only')
        with reading_folder(src):
            build_bag(src, dst, compression=compression, select=select, rename=rename,
                      scenario_file=DatasetLayout(src).resolved,
                      ground_truth_tf=ground_truth_tf)
        return f'EuRoC folder {src} -> rosbag2 bag {dst}'
    if to not in ('ros1', 'euroc'):
        raise ConfigError(f'--to {to}: a rosbag2 bag converts to euroc or ros1')
    if to == 'ros1' and rename:
        raise ConfigError('--rename: not supported for ROS 1 output')
    # written under a hidden name, renamed when complete: no half output under DST
    staging = dst.parent / f'.{dst.stem}.partial{dst.suffix}'
    _remove(staging)
    try:
        with reading_bag(src, staging):
            if to == 'ros1':
                bag_to_ros1(src, staging, select=select)
            else:
                bag_to_euroc(src, staging, select=select, rename=rename, kept=kept)
    except BaseException:
        _remove(staging)
        raise
    staging.rename(dst)
    kind = 'ROS 1 bag' if to == 'ros1' else 'EuRoC folder'
    return f'rosbag2 bag {src} -> {kind} {dst}'


def _remove(path: Path) -> None:
    if path.is_dir():
        shutil.rmtree(path, ignore_errors=True)
    elif path.exists() or path.is_symlink():
        path.unlink()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Build a rosbag2 MCAP bag from a dataset folder (ours, or a plain EuRoC sequence).

Topics per vehicle (prefixed ``/mav<id>`` when a dataset has several vehicles):
``/imu0`` (configured stream, covariances from the noise model), ``/imu0_clean``,
``/pressure`` (absolute Pa), ``/ground_truth/pose`` (PoseStamped of base_link in
world), ``/ground_truth/odom`` (Odometry world -> base_link, twist in base_link),
``/tf`` (world -> base_link_gt: base.naming.GROUND_TRUTH_TF), ``/tf_static`` (base_link ->
every sensor, and cam -> cam_optical), ``/cam0/camera_info`` and, where images exist,
``/cam0/image_raw`` (rgb8) and one topic per sibling image folder
(``cam0_depth`` -> ``/cam0/depth`` as 32FC1 metres, REP-118, and so
``cam0_snow_depth``; ``cam0_snow`` -> ``/cam0/snow_mask`` mono8; others
``/cam0/<kind>``). Streams sampled at the same instant carry the same stamp.
Images are read one at a time while writing, so memory does not grow with the
sequence.
"""
from __future__ import annotations

import functools
import hashlib
import heapq
import re
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.naming import (GROUND_TRUTH_TF, GROUND_TRUTH_TF_CHOICES, MAV_GLOB,
                                    PLAIN_NAME)
from uw_dataset.base.rotations import quaternion_wxyz_matrix
from uw_dataset.base.untrusted import read_data_csv
from uw_dataset.errors import ConfigError, DatasetError
from uw_dataset.io.bag import messages as rm
from uw_dataset.io.bag.writer import LATCHED_QOS, SENSOR_QOS, BagWriter
from uw_dataset.io.bag.acoustic import (altimeter_items, dvl_items, sonar_frame_transform,
                                        sonar_items)
from uw_dataset.io.euroc import (ALT_HEADER, GROUND_TRUTH_FOLDER, GT_HEADER, IMU_HEADER,
                                 MAG_HEADER, PRESSURE_HEADER, camera_lens, dvl_header,
                                 read_stamped_table)
from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['build_bag', 'check_topics', 'TOPIC_OF_FOLDER']

_Item = tuple[int, int, str, Callable[[], Any]]


def check_topics(available: set[str], select: list[str] | None, rename: dict[str, str],
                 source: str) -> None:
    """Raise ConfigError for a selected or renamed topic that ``source`` does not have."""
    unknown = [t for t in list(select or []) + list(rename) if t not in available]
    if unknown:
        raise ConfigError(f'unknown topic {unknown[0]} ({source} has: '
                          f'{", ".join(sorted(available))})')


def _matrix(node: Any, default: FloatArray | None = None) -> FloatArray:
    if node is None:
        if default is None:
            raise DatasetError('missing T_BS')
        return default
    return node_matrix(node)


class _Vehicle:
    """Paths and mounts of one ``mav<id>`` folder."""

    ground_truth_tf = GROUND_TRUTH_TF       # build_bag sets the run's choice

    def __init__(self, mav: Path, prefix: str) -> None:
        self.mav = mav
        self.prefix = prefix
        if not (mav / 'imu0' / 'data.csv').exists():
            raise DatasetError(f'{mav}: no imu0/data.csv (not an EuRoC vehicle folder)')
        imu_yaml = read_opencv_yaml(mav / 'imu0' / 'sensor.yaml') \
            if (mav / 'imu0' / 'sensor.yaml').exists() else {}
        # base_link <- imu0 (ours) ; for plain EuRoC, base_link := B = imu0 frame
        self.t_base_imu0 = _matrix(imu_yaml.get('T_base_link_S'), np.eye(4))
        self._tables: dict[tuple[str, str], tuple[IntArray, FloatArray]] = {}
        self._docs: dict[str, dict[str, Any]] | None = None

    def frame(self, name: str) -> str:
        """Return the tf frame ``name`` of this vehicle (under its prefix, if any)."""
        return f'{self.prefix.strip("/")}/{name}' if self.prefix else name

    def table(self, folder: str, header: str) -> tuple[IntArray, FloatArray]:
        """``<folder>/data.csv`` as (exact int64 stamps, float rows), read once.

        Several streams use imu0. The float rows' column 0 holds a stamp past 2^53 ns
        to 256 ns only: the stamps come from the int64 column.
        """
        key = (folder, header)
        if key not in self._tables:
            stamps, table = read_stamped_table(self.mav / folder / 'data.csv', header,
                                               exact=False)
            if not table.size:
                raise DatasetError(f'{self.mav / folder / "data.csv"}: no data rows')
            self._tables[key] = (stamps, table)
        return self._tables[key]

    def docs(self) -> dict[str, dict[str, Any]]:
        """Return the sensor.yaml of every folder with data.csv, read once."""
        if self._docs is None:
            self._docs = {p.name: read_opencv_yaml(p / 'sensor.yaml')
                          for p in sorted(self.mav.iterdir())
                          if (p / 'data.csv').exists() and (p / 'sensor.yaml').exists()}
        return self._docs

    def mount(self, folder: str) -> FloatArray:
        """Pose of a sensor folder's frame in base_link."""
        doc = read_opencv_yaml(self.mav / folder / 'sensor.yaml')
        if 'T_base_link_S' in doc:
            return _matrix(doc['T_base_link_S'])
        return self.t_base_imu0 @ _matrix(doc.get('T_BS'), np.eye(4))


def _imu_stream(f: rm.RosbagsFactory, veh: _Vehicle, folder: str, topic: str,
                order: int) -> tuple[Iterator[_Item], int | None]:
    stamps, rows = veh.table(folder, IMU_HEADER)
    doc = read_opencv_yaml(veh.mav / folder / 'sensor.yaml') \
        if (veh.mav / folder / 'sensor.yaml').exists() else {}
    rate = float(doc.get('rate_hz', 200.0))
    gyro_cov, accel_cov = rm.imu_covariances(float(doc.get('gyroscope_noise_density', 0.0)),
                                             float(doc.get('accelerometer_noise_density', 0.0)),
                                             rate)
    frame = veh.frame(folder.removesuffix('_clean'))
    items = ((int(s), order, topic,
              (lambda s=s, r=r: rm.imu_msg(f, int(s), frame, r[1:4], r[4:7], gyro_cov,
                                           accel_cov)))
             for s, r in zip(stamps, rows))
    return items, (int(stamps[0]) if stamps.size else None)


def _pressure_stream(f: rm.RosbagsFactory, veh: _Vehicle, folder: str,
                     order: int) -> tuple[str, Iterator[_Item]]:
    stamps, rows = veh.table(folder, PRESSURE_HEADER)
    doc = read_opencv_yaml(veh.mav / folder / 'sensor.yaml')
    variance = float(doc.get('noise_pa', 0.0)) ** 2
    name = folder.removesuffix('_clean')
    suffix = '_clean' if folder.endswith('_clean') else ''
    index = name.removeprefix('pressure')
    topic = f'{veh.prefix}/pressure{index if index != "0" else ""}{suffix}'
    frame = veh.frame(name)
    return topic, ((int(s), order, topic,
                    lambda s=s, r=r: rm.fluid_pressure_msg(f, int(s), frame, r[1], variance))
                   for s, r in zip(stamps, rows))


def _magnetometer_stream(f: rm.RosbagsFactory, veh: _Vehicle, folder: str,
                         order: int) -> tuple[str, Iterator[_Item]]:
    stamps, rows = veh.table(folder, MAG_HEADER)
    doc = read_opencv_yaml(veh.mav / folder / 'sensor.yaml')
    variance = (float(doc.get('noise_density', 0.0)) ** 2) * float(doc.get('rate_hz', 1.0))
    topic = f'{veh.prefix}/{folder}'
    frame = veh.frame(folder.removesuffix('_clean'))
    return topic, ((int(s), order, topic,
                    lambda s=s, r=r: rm.magnetic_field_msg(f, int(s), frame, r[1:4],
                                                           variance))
                   for s, r in zip(stamps, rows))


def _sensor_folders(veh: _Vehicle, kind: str) -> list[str]:
    return sorted(name for name, doc in veh.docs().items() if doc.get('sensor_type') == kind)


def _acoustic_streams(f: rm.RosbagsFactory, veh: _Vehicle, streams: list[Iterator[_Item]],
                      types: dict[str, str], order: int) -> int:
    """Add the DVL (Dvl + twist) and altimeter (Range) streams; returns the next order."""
    for folder in _sensor_folders(veh, 'dvl'):
        doc = veh.docs()[folder]
        topic = f'{veh.prefix}/{folder}'
        dvl, twist = dvl_items(f, *veh.table(folder, dvl_header()), doc, topic,
                               veh.frame(folder.removesuffix('_clean')), order)
        streams += [dvl, twist]
        types[topic] = 'marine_acoustic_msgs/msg/Dvl'
        types[f'{topic}/twist'] = 'geometry_msgs/msg/TwistWithCovarianceStamped'
        order += 2
    for folder in _sensor_folders(veh, 'sonar'):
        doc = veh.docs()[folder]
        topic = f'{veh.prefix}/{folder}'
        streams.append(sonar_items(f, veh.mav / folder, doc, topic,
                                   veh.frame(f'{folder}_acoustic'), order))
        types[topic] = 'marine_acoustic_msgs/msg/ProjectedSonarImage'
        order += 1
    for folder in _sensor_folders(veh, 'altimeter'):
        doc = veh.docs()[folder]
        topic = f'{veh.prefix}/{folder}'
        streams.append(altimeter_items(f, *veh.table(folder, ALT_HEADER), doc, topic,
                                       veh.frame(folder.removesuffix('_clean')), order))
        types[topic] = 'sensor_msgs/msg/Range'
        order += 1
    return order


def _image_msg(f: rm.RosbagsFactory, stamp: int, optical: str, path: Path, kind: str) -> Any:
    pixels = _read_png(path, kind in DEPTH_FOLDERS)
    return rm.image_msg(f, stamp, optical, pixels, ENCODING_OF_FOLDER.get(kind))


def _tf_of(f: rm.RosbagsFactory, stamp: int, world: str, base: str, r: FloatArray,
           p: FloatArray) -> Any:
    return rm.tf_msg(f, [rm.transform_msg(f, stamp, world, base, r, p)])


def _image_stream(f: rm.RosbagsFactory, present: list[tuple[int, Path]], order: int, topic: str,
                  optical: str, kind: str) -> Iterator[_Item]:
    for s, p in present:
        yield (s, order, topic,
               functools.partial(_image_msg, f, s, optical, p, kind))


def _ground_truth(f: rm.RosbagsFactory, veh: _Vehicle, order: int) -> Iterator[_Item]:
    gt_stamps, gt = veh.table(GROUND_TRUTH_FOLDER, GT_HEADER)
    gyro_folder = 'imu0_clean' if (veh.mav / 'imu0_clean' / 'data.csv').exists() else 'imu0'
    gyro_stamps, gyro = veh.table(gyro_folder, IMU_HEADER)
    by_stamp = dict(zip(gyro_stamps.tolist(), gyro[:, 1:4]))
    r_bs = veh.t_base_imu0[:3, :3]
    t_bs = veh.t_base_imu0[:3, 3]
    world, base = 'world', veh.frame('base_link')
    for stamp, row in zip(gt_stamps.tolist(), gt):
        r_ws = quaternion_wxyz_matrix(row[4:8] / np.linalg.norm(row[4:8]))
        r_wb = r_ws @ r_bs.T
        p_wb = row[1:4] - r_wb @ t_bs
        omega_b = r_bs @ by_stamp.get(stamp, np.zeros(3))
        v_wb = row[8:11] - np.cross(r_wb @ omega_b, r_wb @ t_bs)
        v_body = r_wb.T @ v_wb
        yield (stamp, order, f'{veh.prefix}/ground_truth/pose',
               functools.partial(rm.pose_stamped_msg, f, stamp, world, r_wb, p_wb))
        yield (stamp, order + 1, f'{veh.prefix}/ground_truth/odom',
               functools.partial(rm.odometry_msg, f, stamp, world, base, r_wb, p_wb, v_body,
                                 omega_b))
        if veh.ground_truth_tf != 'none':
            yield (stamp, order + 2, '/tf', functools.partial(
                _tf_of, f, stamp, world, veh.frame(veh.ground_truth_tf), r_wb, p_wb))


def _read_png(path: Path, depth: bool) -> NDArray[Any]:
    """Return a PNG's pixels (RGB uint8/uint16, or KITTI depth as float32 metres, NaN invalid)."""
    import cv2
    pixels = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if pixels is None:
        raise DatasetError(f'{path}: cannot read image')
    if depth:
        metres = pixels.astype(np.float32) / 256.0     # KITTI convention, 0 = invalid
        metres[pixels == 0] = np.nan
        return metres
    if pixels.ndim == 3:
        pixels = cv2.cvtColor(pixels, cv2.COLOR_BGRA2RGB if pixels.shape[2] == 4
                              else cv2.COLOR_BGR2RGB)
    return pixels


# image folder kinds whose topic is not their name (convert maps them back)
TOPIC_OF_FOLDER = {'snow': 'snow_mask'}
DEPTH_FOLDERS = ('depth', 'snow_depth')              # KITTI PNGs, published as metres
ENCODING_OF_FOLDER = {'bayer': 'bayer_rggb16'}       # the sensor's RAW (core/camera_sensor)


def _camera_streams(f: rm.RosbagsFactory, veh: _Vehicle, cam: str,
                    order: int) -> tuple[list[Iterator[_Item]], list[dict[str, str]]]:
    doc = read_opencv_yaml(veh.mav / cam / 'sensor.yaml')
    lines = read_data_csv(veh.mav / cam / 'data.csv').splitlines()
    entries = []
    for number, line in enumerate(lines, start=1):
        if not line.strip() or line.startswith('#'):
            continue
        cells = line.strip().split(',')
        if len(cells) != 2 or not cells[0].isdigit():
            raise DatasetError(f'{veh.mav / cam / "data.csv"}:{number}: malformed row')
        if not PLAIN_NAME.fullmatch(cells[1]):       # never read a file outside data/
            raise DatasetError(f'{veh.mav / cam / "data.csv"}:{number}: {cells[1]!r} is not a '
                               'plain file name in data/')
        entries.append((int(cells[0]), cells[1]))
    width, height = (int(v) for v in doc['resolution'])
    intrinsics = tuple(float(v) for v in doc['intrinsics'])
    lens = camera_lens(doc, veh.mav / cam / 'sensor.yaml')
    if 'underwater_intrinsics' in doc:        # behind a port: what calibrating it gives
        intrinsics = tuple(float(v) for v in doc['underwater_intrinsics'])
        lens = ('radtan', tuple(float(v) for v in doc['underwater_distortion_coefficients']))
    optical = veh.frame(f'{cam}_optical')
    base = f'{veh.prefix}/{cam}'
    streams: list[Iterator[_Item]] = [
        ((s, order, f'{base}/camera_info',
          functools.partial(rm.camera_info_msg, f, s, optical, width, height, intrinsics,
                            lens))
         for s, _ in entries)]
    topics = [{'topic': f'{base}/camera_info', 'type': 'sensor_msgs/msg/CameraInfo'}]
    sources = [(veh.mav / cam / 'data', f'{base}/image_raw', '')]
    for sibling in sorted(veh.mav.glob(f'{cam}_*')):
        kind = sibling.name[len(cam) + 1:]
        if (sibling / 'data').is_dir() and re.fullmatch(r'[a-z0-9_]+', kind):
            sources.append((sibling / 'data', f'{base}/{TOPIC_OF_FOLDER.get(kind, kind)}',
                            kind))
    for k, (folder, topic, kind) in enumerate(sources):
        present = [(s, folder / name) for s, name in entries if (folder / name).exists()]
        if not present:
            continue
        topics.append({'topic': topic, 'type': 'sensor_msgs/msg/Image'})
        streams.append(_image_stream(f, present, order + 1 + k, topic, optical, kind))
    return streams, topics


def _static_tf(f: rm.RosbagsFactory, veh: _Vehicle, stamp: int) -> list[Any]:
    mounts: list[tuple[str, bool, FloatArray]] = []
    extra: list[Any] = []
    for folder in sorted(p.name for p in veh.mav.iterdir() if (p / 'sensor.yaml').exists()):
        if folder.endswith('_clean') or folder.startswith('state_groundtruth') or \
                re.fullmatch(r'cam\d+_.+', folder):    # a camera's image streams: its frame
            continue
        doc = read_opencv_yaml(veh.mav / folder / 'sensor.yaml')
        mounts.append((veh.frame(folder), doc.get('sensor_type') == 'camera', veh.mount(folder)))
        if doc.get('sensor_type') == 'sonar':     # the frame ProjectedSonarImage is written in
            extra.append(sonar_frame_transform(f, stamp, veh.frame(folder)))
    return rm.static_transforms(f, stamp, veh.frame('base_link'), mounts) + extra


def _vehicles(root: Path) -> list[_Vehicle]:
    """Return the vehicle folders of a dataset (topics get /mav<id> when there are several)."""
    root = Path(root)
    mavs = sorted(p for p in root.glob(MAV_GLOB) if p.is_dir())
    if not mavs:
        raise DatasetError(f'{root}: no mav*/ folder (not an EuRoC dataset)')
    return [_Vehicle(m, f'/{m.name}' if len(mavs) > 1 else '') for m in mavs]


def _vehicle_streams(f: rm.RosbagsFactory, veh: _Vehicle, streams: list[Iterator[_Item]],
                     types: dict[str, str]) -> int | None:
    """Add one vehicle's streams and topic types; returns its first IMU stamp."""
    order, first_stamp = 0, None
    for folder in sorted(p.name for p in veh.mav.glob('imu*') if (p / 'data.csv').exists()):
        items, first = _imu_stream(f, veh, folder, f'{veh.prefix}/{folder}', order)
        streams.append(items)
        types[f'{veh.prefix}/{folder}'] = 'sensor_msgs/msg/Imu'
        order += 1
        if first is not None:
            first_stamp = first if first_stamp is None else min(first_stamp, first)
    for folder in sorted(p.name for p in veh.mav.glob('pressure*')
                         if (p / 'data.csv').exists()):
        topic, items = _pressure_stream(f, veh, folder, order)
        streams.append(items)
        types[topic] = 'sensor_msgs/msg/FluidPressure'
        order += 1
    for folder in _sensor_folders(veh, 'magnetometer'):
        topic, items = _magnetometer_stream(f, veh, folder, order)
        streams.append(items)
        types[topic] = 'sensor_msgs/msg/MagneticField'
        order += 1
    order = _acoustic_streams(f, veh, streams, types, order)
    if (veh.mav / GROUND_TRUTH_FOLDER / 'data.csv').exists():
        streams.append(_ground_truth(f, veh, order))
        types[f'{veh.prefix}/ground_truth/pose'] = 'geometry_msgs/msg/PoseStamped'
        types[f'{veh.prefix}/ground_truth/odom'] = 'nav_msgs/msg/Odometry'
        order += 3
    for cam in sorted(p.name for p in veh.mav.glob('cam*')
                      if re.fullmatch(r'cam\d+', p.name) and (p / 'data.csv').exists()):
        cam_streams, topics = _camera_streams(f, veh, cam, order)
        streams += cam_streams
        for t in topics:
            types[t['topic']] = t['type']
        order += 10
    return first_stamp


def _metadata(root: Path, scenario_file: Path | None) -> dict[str, str]:
    """Return the bag's ``uw_dataset`` metadata record: scenario seed and hash, version, source."""
    from uw_dataset import __version__
    meta = {}
    if scenario_file is not None and scenario_file.exists():
        import yaml
        meta['seed'] = str(yaml.safe_load(scenario_file.read_text()).get('seed', ''))
        meta['scenario_sha256'] = hashlib.sha256(scenario_file.read_bytes()).hexdigest()
    meta['uw_dataset_version'] = __version__
    meta['source'] = str(Path(root).resolve().name)
    return meta


def build_bag(root: Path, bag_path: Path, *, compression: str = 'zstd',
              select: list[str] | None = None, rename: dict[str, str] | None = None,
              overwrite: bool = False, scenario_file: Path | None = None,
              ground_truth_tf: str = GROUND_TRUTH_TF) -> dict[str, int]:
    """Write the bag of dataset folder ``root`` to ``bag_path``; returns topic counts.

    ``scenario_file``: the resolved scenario, if any (its seed and SHA-256 go into the
    bag's metadata). ``ground_truth_tf``: the frame the ground truth moves on ``/tf``
    (base.naming.GROUND_TRUTH_TF_CHOICES; ``none``: no ``/tf``).

    Raises:
        DatasetError: Missing or malformed input files.
        ConfigError: A selected or renamed topic the dataset does not have.
        OutputError: ``bag_path`` exists.
    """
    f = rm.RosbagsFactory()
    if ground_truth_tf not in GROUND_TRUTH_TF_CHOICES:
        raise ConfigError(f'--ground-truth-tf {ground_truth_tf}: expected one of '
                          f'{", ".join(GROUND_TRUTH_TF_CHOICES)}')
    vehicles = _vehicles(root)
    for veh in vehicles:
        veh.ground_truth_tf = ground_truth_tf
    streams: list[Iterator[_Item]] = []
    types: dict[str, str] = {'/tf_static': 'tf2_msgs/msg/TFMessage'}
    if ground_truth_tf != 'none':
        types['/tf'] = 'tf2_msgs/msg/TFMessage'
    firsts = [_vehicle_streams(f, veh, streams, types) for veh in vehicles]
    stamp0 = min((s for s in firsts if s is not None), default=0)
    static_msg = rm.tf_msg(f, [t for veh in vehicles for t in _static_tf(f, veh, stamp0)])
    streams.append(iter([(stamp0, -1, '/tf_static', lambda: static_msg)]))
    rename = dict(rename or {})
    check_topics(set(types), select, rename, 'the dataset')
    keep = set(select) if select else set(types)
    counts: dict[str, int] = {}
    with BagWriter(bag_path, f.typestore, compression=compression,
                   metadata=_metadata(root, scenario_file), overwrite=overwrite) as bag:
        for topic in sorted(keep):
            bag.add_topic(rename.get(topic, topic), types[topic],
                          LATCHED_QOS if topic == '/tf_static' else SENSOR_QOS)
        merged: Iterator[_Item] = heapq.merge(*streams, key=lambda item: (item[0], item[1]))
        for stamp, _, topic, make in merged:
            if topic not in keep:
                continue
            out_topic = rename.get(topic, topic)
            bag.write(out_topic, stamp, make())
            counts[out_topic] = counts.get(out_topic, 0) + 1
    return counts

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``recorder``: everything the suite publishes -> ``<out>/bag`` (MCAP) + ``<out>/euroc``.

One recorder per run, for every vehicle of the scenario: subscribes to each vehicle's
streams (relative names: ``imu0`` for one vehicle, ``mav<id>/imu0`` for each of several,
i.e. the vehicles' namespaces under the recorder's) with reliable keep-all QoS and
writes the serialised messages unchanged, under the offline bag's topic names. The
ground truth (pose, odom, accel) it writes from the vehicle's batched ``~/state`` (the
same numbers, one message per chunk instead of three per sample; the vehicle then
publishes those topics only to other subscribers). Without tf2_msgs (no PyPI wheel), or
with several vehicles, it writes /tf_static from the scenario's mounts (one message for
all vehicles) and one /tf per ground-truth pose itself, the same messages the vehicles
would publish. With ``record_clock`` it records /clock too. When a camera_info arrives,
the rendered image of the same stamp
(``<render_folder>/mav<id>/<cam>/data/<stamp>.png``, the EuRoC layout of a render
output, or ``<render_folder>/<cam>/<stamp>.png``) is added as ``/<cam>/image_raw``.

A lockstep peer of every vehicle: it acknowledges to each the step up to which
every stream of that vehicle is complete, and when the vehicles announce their
final steps it waits for every stream to reach them, acknowledges, closes the bag
(renamed into place only when complete), exports the EuRoC folder (from the messages
it kept in memory, not reading the bag back, up to ``KEEP_BYTES``), and exits once
the vehicles, which wait for that acknowledgement, have left.
"""
from __future__ import annotations

import dataclasses
import functools
import struct
import threading
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.subscription import Subscription
from std_msgs.msg import Header, UInt8MultiArray
from trajectory_msgs.msg import MultiDOFJointTrajectory

from uw_dataset.config.scenario import VehicleSpec
from uw_dataset.config.sensors import CameraConfig
from uw_dataset.core.live import StreamCompleteness, ground_truth_step
from uw_dataset.base.naming import mav_name
from uw_dataset.base.timebase import decimation, step_of_stamp
from uw_dataset.errors import ConfigError, OutputError, UwDatasetError
from uw_dataset.io.bag import messages as rm
from uw_dataset.io.bag.cdr_state import fixed_messages, pose_fields
from uw_dataset.io.bag.cdr_tf import tf_from_pose_cdr
from uw_dataset.io.bag.writer import LATCHED_QOS as BAG_LATCHED
from uw_dataset.io.bag.writer import SENSOR_QOS as BAG_SENSOR
from uw_dataset.io.bag.writer import BagWriter
from uw_dataset.io.fast_csv import load_formatter
from uw_dataset.pipeline.convert import convert     # imported now: nothing heavy at shutdown
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.nodes._common import (LATCHED_QOS, RECORD_QOS, RECORDS, STATE_TOPIC,
                                      LockstepChannel, UwNode, has_tf2_msgs, stamp_ns_of,
                                      start_lockstep, unpack_records)
from uw_dataset.nodes._follower import read_state

__all__ = ['Recorder']

_TF = 'tf2_msgs/msg/TFMessage'
# the ground truth, written from the vehicle's batched state (the same numbers)
_GROUND_TRUTH = ('ground_truth/pose', 'ground_truth/odom', 'ground_truth/accel')
# streams whose nodes send them a chunk at a time on <topic>/_records (SampleStream)
_BATCHED = ('sensor_msgs/msg/Imu', 'sensor_msgs/msg/FluidPressure')
# the EuRoC export at the end takes the messages from memory up to this much (a longer
# run's export reads the bag back): reading the demo's bag back was ~1 s of the finish
KEEP_BYTES = 512 * 1024 * 1024


def header_stamp_ns(data: bytes, msgtype: str) -> int | None:
    """Stamp of a little-endian CDR message that starts with a Header (or a TFMessage, Clock).

    Reads sec/nanosec straight from the bytes (a full deserialisation in Python
    costs more than the rest of recording a message); None if it cannot.
    """
    if len(data) < 12 or data[1] != 1:      # encapsulation CDR_LE; a Clock is 4 + 8 bytes
        return None
    offset = 4
    if msgtype == _TF:
        if struct.unpack_from('<I', data, 4)[0] == 0:
            return 0
        offset = 8
    sec, nanosec = struct.unpack_from('<iI', data, offset)
    return sec * 1_000_000_000 + nanosec


def dvl_has_fix(data: bytes) -> bool:
    """Whether a CDR marine_acoustic_msgs/Dvl has a fix (velocity_mode, after the header)."""
    if data[1] == 1:                                  # CDR_LE
        frame_len = struct.unpack_from('<I', data, 12)[0]
    else:
        frame_len = struct.unpack_from('>I', data, 12)[0]
    return data[16 + frame_len] != 0


@dataclasses.dataclass
class _Vehicle:
    """What the recorder keeps of one vehicle: its streams, completeness and handshake."""

    index: int
    spec: VehicleSpec
    prefix: str                     # '' (one vehicle) or 'mav<id>/': relative to the recorder
    streams: list[tuple[str, str, int | None]]          # (relative topic, type, step)
    # set by Recorder._start_tracking: the completeness of its bag topics, the handshake
    complete: StreamCompleteness = dataclasses.field(init=False)
    channel: LockstepChannel = dataclasses.field(init=False)
    subscriptions: list[Subscription] = dataclasses.field(default_factory=list)


def bag_topic(topic: str) -> str:
    """Return the bag's name of a topic the recorder subscribes (relative to its namespace).

    The bag names topics as the offline bag does (``/imu0``, ``/mav1/imu0``) wherever
    the run is namespaced; ``/clock``, ``/tf`` and ``/tf_static`` are global already.
    """
    return topic if topic.startswith('/') else f'/{topic}'


class Recorder(UwNode):
    """Record the live streams of every vehicle into a rosbag2 MCAP bag and an EuRoC folder."""

    PARAMETERS = ('out', 'render_folder', 'ground_truth_tf', 'vehicle_node', 'record_clock')
    SERVES_VEHICLE = False

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('recorder', overrides, **where)
        if not self.params.out:
            raise UwDatasetError('parameter out: output folder is required')
        self.out = Path(self.params.out)
        self.layout = DatasetLayout(self.out)
        for path in (self.layout.bag, self.layout.euroc):
            if path.exists():
                raise OutputError(f'{path}: exists; refusing to overwrite')
        several = len(self.scenario.vehicles) > 1
        # with several vehicles the recorder writes /tf and /tf_static itself, as the
        # offline bag has them (one /tf_static for all), whether tf2_msgs exists or not
        self.live_tf = has_tf2_msgs() and not several
        self.bag_factory = rm.RosbagsFactory()
        self.sim_hz = self.scenario.rates.sim_hz
        prefixes = [f'{mav_name(spec.id)}/' if several else '' for spec in self.scenario.vehicles]
        self.vehicles = [_Vehicle(i, spec, p, self._streams(i, spec, p))
                         for i, (spec, p) in enumerate(zip(self.scenario.vehicles, prefixes))]
        self.types = {bag_topic(t): msgtype for v in self.vehicles for t, msgtype, _ in v.streams}
        if not self.live_tf:
            self.types['/tf_static'] = _TF
            if self.params.ground_truth_tf != 'none':
                self.types['/tf'] = _TF
        self.out.mkdir(parents=True, exist_ok=True)
        self.bag = BagWriter(self.layout.bag, self.bag_factory.typestore, compression='zstd',
                             metadata={'seed': str(self.scenario.seed), 'source': 'recorder'},
                             keep_bytes=KEEP_BYTES)
        self.bag.__enter__()
        self._closed = False
        self.finished = threading.Event()     # set once the bag and EuRoC folder are written
        try:
            self._open_topics()
        except BaseException as exc:
            self.bag.__exit__(type(exc), exc, None)     # no orphaned partial bag
            self._closed = True
            raise
        for v in self.vehicles:
            self._start_tracking(v)
        start_lockstep(self, [v.channel for v in self.vehicles])
        # the export's compiled CSV formatter, loaded while the peers start (not at the end)
        threading.Thread(target=load_formatter, name='load_formatter', daemon=True).start()
        self.get_logger().info(f'recording {len(self.types)} topics of '
                               f'{len(self.vehicles)} vehicle(s) into {self.layout.bag}')

    def _start_tracking(self, v: _Vehicle) -> None:
        """Track a vehicle's completeness (a DVL's twist is sparse: a sample only with a fix)."""
        twists = {f'{t}/twist' for t, msgtype, _ in v.streams
                  if msgtype == 'marine_acoustic_msgs/msg/Dvl'}
        v.complete = StreamCompleteness({bag_topic(t): step for t, _, step in v.streams
                                         if t not in twists},
                                        sparse=tuple(bag_topic(t) for t in sorted(twists)))
        name = self.params.vehicle_node
        if v.prefix and name.startswith('/'):
            raise ConfigError(f'parameter vehicle_node: {name} is fully qualified; with several '
                              f'vehicles it names the node relative to each one\'s namespace')
        v.channel = LockstepChannel(
            self, f'{v.prefix}{name}', v.complete.complete_until,
            ready=functools.partial(self._publishers_up, v), on_final=self._on_final)

    def _streams(self, index: int, spec: VehicleSpec, p: str
                 ) -> list[tuple[str, str, int | None]]:
        """(topic, type, sim steps between samples; None = latched once) of a vehicle's streams.

        Topics relative to the recorder's namespace; the global /tf, /tf_static (where
        tf2_msgs is live, one vehicle) and /clock (``record_clock``) go with vehicle 0.
        """
        sim_hz = self.sim_hz
        sensors = spec.sensors
        gt = ground_truth_step(self.scenario, index)
        streams: list[tuple[str, str, int | None]] = [
            (f'{p}ground_truth/pose', 'geometry_msgs/msg/PoseStamped', gt),
            (f'{p}ground_truth/odom', 'nav_msgs/msg/Odometry', gt),
            (f'{p}ground_truth/accel', 'geometry_msgs/msg/AccelStamped', gt)]
        if index == 0 and self.live_tf:
            if self.params.ground_truth_tf != 'none':
                streams.append(('/tf', _TF, gt))
            streams.append(('/tf_static', _TF, None))
        if index == 0 and self.params.record_clock:
            streams.append(('/clock', 'rosgraph_msgs/msg/Clock', gt))
        if sensors.imus:
            imu = decimation(sim_hz, sensors.imus[0].rate_hz)
            for cfg in sensors.imus:
                streams += [(f'{p}{cfg.name}', 'sensor_msgs/msg/Imu', imu),
                            (f'{p}{cfg.name}_clean', 'sensor_msgs/msg/Imu', imu)]
        if sensors.pressures:
            step = decimation(sim_hz, sensors.pressures[0].rate_hz)
            for k, _ in enumerate(sensors.pressures):
                base = f'{p}pressure{k if k else ""}'
                streams += [(base, 'sensor_msgs/msg/FluidPressure', step),
                            (f'{base}_clean', 'sensor_msgs/msg/FluidPressure', step)]
        streams += self._navigation_streams(spec, p)
        if sensors.cameras:
            step = decimation(sim_hz, sensors.cameras[0].rate_hz)
            for cam in sensors.cameras:
                streams += [(f'{p}{cam.name}/camera_info', 'sensor_msgs/msg/CameraInfo', step),
                            (f'{p}{cam.name}/pose', 'geometry_msgs/msg/PoseStamped', step)]
        return streams

    def _navigation_streams(self, spec: VehicleSpec, p: str
                            ) -> list[tuple[str, str, int | None]]:
        """Magnetometer, DVL (+ twist, sparse), altimeter and sonar streams."""
        sensors, sim_hz = spec.sensors, self.sim_hz
        streams: list[tuple[str, str, int | None]] = []
        for group, msgtype, clean in (
                (sensors.magnetometers, 'sensor_msgs/msg/MagneticField', True),
                (sensors.dvls, 'marine_acoustic_msgs/msg/Dvl', True),
                (sensors.altimeters, 'sensor_msgs/msg/Range', True),
                (sensors.sonars, 'marine_acoustic_msgs/msg/ProjectedSonarImage', False)):
            for cfg in group:
                step = decimation(sim_hz, cfg.rate_hz)
                for suffix in ('', '_clean') if clean else ('',):
                    topic = f'{p}{cfg.name}{suffix}'
                    streams.append((topic, msgtype, step))
                    if msgtype.endswith('/Dvl'):
                        streams.append((f'{topic}/twist',
                                        'geometry_msgs/msg/TwistWithCovarianceStamped', step))
        return streams

    def _open_topics(self) -> None:
        for v in self.vehicles:
            for cam in v.spec.sensors.cameras:
                self.bag.add_topic(bag_topic(f'{v.prefix}{cam.name}/image_raw'),
                                   'sensor_msgs/msg/Image', BAG_SENSOR)
            for topic, msgtype, _ in v.streams:
                latched = topic == '/tf_static'
                self.bag.add_topic(bag_topic(topic), msgtype,
                                   BAG_LATCHED if latched else BAG_SENSOR)
                if topic[len(v.prefix):] in _GROUND_TRUTH:
                    continue                # from the state (below)
                if msgtype in _BATCHED:     # the node's batches (nodes._common.SampleStream)
                    v.subscriptions.append(self.create_subscription(
                        UInt8MultiArray, f'{topic}/{RECORDS}',
                        functools.partial(self._on_records, v, bag_topic(topic)),
                        RECORD_QOS, raw=True))
                    continue
                # raw: the bytes go to the bag as they came; the type is the stream's name
                # for the bag, its rclpy class looked up once
                v.subscriptions.append(self.create_subscription(
                    self.factory.cls(msgtype), topic,
                    functools.partial(self._on_message, v, bag_topic(topic)),
                    LATCHED_QOS if latched else RECORD_QOS, raw=True))
            v.subscriptions.append(self.create_subscription(
                MultiDOFJointTrajectory, f'{v.prefix}{self.params.vehicle_node}/{STATE_TOPIC}',
                functools.partial(self._on_state, v), self.sensor_qos, raw=True))
        if not self.live_tf:
            f = self.bag_factory
            self.bag.add_topic('/tf_static', _TF, BAG_LATCHED)
            if '/tf' in self.types:
                self.bag.add_topic('/tf', _TF, BAG_SENSOR)
            self.bag.write('/tf_static', self.start_ns, rm.tf_msg(f, [
                t for v in self.vehicles for t in self.static_transforms(f, v.spec)]))
        self.cameras = {bag_topic(f'{v.prefix}{c.name}/camera_info'): (v, c)
                        for v in self.vehicles for c in v.spec.sensors.cameras}

    def _message_stamp(self, topic: str, data: bytes) -> int:
        stamp = header_stamp_ns(data, self.types[topic])
        if stamp is not None:
            return stamp
        msg: Any = self.bag_factory.typestore.deserialize_cdr(data, self.types[topic])
        if self.types[topic] == _TF:
            return stamp_ns_of(msg.transforms[0].header.stamp) if msg.transforms else 0
        return stamp_ns_of(msg.clock if topic == '/clock' else msg.header.stamp)

    def _on_message(self, v: _Vehicle, topic: str, data: bytes) -> None:
        if self._closed:
            return
        stamp = self._message_stamp(topic, data)
        self.bag.write_raw(topic, stamp, data)
        camera = self.cameras.get(topic)
        if camera is not None and self.params.render_folder:
            self._add_image(*camera, stamp)
        step = step_of_stamp(stamp - self.start_ns, self.sim_hz)
        if self.types[topic] == 'marine_acoustic_msgs/msg/Dvl' and dvl_has_fix(data):
            v.complete.expect(f'{topic}/twist', step)
        v.complete.received(topic, step)
        v.channel.progress()

    def _on_records(self, v: _Vehicle, topic: str, data: bytes) -> None:
        """Write a chunk of a stream's messages (one callback for the chunk)."""
        if self._closed:
            return
        messages = [(topic, self._message_stamp(topic, raw), raw) for raw in unpack_records(data)]
        self.bag.write_many(messages)
        last = max((stamp for _, stamp, _ in messages), default=-1)
        if last >= 0:
            v.complete.received(topic, step_of_stamp(last - self.start_ns, self.sim_hz))
            v.channel.progress()

    def _on_state(self, v: _Vehicle, data: bytes) -> None:
        """Write the ground truth of a chunk (pose, odom, accel; /tf) as the vehicle sends it.

        The vehicle's batched state holds the same numbers as its ground-truth topics
        (which it publishes only to other subscribers): one callback per chunk here
        instead of three per sample.
        """
        if self._closed:
            return
        stamps, rows = read_state(data)
        if not stamps.size:
            return
        stamps = stamps + self.start_ns
        world, base = 'world', self.frame('base_link', v.spec)
        pose = pose_fields(rows)
        zeros = np.zeros((stamps.size, 36))
        topics = [bag_topic(f'{v.prefix}{t}') for t in _GROUND_TRUTH]
        tf = '/tf' in self.types and not self.live_tf
        stamp_list = stamps.tolist()
        for topic, raws in zip(topics, (
                fixed_messages(stamps, (world,), pose),
                fixed_messages(stamps, (world, base),
                               np.concatenate([pose, zeros, rows[:, 7:13], zeros], axis=1)),
                fixed_messages(stamps, (base,), rows[:, 13:19]))):
            messages = [(topic, stamp, raw) for stamp, raw in zip(stamp_list, raws)]
            if tf and topic == topics[0]:        # each pose's /tf after it, as written live
                messages = [m for message in messages for m in (message, self._tf_of(v, *message))]
            self.bag.write_many(messages)
            v.complete.received(topic, step_of_stamp(int(stamps[-1]) - self.start_ns,
                                                     self.sim_hz))
        v.channel.progress()

    def _tf_of(self, v: _Vehicle, topic: str, stamp: int, data: bytes) -> tuple[str, int, bytes]:
        """/tf world -> the ground-truth frame from a pose message (what the vehicle sends)."""
        child = self.frame(self.params.ground_truth_tf, v.spec)
        raw = tf_from_pose_cdr(data, child)
        if raw is not None:                      # the same bytes as built below
            return '/tf', stamp, raw
        f = self.bag_factory
        pose: Any = f.typestore.deserialize_cdr(data, 'geometry_msgs/msg/PoseStamped')
        position = pose.pose.position
        transform = f.make('geometry_msgs/msg/TransformStamped', header=pose.header,
                           child_frame_id=child,
                           transform=f.make('geometry_msgs/msg/Transform',
                                            translation=f.make('geometry_msgs/msg/Vector3',
                                                               x=position.x, y=position.y,
                                                               z=position.z),
                                            rotation=pose.pose.orientation))
        return '/tf', stamp_ns_of(pose.header.stamp), f.serialize(rm.tf_msg(f, [transform]))

    def _publishers_up(self, v: _Vehicle) -> bool:
        """Whether every stream of a vehicle has its publisher (its vehicle may then start).

        A sample published before the recorder is matched would be lost, and a
        stream missing its first sample holds the lockstep back for good.
        """
        return all(s.get_publisher_count() for s in v.subscriptions)

    def on_end(self, vehicle: str, msg: Header) -> None:
        """Acknowledge a vehicle's final step once its streams are complete up to it."""
        for v in self.vehicles:
            if v.channel.vehicle == vehicle:
                v.channel.end(msg)

    def _on_final(self) -> None:
        """Once every vehicle's streams reached their final step: finish the files.

        The recorder stays until the vehicles have left, so that its final
        acknowledgements are delivered before its process ends.
        """
        if all(v.channel.final_acked for v in self.vehicles):
            self.close()

    def _keep_incomplete(self) -> None:
        """Finish what was recorded under a name that says so; no EuRoC export."""
        try:
            path = self.layout.incomplete_bag()
            self.bag.retarget(path)
            self.bag.__exit__(None, None, None)
            missing = [t for v in self.vehicles if not v.channel.final_acked
                       for t in (v.complete.missing(v.channel.final_step)
                                 if v.channel.final_step is not None
                                 else [f'{v.channel.vehicle} (had not ended)'])]
            self.get_logger().error(f'stopped before the end: the recorded part is {path} '
                                    f'(not exported); incomplete: {", ".join(missing[:8])}'
                                    + (' ...' if len(missing) > 8 else ''))
        finally:
            self.finished.set()

    def on_vehicle_gone(self) -> None:
        """Leave with the vehicles; if one left before its end was complete, name what misses."""
        if not self._closed:
            missing: list[str] = []
            for v in self.vehicles:
                final = v.channel.final_step
                missing += v.complete.missing(final) if final is not None else [
                    f'{v.channel.vehicle} (no end announced)']
            self.get_logger().error('a vehicle left before every stream was complete: '
                                    + ', '.join(missing))
            self.exit_code = 1
        super().on_vehicle_gone()

    def _add_image(self, v: _Vehicle, cam: CameraConfig, stamp: int) -> None:
        import cv2
        root = Path(self.params.render_folder)
        for path in (DatasetLayout(root).mav(v.spec.id) / cam.name / 'data' / f'{stamp}.png',
                     root / cam.name / f'{stamp}.png'):
            if path.exists():
                bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
                if bgr is None:
                    self.get_logger().warning(f'{path}: cannot read image')
                    return
                msg = rm.image_msg(self.bag_factory, stamp,
                                   self.frame(f'{cam.name}_optical', v.spec),
                                   cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
                self.bag.write(bag_topic(f'{v.prefix}{cam.name}/image_raw'), stamp, msg)
                return

    def close(self, failed: BaseException | None = None) -> None:
        """Finish the bag and export the EuRoC folder (once; at the end or at shutdown).

        Stopped before every vehicle's end (Ctrl-C, ``live`` stopping a failed run) the
        bag keeps what was recorded as ``OUT/bag.incomplete`` and nothing is exported.
        After a callback failed (``failed``) the partial bag is dropped, as the bag
        writer drops any bag whose writing failed.
        """
        if self._closed:
            return
        self._closed = True
        if failed is not None:
            self.bag.__exit__(type(failed), failed, None)
            self.finished.set()
            return
        if not all(v.channel.final_acked for v in self.vehicles):
            self._keep_incomplete()
            return
        try:
            self.bag.__exit__(None, None, None)
            convert(self.layout.bag, self.layout.euroc, to='euroc', kept=self.bag.kept)
            self.get_logger().info(f'wrote {self.layout.bag} and {self.layout.euroc}')
        finally:
            self.finished.set()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``recorder``: everything the suite publishes -> ``<out>/bag`` (MCAP) + ``<out>/euroc``.

Subscribes to every stream of the scenario's vehicle with reliable keep-all QoS
(/tf_static transient_local) and writes the serialised messages unchanged.
Without tf2_msgs (no PyPI wheel) it writes /tf_static from the scenario's
mounts and one /tf per ground-truth pose itself, the same messages the vehicle
would publish. When a camera_info arrives, the rendered image of the same stamp
(``<render_folder>/mav<id>/<cam>/data/<stamp>.png``, the EuRoC layout of a render
output, or ``<render_folder>/<cam>/<stamp>.png``) is added as ``/<cam>/image_raw``.

A lockstep peer of the vehicle: it acknowledges the step up to which every stream
it records is complete, and when the vehicle announces the final step it waits
for every stream to reach it, acknowledges, closes the bag (renamed into place
only when complete), exports the EuRoC folder, and exits once the vehicle,
which waits for that acknowledgement, has left.
"""
from __future__ import annotations

import functools
import struct
import threading
from pathlib import Path
from typing import Any

from uw_dataset.core.live import StreamCompleteness, ground_truth_step
from uw_dataset.base.timebase import decimation, step_of_stamp
from uw_dataset.errors import OutputError, UwDatasetError
from uw_dataset.io.bag import messages as rm
from uw_dataset.io.bag.writer import LATCHED_QOS as BAG_LATCHED
from uw_dataset.io.bag.writer import SENSOR_QOS as BAG_SENSOR
from uw_dataset.io.bag.writer import BagWriter
from uw_dataset.pipeline.convert import convert     # imported now: nothing heavy at shutdown
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.nodes._common import (LATCHED_QOS, RECORD_QOS, LockstepPeer, UwNode,
                                      has_tf2_msgs, run_node, stamp_ns_of)

__all__ = ['Recorder', 'main']

_TF = 'tf2_msgs/msg/TFMessage'


def header_stamp_ns(data: bytes, msgtype: str) -> int | None:
    """Stamp of a little-endian CDR message whose first field is a Header (or TFMessage).

    Reads sec/nanosec straight from the bytes (a full deserialisation in Python
    costs more than the rest of recording a message); None if it cannot.
    """
    if len(data) < 16 or data[1] != 1:      # encapsulation CDR_LE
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


class Recorder(LockstepPeer, UwNode):
    """Record the live streams into a rosbag2 MCAP bag and an EuRoC folder."""

    PARAMETERS = ('out', 'render_folder', 'ground_truth_tf')

    def __init__(self, overrides: dict | None = None) -> None:
        super().__init__('recorder', overrides)
        if not self.params.out:
            raise UwDatasetError('parameter out: output folder is required')
        self.out = Path(self.params.out)
        self.layout = DatasetLayout(self.out)
        for path in (self.layout.bag, self.layout.euroc):
            if path.exists():
                raise OutputError(f'{path}: exists; refusing to overwrite')
        self.live_tf = has_tf2_msgs()
        self.bag_factory = rm.RosbagsFactory()
        streams = self._streams()
        self.types = {topic: msgtype for topic, msgtype, _ in streams}
        self.out.mkdir(parents=True, exist_ok=True)
        self.bag = BagWriter(self.layout.bag, self.bag_factory.typestore, compression='zstd',
                             metadata={'seed': str(self.scenario.seed), 'source': 'recorder'})
        self.bag.__enter__()
        self._closed = False
        self.finished = threading.Event()     # set once the bag and EuRoC folder are written
        try:
            self._open_topics(streams)
        except BaseException as exc:
            self.bag.__exit__(type(exc), exc, None)     # no orphaned partial bag
            self._closed = True
            raise
        # a DVL's twist topic has samples only where its Dvl message has a fix
        self.twist_of = {t: f'{t}/twist' for t, msgtype, _ in streams
                         if msgtype == 'marine_acoustic_msgs/msg/Dvl'}
        self.complete = StreamCompleteness({t: step for t, _, step in streams
                                            if (self.live_tf or t not in ('/tf', '/tf_static'))
                                            and t not in self.twist_of.values()},
                                           sparse=tuple(self.twist_of.values()))
        self.sim_hz = self.scenario.rates.sim_hz
        self.init_lockstep()
        self.get_logger().info(f'recording {len(streams)} topics into {self.layout.bag}')

    def _streams(self) -> list[tuple[str, str, int | None]]:
        """(topic, type, sim steps between samples; None = latched once) of every stream."""
        p, sim_hz = self.prefix, self.scenario.rates.sim_hz
        sensors = self.spec.sensors
        gt = ground_truth_step(self.scenario, self.params.vehicle)
        streams = [(f'{p}/ground_truth/pose', 'geometry_msgs/msg/PoseStamped', gt),
                   (f'{p}/ground_truth/odom', 'nav_msgs/msg/Odometry', gt),
                   (f'{p}/ground_truth/accel', 'geometry_msgs/msg/AccelStamped', gt),
                   ('/tf_static', _TF, None)]
        if self.params.ground_truth_tf != 'none':
            streams.insert(3, ('/tf', _TF, gt))
        if sensors.imus:
            imu = decimation(sim_hz, sensors.imus[0].rate_hz)
            for cfg in sensors.imus:
                streams += [(f'{p}/{cfg.name}', 'sensor_msgs/msg/Imu', imu),
                            (f'{p}/{cfg.name}_clean', 'sensor_msgs/msg/Imu', imu)]
        if sensors.pressures:
            step = decimation(sim_hz, sensors.pressures[0].rate_hz)
            for k, _ in enumerate(sensors.pressures):
                base = f'{p}/pressure{k if k else ""}'
                streams += [(base, 'sensor_msgs/msg/FluidPressure', step),
                            (f'{base}_clean', 'sensor_msgs/msg/FluidPressure', step)]
        streams += self._navigation_streams()
        self.cameras = {f'{p}/{c.name}/camera_info': c for c in sensors.cameras}
        if sensors.cameras:
            step = decimation(sim_hz, sensors.cameras[0].rate_hz)
            for cam in sensors.cameras:
                streams += [(f'{p}/{cam.name}/camera_info', 'sensor_msgs/msg/CameraInfo', step),
                            (f'{p}/{cam.name}/pose', 'geometry_msgs/msg/PoseStamped', step)]
        return streams

    def _navigation_streams(self) -> list[tuple[str, str, int | None]]:
        """Magnetometer, DVL (+ twist, sparse), altimeter and sonar streams."""
        sensors, sim_hz = self.spec.sensors, self.scenario.rates.sim_hz
        streams: list[tuple[str, str, int | None]] = []
        for group, msgtype, clean in (
                (sensors.magnetometers, 'sensor_msgs/msg/MagneticField', True),
                (sensors.dvls, 'marine_acoustic_msgs/msg/Dvl', True),
                (sensors.altimeters, 'sensor_msgs/msg/Range', True),
                (sensors.sonars, 'marine_acoustic_msgs/msg/ProjectedSonarImage', False)):
            for cfg in group:
                step = decimation(sim_hz, cfg.rate_hz)
                for suffix in ('', '_clean') if clean else ('',):
                    topic = f'{self.prefix}/{cfg.name}{suffix}'
                    streams.append((topic, msgtype, step))
                    if msgtype.endswith('/Dvl'):
                        streams.append((f'{topic}/twist',
                                        'geometry_msgs/msg/TwistWithCovarianceStamped', step))
        return streams

    def _open_topics(self, streams: list) -> None:
        self._recorded_subs: list = []
        for cam in self.spec.sensors.cameras:
            self.bag.add_topic(f'{self.prefix}/{cam.name}/image_raw', 'sensor_msgs/msg/Image',
                               BAG_SENSOR)
        for topic, msgtype, _ in streams:
            latched = topic == '/tf_static'
            self.bag.add_topic(topic, msgtype, BAG_LATCHED if latched else BAG_SENSOR)
            if topic in ('/tf', '/tf_static') and not self.live_tf:
                continue
            self._recorded_subs.append(self.create_subscription(
                self.factory.cls(msgtype), topic, functools.partial(self._on_message, topic),
                LATCHED_QOS if latched else RECORD_QOS, raw=True))
        if not self.live_tf:
            f = self.bag_factory
            self.bag.write('/tf_static', self.start_ns, rm.tf_msg(f, self.static_transforms(f)))

    def _stamp(self, topic: str, data: bytes) -> int:
        stamp = header_stamp_ns(data, self.types[topic])
        if stamp is not None:
            return stamp
        msg: Any = self.bag_factory.typestore.deserialize_cdr(data, self.types[topic])
        if self.types[topic] == _TF:
            return stamp_ns_of(msg.transforms[0].header.stamp) if msg.transforms else 0
        return stamp_ns_of(msg.header.stamp)

    def _on_message(self, topic: str, data: bytes) -> None:
        if self._closed:
            return
        stamp = self._stamp(topic, data)
        self.bag.write_raw(topic, stamp, data)
        if topic.endswith('/ground_truth/pose') and not self.live_tf and \
                self.params.ground_truth_tf != 'none':
            self._write_tf(data)
        cam = self.cameras.get(topic)
        if cam is not None and self.params.render_folder:
            self._add_image(cam, stamp)
        step = step_of_stamp(stamp - self.start_ns, self.sim_hz)
        twist = self.twist_of.get(topic)
        if twist is not None and dvl_has_fix(data):
            self.complete.expect(twist, step)
        self.complete.received(topic, step)
        self.progress()

    def _write_tf(self, data: bytes) -> None:
        """/tf world -> the ground-truth frame from a pose (what the vehicle would send)."""
        f = self.bag_factory
        pose: Any = f.typestore.deserialize_cdr(data, 'geometry_msgs/msg/PoseStamped')
        position = pose.pose.position
        transform = f.make('geometry_msgs/msg/TransformStamped', header=pose.header,
                           child_frame_id=self.frame(self.params.ground_truth_tf),
                           transform=f.make('geometry_msgs/msg/Transform',
                                            translation=f.make('geometry_msgs/msg/Vector3',
                                                               x=position.x, y=position.y,
                                                               z=position.z),
                                            rotation=pose.pose.orientation))
        self.bag.write('/tf', stamp_ns_of(pose.header.stamp), rm.tf_msg(f, [transform]))

    def ready_to_start(self) -> bool:
        """Let the vehicle start only once every recorded stream has its publisher.

        A sample published before the recorder is matched would be lost, and a
        stream missing its first sample holds the lockstep back for good.
        """
        waiting = [s.topic_name for s in self._recorded_subs if not s.get_publisher_count()]
        return not waiting

    def handled_until(self) -> int:
        """Return the last sim step up to which every recorded stream is complete."""
        return self.complete.complete_until()

    def on_final(self) -> None:
        """Every stream reached the final step: finish the files (leave with the vehicle).

        The recorder stays until the vehicle has left, so that its final
        acknowledgement is delivered before its process ends.
        """
        self.close()

    def on_vehicle_gone(self) -> None:
        """Leave with the vehicle; if it left before the end was complete, say what is missing."""
        if not self._closed:
            final = self.final_step if self.final_step is not None else -1
            missing = self.complete.missing(final) if final >= 0 else ['(no end announced)']
            self.get_logger().error('the vehicle left before every stream was complete: '
                                    + ', '.join(missing))
            self.exit_code = 1
        super().on_vehicle_gone()

    def _add_image(self, cam, stamp: int) -> None:
        import cv2
        root = Path(self.params.render_folder)
        for path in (DatasetLayout(root).mav(self.spec.id) / cam.name / 'data' / f'{stamp}.png',
                     root / cam.name / f'{stamp}.png'):
            if path.exists():
                bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
                if bgr is None:
                    self.get_logger().warning(f'{path}: cannot read image')
                    return
                msg = rm.image_msg(self.bag_factory, stamp, self.frame(f'{cam.name}_optical'),
                                   cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
                self.bag.write(f'{self.prefix}/{cam.name}/image_raw', stamp, msg)
                return

    def close(self) -> None:
        """Finish the bag and export the EuRoC folder (once; at the end or at shutdown)."""
        if self._closed:
            return
        self._closed = True
        try:
            self.bag.__exit__(None, None, None)
            convert(self.layout.bag, self.layout.euroc, to='euroc')
            self.get_logger().info(f'wrote {self.layout.bag} and {self.layout.euroc}')
        finally:
            self.finished.set()


def main() -> None:
    """Entry point."""
    run_node(Recorder)


if __name__ == '__main__':
    main()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``recorder``: everything the suite publishes -> ``<out>/bag`` (MCAP) + ``<out>/euroc``.

Subscribes to every stream of the scenario's vehicle with reliable keep-all QoS
(/tf_static transient_local) and writes the serialised messages unchanged.
When a camera_info arrives, the rendered image of the same stamp (looked up as
``<render_folder>/mav<id>/<cam>/data/<stamp>.png``, the EuRoC layout of a render
output, or ``<render_folder>/<cam>/<stamp>.png``) is added as
``/<cam>/image_raw``. On shutdown the bag is closed (renamed into place only
when complete) and exported as an EuRoC folder.
"""
from __future__ import annotations

from pathlib import Path

from uw_dataset.errors import UwDatasetError
from uw_dataset.io import ros_messages as rm
from uw_dataset.io.bag_writer import LATCHED_QOS as BAG_LATCHED
from uw_dataset.io.bag_writer import SENSOR_QOS as BAG_SENSOR
from uw_dataset.io.bag_writer import BagWriter
from uw_dataset.nodes._common import (LATCHED_QOS, RECORD_QOS, LockstepPeer, UwNode, run_node,
                                      stamp_ns_of)

__all__ = ['Recorder', 'main']


class Recorder(LockstepPeer, UwNode):
    """Record the live streams into a rosbag2 MCAP bag and an EuRoC folder."""

    def __init__(self, overrides: dict | None = None) -> None:
        super().__init__('recorder', overrides)
        if not self.params.out:
            raise UwDatasetError('parameter out: output folder is required')
        self.out = Path(self.params.out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.bag_factory = rm.RosbagsFactory()
        self.bag = BagWriter(self.out / 'bag', self.bag_factory.typestore, compression='zstd',
                             metadata={'seed': str(self.scenario.seed), 'source': 'recorder'})
        self.bag.__enter__()
        self._closed = False
        p = self.prefix
        sensors = self.spec.sensors
        topics = [(f'{p}/ground_truth/pose', 'geometry_msgs/msg/PoseStamped'),
                  (f'{p}/ground_truth/odom', 'nav_msgs/msg/Odometry'),
                  (f'{p}/ground_truth/accel', 'geometry_msgs/msg/AccelStamped'),
                  ('/tf', 'tf2_msgs/msg/TFMessage'), ('/tf_static', 'tf2_msgs/msg/TFMessage')]
        for imu in sensors.imus:
            topics += [(f'{p}/{imu.name}', 'sensor_msgs/msg/Imu'),
                       (f'{p}/{imu.name}_clean', 'sensor_msgs/msg/Imu')]
        for k, _ in enumerate(sensors.pressures):
            base = f'{p}/pressure{k if k else ""}'
            topics += [(base, 'sensor_msgs/msg/FluidPressure'),
                       (f'{base}_clean', 'sensor_msgs/msg/FluidPressure')]
        self.cameras = {f'{p}/{c.name}/camera_info': c for c in sensors.cameras}
        for cam in sensors.cameras:
            topics += [(f'{p}/{cam.name}/camera_info', 'sensor_msgs/msg/CameraInfo'),
                       (f'{p}/{cam.name}/pose', 'geometry_msgs/msg/PoseStamped')]
            self.bag.add_topic(f'{p}/{cam.name}/image_raw', 'sensor_msgs/msg/Image', BAG_SENSOR)
        self.types = dict(topics)
        for topic, msgtype in topics:
            latched = topic == '/tf_static'
            self.bag.add_topic(topic, msgtype, BAG_LATCHED if latched else BAG_SENSOR)
            self.create_subscription(self.factory.cls(msgtype), topic,
                                     lambda data, t=topic: self._on_message(t, data),
                                     LATCHED_QOS if latched else RECORD_QOS, raw=True)
        # a lockstep peer of the vehicle too: it acknowledges the odometry it has written
        self.odom_topic = f'{p}/ground_truth/odom'
        self.init_lockstep()
        self.get_logger().info(f'recording {len(topics)} topics into {self.out / "bag"}')

    def _stamp(self, topic: str, data: bytes) -> int:
        msg = self.bag_factory.typestore.deserialize_cdr(data, self.types[topic])
        if self.types[topic] == 'tf2_msgs/msg/TFMessage':
            return stamp_ns_of(msg.transforms[0].header.stamp) if msg.transforms else 0
        return stamp_ns_of(msg.header.stamp)

    def _on_message(self, topic: str, data: bytes) -> None:
        stamp = self._stamp(topic, data)
        self.bag.write_raw(topic, stamp, data)
        if topic == self.odom_topic:
            self.data_started()
            self.ack(stamp)
        cam = self.cameras.get(topic)
        if cam is not None and self.params.render_folder:
            self._add_image(cam, stamp)

    def _add_image(self, cam, stamp: int) -> None:
        import cv2
        root = Path(self.params.render_folder)
        for path in (root / f'mav{self.spec.id}' / cam.name / 'data' / f'{stamp}.png',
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
        """Finish the bag and export the EuRoC folder (called once at shutdown)."""
        if self._closed:
            return
        self._closed = True
        self.bag.__exit__(None, None, None)
        from uw_dataset.io.convert import bag_to_euroc
        bag_to_euroc(self.out / 'bag', self.out / 'euroc')


def main() -> None:
    """Entry point."""
    run_node(Recorder)

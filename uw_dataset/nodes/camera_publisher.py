# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``camera_publisher``: /<cam>/camera_info and /<cam>/pose (optical frame) at camera rate.

The pose stamps are the render instants: the recorder merges rendered images
with the same stamp into the bag. All cameras share the first camera's rate.
"""
from __future__ import annotations

from uw_dataset.core.sensors import sensor_motion
from uw_dataset.io.bag import messages as rm
from uw_dataset.nodes._common import run_node
from uw_dataset.core.port import published_model
from uw_dataset.nodes._follower import StateFollower

__all__ = ['CameraPublisher', 'main']


class CameraPublisher(StateFollower):
    """Publish camera_info and the ground-truth optical-frame pose of every camera."""

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('camera_publisher', overrides, **where)
        f = self.factory
        self._cams = [(cfg,
                       self.create_publisher(f.cls('sensor_msgs/msg/CameraInfo'),
                                             f'{cfg.name}/camera_info',
                                             self.sensor_qos),
                       self.create_publisher(f.cls('geometry_msgs/msg/PoseStamped'),
                                             f'{cfg.name}/pose', self.sensor_qos))
                      for cfg in self.spec.sensors.cameras]
        self._models = {cfg.name: published_model(cfg) for cfg in self.spec.sensors.cameras}

    def rate_hz(self) -> float:
        """Return the first camera's rate (the scenario camera rate when there is none)."""
        cams = self.spec.sensors.cameras
        return cams[0].rate_hz if cams else self.scenario.rates.camera_hz

    def on_states(self, stamps_ns, kin) -> None:
        """Publish camera_info and pose of every camera for a batch of frames."""
        f = self.factory
        models = self._models
        for cfg, pub_info, pub_pose in self._cams:
            motion = sensor_motion(kin, cfg.mount)
            optical = self.frame(f'{cfg.name}_optical')
            width, height = cfg.resolution
            for k, stamp in enumerate(self.out_stamps(stamps_ns)):
                pub_info.publish(rm.camera_info_msg(f, stamp, optical, width, height,
                                                    *models[cfg.name]))
                pub_pose.publish(rm.pose_stamped_msg(f, stamp, 'world',
                                                     motion.rotation[k], motion.position_m[k]))


def main() -> None:
    """Entry point."""
    run_node(CameraPublisher)


if __name__ == '__main__':
    main()

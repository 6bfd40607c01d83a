# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``camera_publisher``: /<cam>/camera_info and /<cam>/pose (optical frame) at camera rate.

The pose stamps are the render instants: the recorder merges rendered images
with the same stamp into the bag. All cameras share the first camera's rate.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.publisher import Publisher
from sensor_msgs.msg import CameraInfo

from uw_dataset.config.sensors import CameraConfig
from uw_dataset.core.sensors import BodyKinematics, sensor_motion
from uw_dataset.io.bag import messages as rm
from uw_dataset.core.port import published_model
from uw_dataset.nodes._follower import StateFollower

__all__ = ['CameraPublisher']


class CameraPublisher(StateFollower):
    """Publish camera_info and the ground-truth optical-frame pose of every camera."""

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('camera_publisher', overrides, **where)
        # (camera, camera_info publisher, pose publisher) per camera
        self._cams: list[tuple[CameraConfig, Publisher, Publisher]] = [
            (cfg, self.create_publisher(CameraInfo, f'{cfg.name}/camera_info', self.sensor_qos),
             self.create_publisher(PoseStamped, f'{cfg.name}/pose', self.sensor_qos))
            for cfg in self.spec.sensors.cameras]
        self._models = {cfg.name: published_model(cfg) for cfg in self.spec.sensors.cameras}

    def rate_hz(self) -> float:
        """Return the first camera's rate (the scenario camera rate when there is none)."""
        cams = self.spec.sensors.cameras
        return cams[0].rate_hz if cams else self.scenario.rates.camera_hz

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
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

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``sonar_simulator``: the forward-looking sonars of the vehicle, cast against OUT/scene.

Per sonar ``/<sonar>`` as marine_acoustic_msgs/ProjectedSonarImage (frame
``<sonar>_acoustic``, z forward, x up, on /tf_static): the ping of core.sonar with
the noise of ping k seeded by (seed, vehicle, sonar, k), as ``uw-dataset sonar``
writes it, so the live ping is the offline PNG value for value. The scene is
``<out>/scene/scene.ply`` (ROS parameter ``out``).
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from marine_acoustic_msgs.msg import ProjectedSonarImage
from rclpy.publisher import Publisher

from uw_dataset.config.nav_sensors import SonarConfig
from uw_dataset.core.sensors import BodyKinematics, sensor_motion
from uw_dataset.core.sonar import sonar_image, sonar_rays
from uw_dataset.io.bag.acoustic import sonar_geometry, sonar_msg
from uw_dataset.nodes._follower import StateFollower, common_rate_hz
from uw_dataset.nodes.dvl_simulator import open_scene
from uw_dataset.pipeline.sonar import ping_rng, polar_png, sonar_fields

__all__ = ['SonarSimulator']


class _Sonar(NamedTuple):
    """A sonar: its config and sensor.yaml, beam geometry, rays, face strengths, publisher."""

    cfg: SonarConfig
    doc: dict[str, Any]
    geometry: tuple[list[Any], np.ndarray]       # io.bag.acoustic.sonar_geometry
    rays: tuple[np.ndarray, np.ndarray, np.ndarray]
    strength: np.ndarray
    pub: Publisher


class SonarSimulator(StateFollower):
    """Publish every sonar of the vehicle."""

    PARAMETERS = ('vehicle_node', 'out')

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('sonar_simulator', overrides, **where)
        self.scene = open_scene(self.params.out, 'sonar_simulator')
        self.normals = np.asarray(self.scene.mesh.face_normals)
        self._sonars: list[_Sonar] = []
        for cfg in self.spec.sensors.sonars:
            doc = {key: value for key, value, _ in sonar_fields(cfg)}
            pub = self.create_publisher(ProjectedSonarImage, cfg.name, self.sensor_qos)
            self._sonars.append(_Sonar(cfg, doc, sonar_geometry(self.factory, doc),
                                       sonar_rays(cfg),
                                       self.scene.face_strength(dict(cfg.reflectivity)), pub))

    def rate_hz(self) -> float:
        """Return the rate that holds every sonar's pings."""
        return common_rate_hz(self.scenario.rates.sim_hz,
                              [s.rate_hz for s in self.spec.sensors.sonars])

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
        """Compute and publish the pings in this batch."""
        for cfg, doc, geometry, rays, strength, pub in self._sonars:
            taken, indices = self.samples_of(kin, cfg.rate_hz)
            motion = sensor_motion(taken, cfg.mount)
            for k, stamp in enumerate(self.out_stamps(motion.stamps_ns)):
                ping = sonar_image(cfg, motion.rotation[k], motion.position_m[k],
                                   self.scene.hits, self.normals, strength,
                                   ping_rng(self.scenario.seed, self.spec.id, cfg.name,
                                            int(indices[k])), rays)
                pub.publish(sonar_msg(self.factory, stamp, polar_png(ping),
                                      self.frame(f'{cfg.name}_acoustic'), geometry, doc))

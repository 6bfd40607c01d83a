# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``imu_simulator``: sensor_msgs/Imu of every IMU of the vehicle, configured and clean.

The same model (core.sensors.imu_clean) and the same noise sequence
(core.noise.ImuNoiseStream, seeded per vehicle and sensor) as the offline CLI.
All IMUs of a vehicle are sampled at imu0's rate.
"""
from __future__ import annotations

from uw_dataset.core.noise import ImuNoiseStream, sensor_rng
from uw_dataset.core.sensors import imu_clean
from uw_dataset.io import ros_messages as rm
from uw_dataset.nodes._common import SENSOR_QOS, run_node
from uw_dataset.nodes._follower import StateFollower

__all__ = ['ImuSimulator', 'main']


class ImuSimulator(StateFollower):
    """Publish /<imu> and /<imu>_clean."""

    def __init__(self, overrides: dict | None = None) -> None:
        super().__init__('imu_simulator', overrides)
        f = self.factory
        self._imus = []
        for cfg in self.spec.sensors.imus:
            gyro_cov, accel_cov = rm.imu_covariances(cfg.noise.gyroscope_noise_density,
                                                     cfg.noise.accelerometer_noise_density,
                                                     cfg.rate_hz)
            rng = sensor_rng(self.scenario.seed, self.spec.id, cfg.name)
            self._imus.append((
                cfg, ImuNoiseStream(cfg, rng),
                self.create_publisher(f.cls('sensor_msgs/msg/Imu'),
                                      f'{self.prefix}/{cfg.name}', SENSOR_QOS),
                self.create_publisher(f.cls('sensor_msgs/msg/Imu'),
                                      f'{self.prefix}/{cfg.name}_clean', SENSOR_QOS),
                gyro_cov, accel_cov))

    def rate_hz(self) -> float:
        """Return imu0's rate."""
        return self.spec.sensors.imus[0].rate_hz

    def on_state(self, stamp_ns, kin) -> None:
        """Publish one sample of every IMU."""
        f = self.factory
        gravity = self.scenario.environment.gravity_m_s2
        for cfg, noise, pub, pub_clean, gyro_cov, accel_cov in self._imus:
            gyro, accel = imu_clean(kin, cfg.mount, gravity)
            noisy_g, noisy_a, _, _ = noise.apply(gyro, accel)
            frame = self.frame(cfg.name)
            pub.publish(rm.imu_msg(f, stamp_ns, frame, noisy_g[0], noisy_a[0], gyro_cov,
                                   accel_cov))
            pub_clean.publish(rm.imu_msg(f, stamp_ns, frame, gyro[0], accel[0],
                                         0.0 * gyro_cov, 0.0 * accel_cov))


def main() -> None:
    """Entry point."""
    run_node(ImuSimulator)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``imu_simulator``: sensor_msgs/Imu of every IMU of the vehicle, configured and clean.

The same model (core.sensors.imu_clean) and the same noise sequence
(core.noise.ImuNoiseStream, seeded per vehicle and sensor) as the offline CLI.
All IMUs of a vehicle are sampled at imu0's rate.
"""
from __future__ import annotations

import numpy as np

from uw_dataset.core.noise import ImuNoiseStream, sensor_rng
from uw_dataset.core.sensors import imu_clean
from uw_dataset.io.bag import messages as rm
from uw_dataset.nodes._common import run_node, set_stamp, set_vector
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
            frame = self.frame(cfg.name)
            # one message per stream, filled in place (rclpy copies on publish)
            noisy = rm.imu_msg(f, 0, frame, np.zeros(3), np.zeros(3), gyro_cov, accel_cov)
            clean = rm.imu_msg(f, 0, frame, np.zeros(3), np.zeros(3), 0.0 * gyro_cov,
                               0.0 * accel_cov)
            self._imus.append((
                cfg, ImuNoiseStream(cfg, rng),
                self.create_publisher(f.cls('sensor_msgs/msg/Imu'),
                                      f'{self.prefix}/{cfg.name}', self.sensor_qos), noisy,
                self.create_publisher(f.cls('sensor_msgs/msg/Imu'),
                                      f'{self.prefix}/{cfg.name}_clean', self.sensor_qos), clean))

    def rate_hz(self) -> float:
        """Return imu0's rate."""
        return self.spec.sensors.imus[0].rate_hz

    def on_states(self, stamps_ns, kin) -> None:
        """Publish a batch of samples of every IMU."""
        gravity = self.scenario.environment.gravity_m_s2
        for cfg, noise, pub, noisy_msg, pub_clean, clean_msg in self._imus:
            gyro, accel = imu_clean(kin, cfg.mount, gravity)
            noisy_g, noisy_a, _, _ = noise.apply(gyro, accel)
            for k, stamp in enumerate(stamps_ns):
                fill_imu(noisy_msg, int(stamp), noisy_g[k], noisy_a[k])
                pub.publish(noisy_msg)
                fill_imu(clean_msg, int(stamp), gyro[k], accel[k])
                pub_clean.publish(clean_msg)


def fill_imu(msg, stamp_ns: int, gyro: np.ndarray, accel: np.ndarray) -> None:
    """Set the stamp and the readings of a kept sensor_msgs/Imu."""
    set_stamp(msg.header, stamp_ns)
    set_vector(msg.angular_velocity, gyro)
    set_vector(msg.linear_acceleration, accel)


def main() -> None:
    """Entry point."""
    run_node(ImuSimulator)


if __name__ == '__main__':
    main()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``imu_simulator``: sensor_msgs/Imu of every IMU, MagneticField of every magnetometer.

The same models (core.sensors.imu_clean, magnetic_field_clean) and the same noise
sequences (core.noise.ImuNoiseStream and VectorNoiseStream, seeded per vehicle and
sensor) as the offline CLI. All IMUs of a vehicle are sampled at imu0's rate, each
magnetometer at its own; each publishes its configured and its ``_clean`` stream.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from rclpy.publisher import Publisher
from sensor_msgs.msg import Imu, MagneticField

from uw_dataset.config.nav_sensors import MagnetometerConfig
from uw_dataset.config.sensors import ImuConfig
from uw_dataset.core.noise import ImuNoiseStream, VectorNoiseStream, quantise, sensor_rng
from uw_dataset.core.sensors import (BodyKinematics, imu_clean, magnetic_field_clean,
                                     sensor_motion)
from uw_dataset.io.bag import messages as rm
from uw_dataset.nodes._common import (SampleStream, imu_row, row_messages, set_stamp,
                                      set_vector)
from uw_dataset.nodes._follower import StateFollower, common_rate_hz

__all__ = ['ImuSimulator']

_GYRO, _ACCEL = slice(13, 16), slice(25, 28)     # in imu_row's fields


class _Imu(NamedTuple):
    """An IMU's streams: the configured one (with its noise) and ``_clean``, messages kept."""

    cfg: ImuConfig
    noise: ImuNoiseStream
    pub: SampleStream
    msg: Imu
    pub_clean: SampleStream
    clean_msg: Imu


class _Magnetometer(NamedTuple):
    """A magnetometer's streams, as _Imu's."""

    cfg: MagnetometerConfig
    noise: VectorNoiseStream
    pub: Publisher
    msg: MagneticField
    pub_clean: Publisher
    clean_msg: MagneticField


class ImuSimulator(StateFollower):
    """Publish <imu> and <imu>_clean (relative: in the vehicle's namespace)."""

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('imu_simulator', overrides, **where)
        f = self.factory
        self._imus: list[_Imu] = []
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
            self._imus.append(_Imu(
                cfg, ImuNoiseStream(cfg, rng),
                SampleStream(self, Imu, cfg.name, self.sensor_qos), noisy,
                SampleStream(self, Imu, f'{cfg.name}_clean', self.sensor_qos), clean))
        self._mags = [self._magnetometer(cfg) for cfg in self.spec.sensors.magnetometers]

    def _magnetometer(self, cfg: MagnetometerConfig) -> _Magnetometer:
        f, frame = self.factory, self.frame(cfg.name)
        noise = VectorNoiseStream(cfg.rate_hz, cfg.noise_density_t, cfg.random_walk_t,
                                  np.array(cfg.hard_iron_t),
                                  sensor_rng(self.scenario.seed, self.spec.id, cfg.name))
        variance = cfg.noise_density_t ** 2 * cfg.rate_hz
        return _Magnetometer(
            cfg, noise, self.create_publisher(MagneticField, cfg.name, self.sensor_qos),
            rm.magnetic_field_msg(f, 0, frame, np.zeros(3), variance),
            self.create_publisher(MagneticField, f'{cfg.name}_clean', self.sensor_qos),
            rm.magnetic_field_msg(f, 0, frame, np.zeros(3), 0.0))

    def rate_hz(self) -> float:
        """Return the rate holding imu0's and every magnetometer's samples."""
        sensors = self.spec.sensors
        return common_rate_hz(self.scenario.rates.sim_hz, [sensors.imus[0].rate_hz] + [
            m.rate_hz for m in sensors.magnetometers])

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
        """Publish a batch of samples of every IMU and magnetometer."""
        self._publish_imus(self.samples_of(kin, self.spec.sensors.imus[0].rate_hz)[0])
        field_w = np.array(self.scenario.environment.field.vector_t)
        for cfg, noise, pub, msg, pub_clean, clean_msg in self._mags:
            motion = sensor_motion(self.samples_of(kin, cfg.rate_hz)[0], cfg.mount)
            clean = magnetic_field_clean(motion, field_w)
            noisy = quantise(noise.apply(clean)[0], cfg.resolution_t)
            for k, stamp in enumerate(self.out_stamps(motion.stamps_ns)):
                for m, p, value in ((msg, pub, noisy[k]), (clean_msg, pub_clean, clean[k])):
                    set_stamp(m.header, stamp)
                    set_vector(m.magnetic_field, value)
                    p.publish(m)

    def _publish_imus(self, kin: BodyKinematics) -> None:
        gravity = self.scenario.environment.gravity_m_s2
        stamps_ns = self.out_stamps(kin.stamps_ns)
        for cfg, noise, pub, noisy_msg, pub_clean, clean_msg in self._imus:
            gyro, accel = imu_clean(kin, cfg.mount, gravity)
            noisy_g, noisy_a, _, _ = noise.apply(gyro, accel)
            # the messages as bytes, built for the batch (the kept messages are templates)
            frame = noisy_msg.header.frame_id
            pub.publish(row_messages(stamps_ns, frame, imu_row(noisy_msg),
                                     [(_GYRO, noisy_g), (_ACCEL, noisy_a)]))
            pub_clean.publish(row_messages(stamps_ns, frame, imu_row(clean_msg),
                                           [(_GYRO, gyro), (_ACCEL, accel)]))

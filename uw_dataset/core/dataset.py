# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Assemble every sensor stream of every vehicle from the simulated trajectories."""
from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.scenario import Scenario, VehicleSpec
from uw_dataset.config.nav_sensors import MagnetometerConfig
from uw_dataset.config.sensors import CameraConfig, IDENTITY_MOUNT, ImuConfig, PressureConfig
from uw_dataset.core.camera_timing import CameraExposure
from uw_dataset.core.noise import imu_noise, quantise, sensor_rng, vector_noise, white_noise
from uw_dataset.core.sensors import (BodyKinematics, SensorMotion, body_kinematics,
                                     depth_pressure, imu_clean, magnetic_field_clean,
                                     sensor_motion)
from uw_dataset.base.timebase import decimation

if TYPE_CHECKING:       # (the simulation's numba and SciPy: not for readers of a dataset)
    from uw_dataset.core.simulate import Trajectory

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['ImuStream', 'PressureStream', 'MagnetometerStream', 'CameraStream', 'VehicleData',
           'synthesize_vehicle']


@dataclasses.dataclass(frozen=True)
class ImuStream:
    """Clean and configured (noisy) samples of one IMU, sensor frame.

    Attributes:
        motion: World pose and velocity of the IMU frame at each stamp.
        gyro_clean, accel_clean: (N, 3) exact values.
        gyro, accel: (N, 3) configured stream (noise, bias, quantisation).
        gyro_bias, accel_bias: (N, 3) the simulated biases in ``gyro``/``accel``.
    """

    config: ImuConfig
    motion: SensorMotion
    gyro_clean: FloatArray
    accel_clean: FloatArray
    gyro: FloatArray
    accel: FloatArray
    gyro_bias: FloatArray
    accel_bias: FloatArray


@dataclasses.dataclass(frozen=True)
class PressureStream:
    """Absolute pressure (Pa) and depth (m, positive down), clean and configured."""

    config: PressureConfig
    stamps_ns: IntArray
    pressure_clean_pa: FloatArray
    depth_clean_m: FloatArray
    pressure_pa: FloatArray
    depth_m: FloatArray


@dataclasses.dataclass(frozen=True)
class MagnetometerStream:
    """Magnetic field in the sensor frame (T): exact, configured, and the bias in it."""

    config: MagnetometerConfig
    stamps_ns: IntArray
    field_clean_t: FloatArray
    field_t: FloatArray
    bias_t: FloatArray


@dataclasses.dataclass(frozen=True)
class CameraStream:
    """Camera (optical frame) poses at the instants the camera stamps mark.

    ``exposure``: when each frame and row was exposed (a camera with timing keys).
    """

    config: CameraConfig
    motion: SensorMotion
    exposure: CameraExposure | None = None


@dataclasses.dataclass(frozen=True)
class VehicleData:
    """Everything written for one vehicle (``mav<id>``)."""

    spec: VehicleSpec
    trajectory: Trajectory
    base_link: SensorMotion
    imus: tuple[ImuStream, ...]
    pressures: tuple[PressureStream, ...]
    cameras: tuple[CameraStream, ...]
    magnetometers: tuple[MagnetometerStream, ...] = ()


def _camera_stream(scenario: Scenario, spec: VehicleSpec, traj: Trajectory, cfg: CameraConfig,
                   grid: BodyKinematics) -> CameraStream:
    """Optical-frame poses at the instants the stamps mark (config/camera_timing.py)."""
    if not cfg.timing.is_set:
        return CameraStream(config=cfg, motion=sensor_motion(grid, cfg.mount))
    from uw_dataset.core.camera_timing import camera_exposure, kinematics_at, stamp_instants_s
    marks = stamp_instants_s(cfg.timing, scenario.seed, spec.id, cfg.name, grid.stamps_ns)
    motion = sensor_motion(grid, cfg.mount) if not cfg.timing.shifts else sensor_motion(
        kinematics_at(traj.stamps_ns, traj.data, marks, grid.stamps_ns), cfg.mount)
    return CameraStream(config=cfg, motion=motion, exposure=camera_exposure(
        cfg.timing, cfg.resolution[1], marks, traj.stamps_ns, traj.data, cfg.mount,
        grid.stamps_ns))


def synthesize_vehicle(scenario: Scenario, spec: VehicleSpec, traj: Trajectory) -> VehicleData:
    """Compute every sensor stream of ``spec`` from its trajectory."""
    sim_hz = scenario.rates.sim_hz
    env = scenario.environment
    cache: dict[int, BodyKinematics] = {}

    def kinematics(rate_hz: float) -> BodyKinematics:
        step = decimation(sim_hz, rate_hz)
        if step not in cache:
            cache[step] = body_kinematics(traj.stamps_ns, traj.data, step)
        return cache[step]

    imus = []
    for cfg in spec.sensors.imus:
        kin = kinematics(cfg.rate_hz)
        gyro_c, accel_c = imu_clean(kin, cfg.mount, env.gravity_m_s2)
        gyro, accel, bias_g, bias_a = imu_noise(gyro_c, accel_c, cfg,
                                                sensor_rng(scenario.seed, spec.id, cfg.name))
        imus.append(ImuStream(config=cfg, motion=sensor_motion(kin, cfg.mount),
                              gyro_clean=gyro_c, accel_clean=accel_c, gyro=gyro, accel=accel,
                              gyro_bias=bias_g, accel_bias=bias_a))
    pressures = []
    for pcfg in spec.sensors.pressures:
        motion = sensor_motion(kinematics(pcfg.rate_hz), pcfg.mount)
        depth_c, pressure_c = depth_pressure(motion, env)
        rng = sensor_rng(scenario.seed, spec.id, pcfg.name)
        pressure = quantise(white_noise(pressure_c, pcfg.noise_pa, rng), pcfg.resolution_pa)
        depth = (pressure - env.atmosphere_pa) / (env.water_density_kg_m3 * env.gravity_m_s2)
        pressures.append(PressureStream(config=pcfg, stamps_ns=motion.stamps_ns,
                                        pressure_clean_pa=pressure_c, depth_clean_m=depth_c,
                                        pressure_pa=pressure, depth_m=depth))
    cameras = tuple(_camera_stream(scenario, spec, traj, cfg, kinematics(cfg.rate_hz))
                    for cfg in spec.sensors.cameras)
    mags = []
    for mcfg in spec.sensors.magnetometers:
        motion = sensor_motion(kinematics(mcfg.rate_hz), mcfg.mount)
        clean = magnetic_field_clean(motion, np.array(env.field.vector_t))
        noisy, bias = vector_noise(clean, mcfg.rate_hz, mcfg.noise_density_t, mcfg.random_walk_t,
                                   np.array(mcfg.hard_iron_t),
                                   sensor_rng(scenario.seed, spec.id, mcfg.name))
        mags.append(MagnetometerStream(config=mcfg, stamps_ns=motion.stamps_ns,
                                       field_clean_t=clean,
                                       field_t=quantise(noisy, mcfg.resolution_t), bias_t=bias))
    base = sensor_motion(kinematics(spec.sensors.imus[0].rate_hz), IDENTITY_MOUNT)
    return VehicleData(spec=spec, trajectory=traj, base_link=base, imus=tuple(imus),
                       pressures=tuple(pressures), cameras=cameras, magnetometers=tuple(mags))

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Sensor synthesis: body kinematics, IMU, pressure/depth and camera poses.

IMU after thesis eq. (3.42) with the frames done right, pressure after thesis
3.7; all values are exact at the sample instants.

Frames: world W (z up), base_link B (the VCS vehicle: R_WB = Rz Ry Rx of the
Euler states), sensor S with mount T_BS = (R_BS, t_BS). For an IMU at t = t_BS:

    omega_S = R_BS^T omega_B
    f_S     = R_BS^T [ R_WB^T (a_WB - g_W) + domega_B x t + omega_B x (omega_B x t) ]

with g_W = [0, 0, -g]: at rest, level, f_S reads +g on the up axis (REP-145).
omega_B and domega_B come from the Euler-angle kinematics (core.rotations), not
from dtheta. Samples are instantaneous values at the stamps (no averaging).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.sensors import EnvironmentConfig, Mount
from uw_dataset.base.rotations import body_rates, euler_xyz_matrix

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['BodyKinematics', 'body_kinematics', 'SensorMotion', 'sensor_motion', 'imu_clean',
           'depth_pressure', 'magnetic_field_clean']


@dataclasses.dataclass(frozen=True)
class BodyKinematics:
    """base_link motion in the world frame at a set of sample instants.

    Attributes:
        stamps_ns: (N,) int64.
        rotation: (N, 3, 3) R_WB.
        position_m: (N, 3) p_WB.
        velocity_m_s: (N, 3) world-frame velocity of the base_link origin.
        accel_m_s2: (N, 3) world-frame acceleration of the base_link origin.
        omega_b: (N, 3) body angular velocity in B (rad/s).
        domega_b: (N, 3) body angular acceleration in B (rad/s^2).
    """

    stamps_ns: IntArray
    rotation: FloatArray
    position_m: FloatArray
    velocity_m_s: FloatArray
    accel_m_s2: FloatArray
    omega_b: FloatArray
    domega_b: FloatArray


# the columns of a trajectory's rows (core.simulate.TRAJECTORY_COLUMNS[1:]) read here
POSITION, EULER = slice(0, 3), slice(3, 6)
VELOCITY, EULER_RATE = slice(6, 9), slice(9, 12)
ACCEL, EULER_ACCEL = slice(12, 15), slice(15, 18)


def body_kinematics(stamps_ns: IntArray, data: FloatArray, step: int) -> BodyKinematics:
    """Take every ``step``-th sim sample of a trajectory (columns of TRAJECTORY_COLUMNS[1:])."""
    rows = data[::step]
    omega, domega = body_rates(rows[:, EULER], rows[:, EULER_RATE], rows[:, EULER_ACCEL])
    return BodyKinematics(stamps_ns=stamps_ns[::step], rotation=euler_xyz_matrix(rows[:, EULER]),
                          position_m=rows[:, POSITION].copy(),
                          velocity_m_s=rows[:, VELOCITY].copy(),
                          accel_m_s2=rows[:, ACCEL].copy(), omega_b=omega, domega_b=domega)


@dataclasses.dataclass(frozen=True)
class SensorMotion:
    """World-frame pose and velocity of a sensor frame: R_WS, p_WS, v_WS."""

    stamps_ns: IntArray
    rotation: FloatArray
    position_m: FloatArray
    velocity_m_s: FloatArray


def sensor_motion(kin: BodyKinematics, mount: Mount) -> SensorMotion:
    """Pose and velocity of a sensor rigidly mounted on base_link."""
    r_bs = np.array(mount.rotation)
    t_b = np.array(mount.translation_m)
    rotation = kin.rotation @ r_bs
    lever_w = kin.rotation @ t_b
    position = kin.position_m + lever_w
    omega_w = np.einsum('nij,nj->ni', kin.rotation, kin.omega_b)
    velocity = kin.velocity_m_s + np.cross(omega_w, lever_w)
    return SensorMotion(stamps_ns=kin.stamps_ns, rotation=rotation, position_m=position,
                        velocity_m_s=velocity)


def imu_clean(kin: BodyKinematics, mount: Mount,
              gravity_m_s2: float) -> tuple[FloatArray, FloatArray]:
    """Noise-free gyroscope (rad/s) and accelerometer (m/s^2) in the IMU frame, (N, 3) each."""
    r_bs = np.array(mount.rotation)
    t_b = np.array(mount.translation_m)
    gravity_w = np.array([0.0, 0.0, -gravity_m_s2])
    specific_w = kin.accel_m_s2 - gravity_w
    specific_b = np.einsum('nji,nj->ni', kin.rotation, specific_w)
    lever = np.cross(kin.domega_b, t_b) + np.cross(kin.omega_b, np.cross(kin.omega_b, t_b))
    accel_s = (specific_b + lever) @ r_bs
    gyro_s = kin.omega_b @ r_bs
    return gyro_s, accel_s


def depth_pressure(motion: SensorMotion,
                   env: EnvironmentConfig) -> tuple[FloatArray, FloatArray]:
    """Depth (m, positive down: depth_offset_m - z) and absolute pressure (Pa) of a sensor."""
    depth = env.depth_offset_m - motion.position_m[:, 2]
    pressure = env.atmosphere_pa + env.water_density_kg_m3 * env.gravity_m_s2 * depth
    return depth, pressure


def magnetic_field_clean(motion: SensorMotion, field_w: FloatArray) -> FloatArray:
    """Return the world field (T, x east, y north, z up) in the sensor frame: R_WS^T B_W."""
    return np.asarray(np.einsum('nji,j->ni', motion.rotation, field_w), dtype=np.float64)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""One mapping from core samples to ROS 2 Jazzy messages, for bags and for nodes.

Every builder takes a *factory* with ``make(type_name, **fields)`` and
``uint8(array)``: :class:`RosbagsFactory` builds the message classes of
rosbags' Jazzy type store (bags, tests, no ROS needed); ``nodes.factory``
builds rclpy message classes. Stamps are integer nanoseconds of sim time.
"""
from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.lens import ROS_NAMES
from uw_dataset.base.rotations import matrix_quaternion_wxyz

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['MessageFactory', 'RosbagsFactory', 'OPTICAL_TO_CAMERA_BODY', 'stamp', 'header',
           'vector', 'imu_msg', 'fluid_pressure_msg', 'magnetic_field_msg', 'pose_stamped_msg',
           'odometry_msg', 'transform_msg', 'static_transforms', 'tf_msg', 'camera_info_msg',
           'image_msg', 'imu_covariances']


# Axes of the REP-103 camera body frame (x forward, y left, z up) in the optical
# frame (z forward, x right, y down), as columns: R_optical_body.
OPTICAL_TO_CAMERA_BODY = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


class MessageFactory(Protocol):
    """Builds ROS messages by full type name."""

    def make(self, type_name: str, **fields: Any) -> Any:
        """Return a message of ``type_name`` with ``fields``."""

    def uint8(self, values: NDArray[Any]) -> Any:
        """Return a uint8[] field value."""


class RosbagsFactory:
    """Messages of rosbags' ROS 2 Jazzy type store."""

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore

        from uw_dataset.io.bag.marine import register_marine_types
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        register_marine_types(self.typestore)

    def make(self, type_name: str, **fields: Any) -> Any:
        """Return a message of ``type_name`` with ``fields``."""
        return self.typestore.types[type_name](**fields)

    def uint8(self, values: NDArray[Any]) -> Any:
        """Return a uint8[] field value."""
        return np.ascontiguousarray(values, dtype=np.uint8).reshape(-1)

    def serialize(self, msg: Any) -> bytes:
        """CDR bytes of a message."""
        return bytes(self.typestore.serialize_cdr(msg, msg.__msgtype__))


def stamp(f: MessageFactory, stamp_ns: int) -> Any:
    """builtin_interfaces/Time from integer nanoseconds."""
    stamp_ns = int(stamp_ns)
    return f.make('builtin_interfaces/msg/Time', sec=stamp_ns // 1_000_000_000,
                  nanosec=stamp_ns % 1_000_000_000)


def header(f: MessageFactory, stamp_ns: int, frame_id: str) -> Any:
    """std_msgs/Header."""
    return f.make('std_msgs/msg/Header', stamp=stamp(f, stamp_ns), frame_id=frame_id)


def vector(f: MessageFactory, v: FloatArray) -> Any:
    """geometry_msgs/Vector3."""
    return f.make('geometry_msgs/msg/Vector3', x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _point(f: MessageFactory, v: FloatArray) -> Any:
    return f.make('geometry_msgs/msg/Point', x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quaternion(f: MessageFactory, rotation: FloatArray) -> Any:
    w, x, y, z = matrix_quaternion_wxyz(rotation)
    return f.make('geometry_msgs/msg/Quaternion', x=float(x), y=float(y), z=float(z),
                  w=float(w))


def _pose(f: MessageFactory, rotation: FloatArray, position: FloatArray) -> Any:
    return f.make('geometry_msgs/msg/Pose', position=_point(f, position),
                  orientation=_quaternion(f, rotation))


def imu_covariances(noise_density_gyro: float, noise_density_accel: float,
                    rate_hz: float) -> tuple[FloatArray, FloatArray]:
    """Row-major 3x3 covariances of one sample: discrete white noise sigma^2 = N^2 rate."""
    return (np.diag([noise_density_gyro ** 2 * rate_hz] * 3).ravel(),
            np.diag([noise_density_accel ** 2 * rate_hz] * 3).ravel())


def imu_msg(f: MessageFactory, stamp_ns: int, frame_id: str, gyro: FloatArray,
            accel: FloatArray, gyro_cov: FloatArray, accel_cov: FloatArray) -> Any:
    """sensor_msgs/Imu without orientation (orientation_covariance[0] = -1)."""
    no_orientation = np.zeros(9)
    no_orientation[0] = -1.0
    return f.make('sensor_msgs/msg/Imu', header=header(f, stamp_ns, frame_id),
                  orientation=f.make('geometry_msgs/msg/Quaternion', x=0.0, y=0.0, z=0.0,
                                     w=1.0),
                  orientation_covariance=no_orientation,
                  angular_velocity=vector(f, gyro),
                  angular_velocity_covariance=np.asarray(gyro_cov, dtype=float),
                  linear_acceleration=vector(f, accel),
                  linear_acceleration_covariance=np.asarray(accel_cov, dtype=float))


def fluid_pressure_msg(f: MessageFactory, stamp_ns: int, frame_id: str, pressure_pa: float,
                       variance_pa2: float) -> Any:
    """sensor_msgs/FluidPressure, absolute pressure in Pa."""
    return f.make('sensor_msgs/msg/FluidPressure', header=header(f, stamp_ns, frame_id),
                  fluid_pressure=float(pressure_pa), variance=float(variance_pa2))


def magnetic_field_msg(f: MessageFactory, stamp_ns: int, frame_id: str, field_t: FloatArray,
                       variance_t2: float) -> Any:
    """sensor_msgs/MagneticField in tesla, diagonal covariance."""
    return f.make('sensor_msgs/msg/MagneticField', header=header(f, stamp_ns, frame_id),
                  magnetic_field=vector(f, field_t),
                  magnetic_field_covariance=np.diag([float(variance_t2)] * 3).ravel())


def pose_stamped_msg(f: MessageFactory, stamp_ns: int, frame_id: str, rotation: FloatArray,
                     position: FloatArray) -> Any:
    """geometry_msgs/PoseStamped."""
    return f.make('geometry_msgs/msg/PoseStamped', header=header(f, stamp_ns, frame_id),
                  pose=_pose(f, rotation, position))


def odometry_msg(f: MessageFactory, stamp_ns: int, frame_id: str, child_frame_id: str,
                 rotation: FloatArray, position: FloatArray, velocity_body: FloatArray,
                 omega_body: FloatArray) -> Any:
    """nav_msgs/Odometry: pose in ``frame_id``, twist in ``child_frame_id`` (exact: zero cov)."""
    zeros = np.zeros(36)
    return f.make('nav_msgs/msg/Odometry', header=header(f, stamp_ns, frame_id),
                  child_frame_id=child_frame_id,
                  pose=f.make('geometry_msgs/msg/PoseWithCovariance',
                              pose=_pose(f, rotation, position), covariance=zeros),
                  twist=f.make('geometry_msgs/msg/TwistWithCovariance',
                               twist=f.make('geometry_msgs/msg/Twist',
                                            linear=vector(f, velocity_body),
                                            angular=vector(f, omega_body)),
                               covariance=zeros.copy()))


def transform_msg(f: MessageFactory, stamp_ns: int, parent: str, child: str,
                  rotation: FloatArray, translation: FloatArray) -> Any:
    """geometry_msgs/TransformStamped: pose of ``child`` in ``parent``."""
    return f.make('geometry_msgs/msg/TransformStamped', header=header(f, stamp_ns, parent),
                  child_frame_id=child,
                  transform=f.make('geometry_msgs/msg/Transform',
                                   translation=vector(f, translation),
                                   rotation=_quaternion(f, rotation)))


def static_transforms(f: MessageFactory, stamp_ns: int, base: str,
                      mounts: list[tuple[str, bool, FloatArray]]) -> list[Any]:
    """base_link -> each sensor (cameras: -> cam and cam -> cam_optical) for /tf_static.

    Args:
        mounts: (frame name, is_camera, 4x4 pose of the sensor frame in base_link); for
            a camera the pose is that of its optical frame.
    """
    out: list[Any] = []
    for name, is_camera, mount in mounts:
        if is_camera:
            out.append(transform_msg(f, stamp_ns, base, name,
                                     mount[:3, :3] @ OPTICAL_TO_CAMERA_BODY, mount[:3, 3]))
            out.append(transform_msg(f, stamp_ns, name, f'{name}_optical',
                                     OPTICAL_TO_CAMERA_BODY.T, np.zeros(3)))
        else:
            out.append(transform_msg(f, stamp_ns, base, name, mount[:3, :3], mount[:3, 3]))
    return out


def tf_msg(f: MessageFactory, transforms: list[Any]) -> Any:
    """tf2_msgs/TFMessage."""
    return f.make('tf2_msgs/msg/TFMessage', transforms=transforms)


def camera_info_msg(f: MessageFactory, stamp_ns: int, frame_id: str, width: int, height: int,
                    intrinsics: tuple[float, ...],
                    lens: tuple[str, tuple[float, ...]] = ('radtan', (0.0,) * 4)) -> Any:
    """sensor_msgs/CameraInfo of a pinhole camera with a distortion ``lens`` (base/lens.py).

    radtan is ROS's plumb_bob (d = k1, k2, p1, p2, k3 = 0); equidistant keeps its name
    (d = k1..k4, image_pipeline's fisheye model).
    """
    fu, fv, cu, cv = intrinsics
    k = np.array([fu, 0.0, cu, 0.0, fv, cv, 0.0, 0.0, 1.0])
    p = np.array([fu, 0.0, cu, 0.0, 0.0, fv, cv, 0.0, 0.0, 0.0, 1.0, 0.0])
    return f.make('sensor_msgs/msg/CameraInfo', header=header(f, stamp_ns, frame_id),
                  height=int(height), width=int(width), distortion_model=ROS_NAMES[lens[0]],
                  d=np.array(list(lens[1]) + ([0.0] if lens[0] == 'radtan' else []), float),
                  k=k, r=np.eye(3).ravel(), p=p, binning_x=0, binning_y=0,
                  roi=f.make('sensor_msgs/msg/RegionOfInterest', x_offset=0, y_offset=0,
                             height=0, width=0, do_rectify=False))


_ENCODINGS = {
    (np.dtype(np.uint8), 3): ('rgb8', 3),
    (np.dtype(np.uint8), 1): ('mono8', 1),
    (np.dtype(np.uint16), 3): ('rgb16', 6),
    (np.dtype(np.uint16), 1): ('mono16', 2),
    (np.dtype(np.float32), 1): ('32FC1', 4),
    (np.dtype(np.float32), 3): ('32FC3', 12),
}


def image_msg(f: MessageFactory, stamp_ns: int, frame_id: str, pixels: NDArray[Any],
              encoding: str | None = None) -> Any:
    """sensor_msgs/Image from an (H, W) or (H, W, 3) array (RGB channel order).

    ``encoding`` names what the pixels are where the dtype does not tell (``bayer_rggb16``).
    """
    channels = 1 if pixels.ndim == 2 else pixels.shape[2]
    key = (pixels.dtype, channels)
    if key not in _ENCODINGS:
        raise ValueError(f'no ROS image encoding for {pixels.dtype} with {channels} channels')
    default, bytes_per_pixel = _ENCODINGS[key]
    encoding = encoding or default
    height, width = pixels.shape[:2]
    data = np.ascontiguousarray(pixels).view(np.uint8).reshape(-1)
    return f.make('sensor_msgs/msg/Image', header=header(f, stamp_ns, frame_id),
                  height=int(height), width=int(width), encoding=encoding,
                  is_bigendian=0, step=int(width * bytes_per_pixel), data=f.uint8(data))

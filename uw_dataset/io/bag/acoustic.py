# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Bag messages of the DVL and the altimeter folders (EuRoC style, io/euroc.py headers).

Per DVL folder ``dvl<k>[_clean]``: ``/<folder>`` as marine_acoustic_msgs/msg/Dvl (every
ping; no fix: velocity_mode 0, num_good_beams below 3) and ``/<folder>/twist`` as
geometry_msgs/msg/TwistWithCovarianceStamped (pings with a fix only, for
robot_localization: fuse the linear velocity; the angular block is zero, unknown).
Velocity covariance: sigma^2 (D^T D)^-1 over the beams used, sigma the beam noise at
the ping's mean beam speed. Per altimeter folder: sensor_msgs/msg/Range (ULTRASOUND),
+inf where nothing lies within range (REP-117).
"""
from __future__ import annotations

import functools
from typing import Any, Callable, Iterator

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.naming import PLAIN_NAME
from uw_dataset.base.untrusted import read_data_csv
from uw_dataset.io.bag import messages as rm
from uw_dataset.io.bag.marine import ACOUSTIC_FROM_SONAR
from uw_dataset.io.opencv_yaml import node_matrix

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['dvl_items', 'altimeter_items', 'sonar_items', 'dvl_messages', 'range_msg',
           'sonar_geometry', 'sonar_msg', 'sonar_frame_transform']

_Item = tuple[int, int, str, Callable[[], Any]]
SOUND_SPEED_M_S = 1500.0


def _velocity_covariance(beams: FloatArray, used: NDArray[np.bool_], sigma: float) -> FloatArray:
    if used.sum() < 3 or sigma <= 0.0:
        return np.zeros(9) if sigma <= 0.0 and used.sum() >= 3 else np.full(9, -1.0)
    d = beams[used]
    return (sigma ** 2 * np.linalg.inv(d.T @ d)).ravel()


def _ping_noise(row: FloatArray, beams: FloatArray,
                doc: dict[str, Any]) -> tuple[float, FloatArray]:
    """Beam velocity sigma of a ping and its velocity covariance (row-major 3x3)."""
    mode, beam_v = int(row[4]), row[10:14]
    used = row[6:10] >= 0 if mode == 1 else np.ones(4, bool)
    sigma = float(doc.get('velocity_noise_fraction', 0.0)) * float(np.mean(np.abs(beam_v))) \
        + float(doc.get('velocity_noise_m_s', 0.0))
    return sigma, _velocity_covariance(beams, used, sigma) if mode else np.full(9, -1.0)


def _dvl_msg(f: rm.MessageFactory, stamp: int, row: FloatArray, frame: str, beams: FloatArray,
             doc: dict[str, Any]) -> Any:
    velocity, mode, altitude = row[1:4], int(row[4]), float(row[5])
    ranges, beam_v = row[6:10], row[10:14]
    locked = ranges >= 0
    sigma, covariance = _ping_noise(row, beams, doc)
    range_var = float(doc.get('range_noise_m', 0.0)) ** 2
    return f.make(
        'marine_acoustic_msgs/msg/Dvl', header=rm.header(f, stamp, frame),
        velocity_mode=mode, dvl_type=0, velocity=rm.vector(f, velocity),
        velocity_covar=covariance,
        altitude=altitude, course_gnd=float(np.arctan2(velocity[1], velocity[0])),
        speed_gnd=float(np.hypot(velocity[0], velocity[1])),
        num_good_beams=int(locked.sum()), sound_speed=SOUND_SPEED_M_S,
        beam_ranges_valid=True, beam_velocities_valid=True,
        beam_unit_vec=[rm.vector(f, b) for b in beams], range=np.asarray(ranges, float),
        range_covar=np.where(locked, range_var, -1.0).astype(np.float32),
        beam_quality=locked.astype(np.float32), beam_velocity=beam_v.astype(np.float32),
        beam_velocity_covar=np.full(4, sigma ** 2, np.float32))


def _twist_msg(f: rm.MessageFactory, stamp: int, row: FloatArray, frame: str,
               covariance: FloatArray) -> Any:
    cov = np.zeros((6, 6))
    cov[:3, :3] = covariance.reshape(3, 3)
    twist = f.make('geometry_msgs/msg/Twist', linear=rm.vector(f, row[1:4]),
                   angular=rm.vector(f, np.zeros(3)))
    return f.make('geometry_msgs/msg/TwistWithCovarianceStamped',
                  header=rm.header(f, stamp, frame),
                  twist=f.make('geometry_msgs/msg/TwistWithCovariance', twist=twist,
                               covariance=cov.ravel()))


def _fix_twist(f: rm.MessageFactory, stamp: int, row: FloatArray, frame: str,
               beams: FloatArray, doc: dict[str, Any]) -> Any:
    return _twist_msg(f, stamp, row, frame, np.maximum(_ping_noise(row, beams, doc)[1], 0.0))


def dvl_messages(f: rm.MessageFactory, stamp: int, row: FloatArray, frame: str, doc: dict[str, Any]
                 ) -> tuple[Any, Any]:
    """Return the Dvl and (with a fix; else None) the twist message of one DVL_HEADER row.

    ``stamp``: the row's stamp in ns (exact; the float row holds it to 256 ns only);
    ``doc``: the DVL's sensor.yaml fields (beam_unit_vectors and the noise model).
    """
    beams = node_matrix(doc['beam_unit_vectors'])
    twist = _fix_twist(f, stamp, row, frame, beams, doc) if int(row[4]) != 0 else None
    return _dvl_msg(f, stamp, row, frame, beams, doc), twist


def dvl_items(f: rm.MessageFactory, stamps: IntArray, rows: FloatArray, doc: dict[str, Any],
              topic: str, frame: str, order: int) -> tuple[Iterator[_Item], Iterator[_Item]]:
    """Return the Dvl stream and the twist stream (fixes only) of one DVL folder's rows."""
    beams = node_matrix(doc['beam_unit_vectors'])
    dvl = ((int(s), order, topic, functools.partial(_dvl_msg, f, int(s), r, frame, beams, doc))
           for s, r in zip(stamps, rows))
    twists = ((int(s), order + 1, f'{topic}/twist',
               functools.partial(_fix_twist, f, int(s), r, frame, beams, doc))
              for s, r in zip(stamps, rows) if int(r[4]) != 0)
    return dvl, twists


def altimeter_items(f: rm.MessageFactory, stamps: IntArray, rows: FloatArray, doc: dict[str, Any],
                    topic: str, frame: str, order: int) -> Iterator[_Item]:
    """Return the Range stream of one altimeter folder's rows."""
    return ((int(s), order, topic, functools.partial(range_msg, f, int(s), r, frame, doc))
            for s, r in zip(stamps, rows))


def range_msg(f: rm.MessageFactory, stamp: int, row: FloatArray, frame: str,
              doc: dict[str, Any]) -> Any:
    """sensor_msgs/Range of one ALT_HEADER row (``doc``: the altimeter's sensor.yaml)."""
    low, high = float(doc.get('min_range_m', 0.0)), float(doc.get('max_range_m', np.inf))
    value = float(row[1]) if row[2] == 1 else float('inf')
    return f.make('sensor_msgs/msg/Range', header=rm.header(f, stamp, frame),
                  radiation_type=0, field_of_view=float(doc.get('field_of_view_rad', 0.1)),
                  min_range=low, max_range=high, range=value,
                  variance=float(doc.get('noise_m', 0.0)) ** 2)


def sonar_frame_transform(f: rm.MessageFactory, stamp: int, sonar_frame: str) -> Any:
    """/tf_static sonar -> sonar_acoustic, the frame ProjectedSonarImage is written in."""
    return rm.transform_msg(f, stamp, sonar_frame, f'{sonar_frame}_acoustic',
                            np.array(ACOUSTIC_FROM_SONAR), np.zeros(3))


def sonar_geometry(f: rm.MessageFactory,
                   doc: dict[str, Any]) -> tuple[list[Any], NDArray[np.float32]]:
    """Beam directions (the message's frame: x up, y right, z forward) and bin centres."""
    azimuths = node_matrix(doc['beam_azimuths_rad']).ravel()
    directions = [rm.vector(f, np.array([0.0, -np.sin(a), np.cos(a)])) for a in azimuths]
    low, step = float(doc['min_range_m']), float(doc['bin_m'])
    return directions, (low + (np.arange(int(doc['bins'])) + 0.5) * step).astype(np.float32)


def sonar_msg(f: rm.MessageFactory, stamp: int, image: NDArray[np.uint16], frame: str,
              geometry: tuple[list[Any], NDArray[np.float32]], doc: dict[str, Any]) -> Any:
    """Return the ProjectedSonarImage of one 16-bit polar ping (bins x beams)."""
    info = f.make('marine_acoustic_msgs/msg/PingInfo', frequency=750e3,
                  sound_speed=SOUND_SPEED_M_S,
                  tx_beamwidths=np.array([np.radians(float(doc['vertical_fov_deg']))],
                                         np.float32),
                  rx_beamwidths=np.array([np.radians(float(doc['horizontal_fov_deg']))
                                          / int(doc['beams'])], np.float32))
    data = f.make('marine_acoustic_msgs/msg/SonarImageData', is_bigendian=False, dtype=2,
                  beam_count=int(image.shape[1]),
                  data=f.uint8(np.ascontiguousarray(image, dtype='<u2').view(np.uint8)))
    return f.make('marine_acoustic_msgs/msg/ProjectedSonarImage',
                  header=rm.header(f, stamp, frame), ping_info=info,
                  beam_directions=geometry[0], ranges=geometry[1], image=data)


def _sonar_file_msg(f: rm.MessageFactory, stamp: int, path: Any, frame: str,
                    geometry: tuple[list[Any], NDArray[np.float32]],
                    doc: dict[str, Any]) -> Any:
    import cv2
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None or image.dtype != np.uint16:
        raise ValueError(f'{path}: not a 16-bit sonar image')
    return sonar_msg(f, stamp, np.asarray(image, dtype=np.uint16), frame, geometry, doc)


def sonar_items(f: rm.MessageFactory, folder: Any, doc: dict[str, Any], topic: str, frame: str,
                order: int) -> Iterator[_Item]:
    """Return the ProjectedSonarImage stream of a sonar folder (its frame: ``frame``)."""
    geometry = sonar_geometry(f, doc)
    lines = read_data_csv(folder / 'data.csv').splitlines()[1:]
    for line in lines:
        stamp, name = line.split(',')
        if not PLAIN_NAME.fullmatch(name):          # never read a file outside data/
            raise ValueError(f'{folder / "data.csv"}: {name[:40]!r} is not a plain file name '
                             'in data/')
        path = folder / 'data' / name
        if path.exists():
            yield (int(stamp), order, topic, functools.partial(
                _sonar_file_msg, f, int(stamp), path, frame, geometry, doc))

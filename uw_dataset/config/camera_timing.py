# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Per-camera exposure, rolling shutter and clock: when each image (and row) is exposed.

Keys of a camera (all absent: a global shutter exposed at the instant of its stamp, as
before):

* ``exposure_s`` (0): how long each row collects light; the render blurs with the
  true motion of the camera and lamps over it (Cycles motion blur).
* ``exposure_stamp`` (``middle``): which instant of the exposure the stamp marks:
  ``start``, ``middle`` or ``end`` (of the middle row's exposure).
* ``readout_s`` (0): rolling shutter; the time from the first row's exposure to the
  last row's (rows top to bottom, equally spaced: line delay readout_s / (H - 1)).
* ``time_offset_s`` (0): the camera clock against the IMU clock: the frame stamped t
  was exposed at t + time_offset_s of IMU time (Kalibr's ``timeshift_cam_imu``:
  t_imu = t_cam + shift).
* ``jitter_s`` (0): per-frame trigger jitter, a seeded normal of this standard
  deviation added to each frame's exposure instant.
* ``clock_drift_ppm`` (0): the camera clock runs slow (positive) against the IMU
  clock by this many parts per million: frame k is exposed at t_k (1 + ppm 1e-6).
* ``shutter_curve`` ([1, 1]: a box): how open the shutter is over the exposure, weights
  in [0, 1] at equally spaced instants from its start to its end, linear in between
  (Cycles' motion-blur shutter curve); a global shutter only.

The IMU clock is the reference clock (every stamp but the camera's is on it); the
ground truth holds what happened at each true instant.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from uw_dataset.config.reader import Section

__all__ = ['CameraTiming', 'parse_camera_timing', 'timing_to_dict', 'STAMP_POINTS']

STAMP_POINTS = ('start', 'middle', 'end')


@dataclasses.dataclass(frozen=True)
class CameraTiming:
    """When a camera's frames and rows are exposed, relative to their stamps (see module)."""

    exposure_s: float = 0.0
    exposure_stamp: str = 'middle'
    readout_s: float = 0.0
    time_offset_s: float = 0.0
    jitter_s: float = 0.0
    clock_drift_ppm: float = 0.0
    shutter_curve: tuple[float, ...] = (1.0, 1.0)

    @property
    def shutter_efficiency(self) -> float:
        """Return the mean opening of the shutter curve (1 for a box): light collected."""
        w = self.shutter_curve
        return sum((a + b) / 2.0 for a, b in zip(w, w[1:])) / (len(w) - 1)

    @property
    def is_set(self) -> bool:
        """Whether any key differs from its default (an untimed camera writes as before)."""
        return self != CameraTiming()

    @property
    def moves(self) -> bool:
        """Whether the camera moves while an image is exposed (blur or rolling shutter)."""
        return self.exposure_s > 0.0 or self.readout_s > 0.0

    @property
    def shifts(self) -> bool:
        """Whether the instants stamps mark differ from the stamps (offset, jitter, drift)."""
        return bool(self.time_offset_s or self.jitter_s or self.clock_drift_ppm)

    @property
    def centre_offset_s(self) -> float:
        """Return the middle of the exposure minus the stamped instant (start: +e/2)."""
        half = self.exposure_s / 2.0
        return {'start': half, 'middle': 0.0, 'end': -half}[self.exposure_stamp]

    def line_delay_s(self, height_px: int) -> float:
        """Return the time between the exposures of neighbouring rows (0: global shutter)."""
        return self.readout_s / (height_px - 1) if height_px > 1 else 0.0

    def interval_s(self, height_px: int) -> float:
        """Return the span from the first row's exposure start to the last row's end.

        Rows are exposed around the centres of H equal slices of readout_s H / (H - 1)
        (how Cycles times its rolling shutter), so that the first and last rows' centres
        are readout_s apart.
        """
        return self.exposure_s + self.line_delay_s(height_px) * height_px


def parse_camera_timing(sec: Section, rate_hz: float) -> CameraTiming:
    """Read the timing keys of one camera section (bounds against its frame period)."""
    period = 1.0 / rate_hz
    exposure = sec.number('exposure_s', 0.0, minimum=0.0)
    if exposure >= period:
        raise sec.error(f'{exposure:g} s is not shorter than the frame period {period:g} s '
                        f'({rate_hz:g} Hz)', 'exposure_s')
    point = sec.string('exposure_stamp', 'middle', choices=STAMP_POINTS)
    readout = sec.number('readout_s', 0.0, minimum=0.0)
    if readout >= period:
        raise sec.error(f'{readout:g} s is not shorter than the frame period {period:g} s '
                        f'({rate_hz:g} Hz)', 'readout_s')
    if exposure + readout >= period:
        raise sec.error(f'exposure_s + readout_s = {exposure + readout:g} s: the frame would '
                        f'overlap the next ({period:g} s apart)', 'readout_s')
    offset = sec.number('time_offset_s', 0.0, minimum=-1.0, maximum=1.0)
    jitter = sec.number('jitter_s', 0.0, minimum=0.0, maximum=period / 10.0)
    drift = sec.number('clock_drift_ppm', 0.0, minimum=-1000.0, maximum=1000.0)
    curve = _shutter_curve(sec, exposure, readout)
    return CameraTiming(exposure_s=exposure, exposure_stamp=point, readout_s=readout,
                        time_offset_s=offset, jitter_s=jitter, clock_drift_ppm=drift,
                        shutter_curve=curve)


def _shutter_curve(sec: Section, exposure_s: float, readout_s: float) -> tuple[float, ...]:
    """Read ``shutter_curve`` (2 to 33 weights in [0, 1], not all 0; a box when absent)."""
    if not sec.has('shutter_curve'):
        sec.raw('shutter_curve', None, kind='list')
        return CameraTiming().shutter_curve
    raw = sec.raw('shutter_curve', kind='list')
    if not isinstance(raw, list) or not 2 <= len(raw) <= 33:
        raise sec.error(f'expected a list of 2 to 33 weights, got {raw!r}', 'shutter_curve')
    curve = tuple(sec.check_number(w, sec.field(f'shutter_curve[{i}]'), minimum=0.0,
                                   maximum=1.0) for i, w in enumerate(raw))
    if max(curve) <= 0.0:
        raise sec.error('the shutter never opens (every weight is 0)', 'shutter_curve')
    if exposure_s <= 0.0 or readout_s > 0.0:
        raise sec.error('needs exposure_s > 0 and a global shutter (readout_s 0)',
                        'shutter_curve')
    return curve


def timing_to_dict(timing: CameraTiming) -> dict[str, Any]:
    """Return the keys that differ from the defaults (none: today's resolved scenario)."""
    default = CameraTiming()
    out = {f.name: getattr(timing, f.name) for f in dataclasses.fields(timing)
           if getattr(timing, f.name) != getattr(default, f.name)}
    if 'shutter_curve' in out:
        out['shutter_curve'] = list(out['shutter_curve'])
    return out

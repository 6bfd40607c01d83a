# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A camera's underwater housing port: a flat or dome window of glass, air inside.

``port`` (absent: the camera sits in the water, as before), in the optical frame (z
along the view, the entrance pupil at the origin):

* ``type: flat``: a glass plate ``thickness_m`` thick whose inner face is ``air_gap_m``
  from the entrance pupil along the port's normal; the normal is the optical axis
  turned by ``tilt_rad`` [about x, about y] (a misaligned port).
* ``type: dome``: a spherical shell (a hemisphere facing the view) of inner radius
  ``radius_m`` and ``thickness_m``, centred at ``decentring_m`` [x, y, z] from the
  entrance pupil (0: the ideal, centred dome).
* ``glass_ior`` (1.49, acrylic), ``water_ior`` (1.333): refractive indices; air is 1.

core/port.py traces each pixel's ray through it; the render places the glass in front
of the camera (render/port_scene.py).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

from uw_dataset.config.reader import Section

__all__ = ['Port', 'PORT_TYPES', 'parse_port', 'port_to_dict']

PORT_TYPES = ('flat', 'dome')


@dataclasses.dataclass(frozen=True)
class Port:
    """A housing port (see module); fields of the other type keep their defaults."""

    type: str
    thickness_m: float = 0.01
    glass_ior: float = 1.49
    water_ior: float = 1.333
    air_gap_m: float = 0.02
    tilt_rad: tuple[float, float] = (0.0, 0.0)
    radius_m: float = 0.05
    decentring_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


def parse_port(sec: Section) -> Port | None:
    """Read a camera's ``port`` (None when absent)."""
    if not sec.has('port'):
        sec.raw('port', None, kind='mapping')
        return None
    p = sec.section('port')
    kind = p.string('type', choices=PORT_TYPES)
    d = Port(type=kind)
    thickness = p.number('thickness_m', d.thickness_m)
    if thickness <= 0.0:
        raise p.error(f'must be > 0, got {thickness:g}', 'thickness_m')
    glass = p.number('glass_ior', d.glass_ior, minimum=1.0, maximum=4.0)
    water = p.number('water_ior', d.water_ior, minimum=1.0, maximum=2.0)
    if kind == 'flat':
        gap = p.number('air_gap_m', d.air_gap_m)
        if gap <= 0.002:
            raise p.error(f'must be > 0.002 m (the glass in front of the lens), got {gap:g}',
                          'air_gap_m')
        tilt = p.vector('tilt_rad', 2, d.tilt_rad)
        if max(abs(v) for v in tilt) > 0.5:
            raise p.error(f'at most 0.5 rad each, got {list(tilt)}', 'tilt_rad')
        p.finish()
        return Port(type=kind, thickness_m=thickness, glass_ior=glass, water_ior=water,
                    air_gap_m=gap, tilt_rad=(tilt[0], tilt[1]))
    radius = p.number('radius_m', d.radius_m)
    if radius <= 0.0:
        raise p.error(f'must be > 0, got {radius:g}', 'radius_m')
    centre = p.vector('decentring_m', 3, d.decentring_m)
    if math.hypot(*centre) > 0.5 * radius:
        raise p.error(f'{list(centre)} is more than half the radius {radius:g} m from the '
                      'entrance pupil', 'decentring_m')
    p.finish()
    return Port(type=kind, thickness_m=thickness, glass_ior=glass, water_ior=water,
                radius_m=radius, decentring_m=(centre[0], centre[1], centre[2]))


def port_to_dict(port: Port | None) -> dict[str, Any]:
    """Return the resolved scenario's ``port`` key, the type's own fields ({} when absent)."""
    if port is None:
        return {}
    out: dict[str, Any] = {'type': port.type, 'thickness_m': port.thickness_m,
                           'glass_ior': port.glass_ior, 'water_ior': port.water_ior}
    if port.type == 'flat':
        out.update(air_gap_m=port.air_gap_m, tilt_rad=list(port.tilt_rad))
    else:
        out.update(radius_m=port.radius_m, decentring_m=list(port.decentring_m))
    return {'port': out}

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A lamp described by its data sheet's beam angle: a smooth cos^m profile.

Lamp data sheets give the beam angle: the full angle at which the intensity falls to
half of the on-axis intensity. Such a lamp is rendered with the profile
I(θ) = I0 · cos^m(θ) off its axis (none behind it), m chosen so that the intensity
at half the beam angle is I0 / 2, instead of Blender's spot cone with its edge
(``spot_angle_rad``, ``blend``). I0 is the on-axis intensity of Blender's spot (or point)
lamp of the same power, so a lamp keeps its brightness on the axis when it is described
by a beam angle instead of a cone. Standard library only: it runs inside Blender.
"""
from __future__ import annotations

import math

__all__ = ['beam_exponent']


def beam_exponent(beam_angle_rad: float) -> float:
    """Return the m of cos^m whose intensity at ``beam_angle_rad / 2`` off the axis is one half."""
    if not 0.0 < beam_angle_rad < math.pi:
        raise ValueError(f'beam angle {beam_angle_rad!r} rad is not inside (0, pi)')
    return math.log(0.5) / math.log(math.cos(beam_angle_rad / 2))

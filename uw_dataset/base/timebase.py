# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Integer-nanosecond sim time (thesis table 3.1: f_sim drives every stream), durations."""
from __future__ import annotations

import math
from functools import reduce

import numpy as np
from numpy.typing import NDArray

__all__ = ['NS_PER_S', 'stamps_ns', 'stamp_ns', 'step_of_stamp', 'decimation',
           'common_decimation', 'divides', 'format_duration']

NS_PER_S = 1_000_000_000


def stamps_ns(count: int, sim_hz: int) -> NDArray[np.int64]:
    """Stamps of the first ``count`` sim steps: round(k * 1e9 / sim_hz), exact in int64.

    Rounding is half up, done in integer arithmetic, so a stream decimated from
    the sim rate carries exactly the same stamps as the sim samples it took.
    """
    k = np.arange(count, dtype=np.int64)
    return (k * NS_PER_S + sim_hz // 2) // sim_hz


def stamp_ns(step: int, sim_hz: int) -> int:
    """Return the stamp of one sim step (the same integer rounding as :func:`stamps_ns`)."""
    return (int(step) * NS_PER_S + sim_hz // 2) // sim_hz


def step_of_stamp(stamp_ns: int, sim_hz: int) -> int:
    """Return the sim step nearest to a stamp: the inverse of :func:`stamp_ns` on its grid.

    Integer arithmetic (half up), exact for any stamp; a stamp off the grid maps to the
    nearest step (callers that need the grid compare ``stamp_ns(step) == stamp``).
    """
    return (int(stamp_ns) * int(sim_hz) + NS_PER_S // 2) // NS_PER_S


def decimation(sim_hz: int, rate_hz: float) -> int:
    """Sim steps per sample of a stream at ``rate_hz`` (validated integer ratio)."""
    return int(round(sim_hz / rate_hz))


def common_decimation(sim_hz: int, rates_hz: list[float]) -> int:
    """Sim steps between the samples every stream of ``rates_hz`` shares (gcd; 1 if none)."""
    return int(reduce(math.gcd, [decimation(sim_hz, r) for r in rates_hz] or [1]))


def divides(rate_hz: float, sim_hz: float) -> bool:
    """Whether ``sim_hz`` is an integer multiple (>= 1) of ``rate_hz`` (to 1e-9)."""
    ratio = sim_hz / rate_hz
    return round(ratio) >= 1 and abs(ratio - round(ratio)) <= 1e-9 * max(1.0, ratio)


def format_duration(seconds: float) -> str:
    """``75.0`` -> ``'1m15s'``; ``3725`` -> ``'1h02m'``; under a minute ``'42s'``."""
    seconds = max(0.0, float(seconds))
    if seconds < 60:
        return f'{seconds:.0f}s'
    if seconds < 3600:
        return f'{int(seconds // 60)}m{int(seconds % 60):02d}s'
    return f'{int(seconds // 3600)}h{int(seconds % 3600 // 60):02d}m'

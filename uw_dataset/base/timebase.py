# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Integer-nanosecond sim time (thesis table 3.1: f_sim drives every stream), durations."""
from __future__ import annotations

import math
import re
from functools import reduce

import numpy as np
from numpy.typing import NDArray

__all__ = ['NS_PER_S', 'DEFAULT_START_TIME', 'DEFAULT_START_TIME_NS', 'MAX_START_TIME_NS',
           'start_time_ns', 'iso_of_ns', 'stamps_ns', 'stamp_ns', 'step_of_stamp', 'decimation',
           'common_decimation', 'divides', 'format_duration']

NS_PER_S = 1_000_000_000

# The stamps a dataset is written with are sim time + ``sequence.start_time``: a real epoch
# date by default, so no stamp is 0 (0 is "latest" to tf2 and "unset" to many ROS nodes,
# and ROS 1's rosbag refuses it); ``start_time: 0`` gives the stamps from 0 of before.
DEFAULT_START_TIME = '2025-01-01T00:00:00Z'
DEFAULT_START_TIME_NS = 1_735_689_600 * NS_PER_S
# the latest start that leaves a week of sequence within int64 nanoseconds (year 2262)
MAX_START_TIME_NS = 2 ** 63 - 1 - 8 * 24 * 3600 * NS_PER_S


def start_time_ns(value: object) -> int:
    """Nanoseconds since the epoch of ``sequence.start_time``: an integer or an ISO date.

    An ISO date needs its time zone (``2025-01-01T00:00:00Z``, ``...+02:00``); YAML's own
    timestamps (unquoted dates) are accepted the same way. Whole nanoseconds only.

    Raises:
        ValueError: With the reason, for any other value.
    """
    import datetime as dt
    if isinstance(value, bool):
        raise ValueError(f'expected nanoseconds since the epoch or an ISO date, got {value!r}')
    if isinstance(value, int):
        ns = value
    else:
        fraction_ns = 0
        if isinstance(value, str):
            value, fraction_ns = _iso_date(value)
        if not isinstance(value, dt.datetime):
            raise ValueError('expected nanoseconds since the epoch or an ISO date with a time '
                             f'zone, got {value!r}')
        if value.tzinfo is None:
            raise ValueError(f'{value.isoformat()} has no time zone: add Z (UTC) or +hh:mm')
        epoch = dt.datetime(1970, 1, 1, tzinfo=dt.timezone.utc)
        delta = value - epoch
        ns = ((delta.days * 86400 + delta.seconds) * NS_PER_S
              + delta.microseconds * 1000 + fraction_ns)
    if not 0 <= ns <= MAX_START_TIME_NS:
        raise ValueError(f'{ns} ns is outside 0 .. {MAX_START_TIME_NS} (1970 to 2262)')
    return ns


_ISO_FRACTION = re.compile(r'^(?P<head>[^.]*T\d\d:\d\d:\d\d)\.(?P<digits>\d+)(?P<zone>.*)$')


def _iso_date(text: str) -> tuple[object, int]:
    """(datetime without the fraction, the fraction in ns) of an ISO date to the ns."""
    import datetime as dt
    text = text.strip()
    fraction_ns = 0
    match = _ISO_FRACTION.match(text)
    if match:
        digits = match['digits']
        if len(digits) > 9:
            raise ValueError(f'{text!r}: more than nine decimals (nanoseconds)')
        fraction_ns = int(digits.ljust(9, '0'))
        text = match['head'] + match['zone']
    try:
        return dt.datetime.fromisoformat(text), fraction_ns
    except ValueError:
        raise ValueError(f'not an ISO date: {text!r} (e.g. {DEFAULT_START_TIME})') from None


def iso_of_ns(ns: int) -> str:
    """``1735689600000000000`` -> ``'2025-01-01T00:00:00Z'`` (fractions to the ns)."""
    import datetime as dt
    seconds, rest = divmod(int(ns), NS_PER_S)
    text = dt.datetime.fromtimestamp(seconds, dt.timezone.utc).strftime('%Y-%m-%dT%H:%M:%S')
    return text + (f'.{rest:09d}'.rstrip('0') if rest else '') + 'Z'


def stamps_ns(count: int, sim_hz: int, first: int = 0) -> NDArray[np.int64]:
    """Stamps of ``count`` sim steps from step ``first``: round(k * 1e9 / sim_hz), exact in int64.

    Rounding is half up, done in integer arithmetic, so a stream decimated from
    the sim rate carries exactly the same stamps as the sim samples it took.
    """
    k = np.arange(first, first + count, dtype=np.int64)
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

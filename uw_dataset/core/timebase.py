# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Integer-nanosecond sim time (thesis table 3.1: f_sim drives every stream)."""
from __future__ import annotations

import numpy as np

__all__ = ['NS_PER_S', 'stamps_ns', 'decimation']

NS_PER_S = 1_000_000_000


def stamps_ns(count: int, sim_hz: int) -> np.ndarray:
    """Stamps of the first ``count`` sim steps: round(k * 1e9 / sim_hz), exact in int64.

    Rounding is half up, done in integer arithmetic, so a stream decimated from
    the sim rate carries exactly the same stamps as the sim samples it took.
    """
    k = np.arange(count, dtype=np.int64)
    return (k * NS_PER_S + sim_hz // 2) // sim_hz


def decimation(sim_hz: int, rate_hz: float) -> int:
    """Sim steps per sample of a stream at ``rate_hz`` (validated integer ratio)."""
    return int(round(sim_hz / rate_hz))

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A minimal progress bar on stderr (only drawn when stderr is a terminal)."""
from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ['ProgressBar']


class ProgressBar:
    """Callable progress(done, total) that redraws at most every 0.2 s."""

    def __init__(self, label: str, *, enabled: bool | None = None,
                 stream: TextIO | None = None) -> None:
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self._last = 0.0
        self._start = time.monotonic()
        self._drawn = False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if done < total and now - self._last < 0.2:
            return
        self._last = now
        frac = done / total if total else 1.0
        width = 30
        bar = '#' * int(frac * width)
        self.stream.write(f'\r{self.label} [{bar:<{width}}] {frac * 100:5.1f}% '
                          f'{now - self._start:6.1f} s')
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        """End the bar's line."""
        if self._drawn:
            self.stream.write('\n')
            self.stream.flush()
            self._drawn = False

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Progress on stderr: a redrawn bar on a terminal, plain lines in a log file.

``progress(done, total)`` is called by the stages; the first call sets the
baseline, so work already done (a resumed render starting at 9/19, or the
frame ``generate`` rendered to estimate the time) counts as done but not into
the speed behind the ETA.
"""
from __future__ import annotations

import sys
import time
from typing import TextIO

from uw_dataset.base.timebase import format_duration

__all__ = ['ProgressBar', 'format_duration']  # format_duration: from base.timebase


class ProgressBar:
    """Callable ``progress(done, total)``: items done of total, elapsed time and ETA.

    Args:
        label: What progresses ('render').
        unit: The items counted ('frames').
        enabled: False draws nothing; None (default) draws when ``stream`` is open.
        stream: Where to write (stderr).
        line_interval_s: Without a terminal, at most one line per this many seconds
            (0: a line per call; the last item is always reported).
    """

    def __init__(self, label: str, *, unit: str = 'items', enabled: bool | None = None,
                 stream: TextIO | None = None, line_interval_s: float = 0.0) -> None:
        self.label = label
        self.unit = unit
        self.stream = stream or sys.stderr
        self.enabled = True if enabled is None else enabled
        self.terminal = bool(getattr(self.stream, 'isatty', lambda: False)())
        self.line_interval_s = line_interval_s
        self._last = float('-inf')
        self._start = time.monotonic()
        self._baseline: int | None = None
        self._drawn = False

    def eta_s(self, done: int, total: int, now: float) -> float | None:
        """Seconds left at the speed since the first call; None before any speed is known."""
        gained = done - (self._baseline or 0)
        if gained <= 0:
            return None
        return (total - done) * (now - self._start) / gained

    def status(self, done: int, total: int, now: float) -> str:
        """``'12/37 frames (32.4%), 1m20s elapsed, ETA 2m47s'`` (kept work said once)."""
        frac = done / total if total else 1.0
        text = (f'{done}/{total} {self.unit} ({frac * 100:.1f}%), '
                f'{format_duration(now - self._start)} elapsed')
        eta = self.eta_s(done, total, now)
        if done < total:
            text += f', ETA {format_duration(eta)}' if eta is not None else ', ETA unknown'
        return text

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if self._baseline is None:
            self._baseline = done
            self._start = now
            if done and self.enabled:
                self._write_line(f'{self.label}: {done}/{total} {self.unit} already done')
        if not self.enabled:
            return
        if self.terminal:
            if done < total and now - self._last < 0.2:
                return
            self._last = now
            frac = done / total if total else 1.0
            width = 30
            bar = '#' * int(frac * width)
            self.stream.write(f'\r{self.label} [{bar:<{width}}] '
                              f'{self.status(done, total, now)}\x1b[K')
            self._drawn = True
            if done >= total:           # finished: end the line before anything else prints
                self.stream.write('\n')
                self._drawn = False
            self.stream.flush()
            return
        if done == self._baseline and done < total:
            return
        if done < total and now - self._last < self.line_interval_s:
            return
        self._last = now
        self._write_line(f'{self.label}: {self.status(done, total, now)}')

    def _write_line(self, text: str) -> None:
        if self._drawn:
            self.stream.write('\n')
            self._drawn = False
        self.stream.write(text + '\n')
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self._drawn:
            self.stream.write('\n')
            self.stream.flush()
            self._drawn = False

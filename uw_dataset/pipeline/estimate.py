# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""How long a render takes: the frames still to go times the measured seconds per frame."""
from __future__ import annotations

import dataclasses
import statistics
import sys
from pathlib import Path

from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.render.job import FrameRecord, RenderJob

__all__ = ['done_records', 'measure_text', 'print_estimate', 'estimate_text']


def done_records(layout: DatasetLayout) -> list[FrameRecord]:
    """Return the completion records of every finished frame (unreadable ones skipped)."""
    if not layout.frames_raw.is_dir():
        return []
    records = (FrameRecord.read(p) for p in sorted(layout.frames_raw.rglob('*.done.json')))
    return [r for r in records if r is not None]


def _measure(layout: DatasetLayout, job: RenderJob,
             blender: Path | None) -> tuple[list[int], list[float]]:
    """Frames still to render and the seconds per frame of those done.

    With none done yet, the first missing frame is rendered (and kept) to measure.
    """
    from uw_dataset.io.output import atomic_write_text
    from uw_dataset.pipeline.scene import run_blender_stage
    from uw_dataset.render.job import pending_frames
    todo = pending_frames(layout.frames_raw, job)
    seconds = [r.seconds for r in done_records(layout)]
    if not seconds and todo:
        probe = dataclasses.replace(job, shard=[todo[0], len(job.frames)])
        atomic_write_text(layout.probe_job, probe.to_json())
        run_blender_stage('render worker', 'worker', layout.probe_job, blender)
        layout.probe_job.unlink()
        seconds = [r.seconds for r in done_records(layout)]
        todo = todo[1:]
    return todo, seconds


def estimate_text(todo: int, frames: int, seconds: list[float], workers: int) -> str:
    """'36 of 37 frames to render x 9.10 s per frame (median of 1 measured) / 1 ...'."""
    from uw_dataset.base.timebase import format_duration
    per_frame = statistics.median(seconds) if seconds else 0.0
    total_s = todo * per_frame / max(workers, 1)
    rate = 3600.0 / per_frame if per_frame else 0.0
    return (f'{todo} of {frames} frames to render x {per_frame:.2f} s per frame '
            f'(median of {len(seconds)} measured) / {workers} worker(s) = '
            f'{total_s / 3600.0:.2f} h ({format_duration(total_s)}); {rate:.0f} frames/hour '
            'per worker')


def measure_text(layout: DatasetLayout, job: RenderJob, workers: int,
                 blender: Path | None) -> str:
    """Measure (rendering one frame if none is done) and say the estimate."""
    todo, seconds = _measure(layout, job, blender)
    return estimate_text(len(todo), len(job.frames), seconds, workers)


def print_estimate(layout: DatasetLayout, job: RenderJob, workers: int,
                   blender: Path | None) -> int:
    """``--dry-run``: print the estimate on stdout; returns 0 (no frame counted)."""
    sys.stdout.write(measure_text(layout, job, workers, blender) + '\n')
    return 0

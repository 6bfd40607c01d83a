# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``generate``: scenario -> simulate -> scene -> render -> EuRoC -> bag -> plots -> report.

A rerun on the same scenario resumes: the simulation and every rendered frame are
kept; another scenario's dataset is replaced only with ``overwrite``.
"""
from __future__ import annotations

import logging
from pathlib import Path

from uw_dataset.errors import DatasetError, OutputError
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.render import Progress, RenderOptions

__all__ = ['generate', 'STEPS']

LOG = logging.getLogger(__name__)
STEPS = ('simulate', 'scene', 'render', 'bag', 'plots', 'report')


def _rendered_frames(layout: DatasetLayout) -> int:
    """Frames with a completion record."""
    from uw_dataset.pipeline.estimate import done_records
    return len(done_records(layout))


def generate(scenario_path: Path, out: Path, options: RenderOptions, *,
             progress: Progress = lambda done, total: None) -> Path:
    """Run every stage; returns the report. DatasetError if a validation check fails."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.pipeline.bag import bag
    from uw_dataset.pipeline.plots import plot
    from uw_dataset.pipeline.render import render
    from uw_dataset.pipeline.report import write_report
    from uw_dataset.pipeline.scene import check_blender, ensure_scene
    from uw_dataset.pipeline.simulate import holds_simulation_of, load_simulated, simulate
    from uw_dataset.pipeline.validate import validate_dataset

    layout = DatasetLayout(out)
    options.settings(0)                     # bad settings fail before anything is written
    check_blender(options.blender)
    wanted = load_scenario(scenario_path)   # a bad scenario fails here, before any output

    def step(i: int) -> None:
        LOG.info('generate: step %d/%d: %s', i + 1, len(STEPS), STEPS[i])

    step(0)
    if not options.overwrite and holds_simulation_of(out, wanted):
        LOG.info('generate: resuming %s: its simulation is of this scenario (kept); %d '
                 'rendered frames are kept', out, _rendered_frames(layout))
    else:
        if layout.resolved.exists() and not options.overwrite:
            raise OutputError(f'{out}: holds a dataset of another scenario '
                              f'({_rendered_frames(layout)} rendered frames); pass '
                              '--overwrite to replace it and discard them, or choose another -o')
        simulate(scenario_path, out, overwrite=options.overwrite)
    scenario = load_simulated(out)
    step(1)
    ensure_scene(scenario, out, options.blender, overwrite=options.overwrite)
    step(2)
    render(out, options, progress=progress, announce=True)
    step(3)
    bag(out, overwrite=True)
    step(4)
    for path in plot(out):
        LOG.info('wrote %s', path)
    step(5)
    checks = validate_dataset(out)
    path = write_report(out, scenario, checks)
    LOG.info('generate: dataset in %s, report %s', out, path)
    failed = [c for c in checks if not c.ok]
    if failed:
        raise DatasetError(f'{out}: {len(failed)} validation checks failed (see {path})')
    return path

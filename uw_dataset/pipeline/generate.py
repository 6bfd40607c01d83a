# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``generate``: scenario -> simulate -> scene -> render -> EuRoC -> bag -> plots -> report.

A rerun on the same scenario resumes: the simulation and every rendered frame are
kept; another scenario's dataset is replaced only with ``overwrite``. With
``variants`` (pipeline/variants.py) the same run is then rendered once more per
condition into ``OUT/variants/<name>/``.
"""
from __future__ import annotations

import copy
import logging
from pathlib import Path

from uw_dataset.config.scenario import Scenario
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


def _step(i: int, where: str = '') -> None:
    LOG.info('generate%s: step %d/%d: %s', where, i + 1, len(STEPS), STEPS[i])


def _simulated(scenario_path: Path, out: Path, wanted: Scenario, overwrite: bool) -> None:
    """Simulate into ``out`` unless it holds this scenario's simulation already."""
    from uw_dataset.pipeline.simulate import holds_simulation_of, simulate
    layout = DatasetLayout(out)
    if not overwrite and holds_simulation_of(out, wanted):
        LOG.info('generate: resuming %s: its simulation is of this scenario (kept); %d '
                 'rendered frames are kept', out, _rendered_frames(layout))
        return
    if layout.resolved.exists() and not overwrite:
        raise OutputError(f'{out}: holds a dataset of another scenario '
                          f'({_rendered_frames(layout)} rendered frames); pass --overwrite '
                          'to replace it and discard them, or choose another -o')
    simulate(scenario_path, out, overwrite=overwrite)


def _render_and_report(out: Path, scenario: Scenario, options: RenderOptions,
                       progress: Progress, where: str = '') -> Path:
    """Run the stages after the simulation; returns the report. DatasetError on failed checks."""
    from uw_dataset.pipeline.bag import bag
    from uw_dataset.pipeline.plots import plot
    from uw_dataset.pipeline.render import render
    from uw_dataset.pipeline.report import write_report
    from uw_dataset.pipeline.scene import ensure_scene
    from uw_dataset.pipeline.validate import validate_dataset
    _step(1, where)
    ensure_scene(scenario, out, options.blender, overwrite=options.overwrite)
    _step(2, where)
    render(out, options, progress=progress, announce=not where)
    _step(3, where)
    bag(out, overwrite=True)
    _step(4, where)
    for path in plot(out):
        LOG.info('wrote %s', path)
    _step(5, where)
    checks = validate_dataset(out)
    path = write_report(out, scenario, checks)
    LOG.info('generate%s: dataset in %s, report %s', where, out, path)
    failed = [c for c in checks if not c.ok]
    if failed:
        raise DatasetError(f'{out}: {len(failed)} validation checks failed (see {path})')
    return path


def _variant(out: Path, scenario_path: Path, name: str, document: dict, base: Scenario,
             options: RenderOptions, progress: Progress) -> Path:
    """Render the run of ``out`` under one variant's conditions in OUT/variants/<name>."""
    from uw_dataset.config.scenario import (dump_scenario_yaml, load_resolved_scenario,
                                            parse_scenario)
    from uw_dataset.io.output import atomic_write_text
    from uw_dataset.pipeline.variants import link_simulation, link_world
    layout = DatasetLayout(out)
    target = DatasetLayout(layout.variant(name))
    scenario = parse_scenario(copy.deepcopy(document), str(scenario_path))
    text = dump_scenario_yaml(scenario)
    if target.resolved.exists() and target.resolved.read_text() != text and \
            not options.overwrite:
        raise OutputError(f'{target.root}: holds a variant of another scenario; pass '
                          '--overwrite to replace it')
    target.root.mkdir(parents=True, exist_ok=True)
    count = link_simulation(layout, target, base)
    atomic_write_text(target.resolved, text)
    LOG.info('generate [%s]: %d simulation files linked from %s', name, count, out)
    loaded = load_resolved_scenario(target.resolved)
    report = _render_and_report(target.root, loaded, options, progress, f' [{name}]')
    link_world(layout, target)
    return report


def _check_fits(scenario: Scenario, out: Path, variants: int, force: bool) -> None:
    """Refuse a run whose simulation and renders (each variant's too) will not fit."""
    from uw_dataset.pipeline.preflight import Estimate, check_fits, estimate_render
    from uw_dataset.pipeline.preflight import estimate_simulation
    images = estimate_render(scenario, export=True)
    renders = Estimate(images.disk_bytes * (1 + variants), 0.0,
                       f'{images.what} x {1 + variants} water/condition variant(s)')
    check_fits(estimate_simulation(scenario) + renders, out, 'generate', force=force)


def generate(scenario_path: Path, out: Path, options: RenderOptions, *,
             progress: Progress = lambda done, total: None,
             variants: list[str] | None = None) -> Path:
    """Run every stage (then every variant); returns the report of OUT.

    DatasetError if a validation check fails.
    """
    from uw_dataset.config.scenario import load_scenario, load_yaml_file, parse_scenario
    from uw_dataset.pipeline.scene import check_blender
    from uw_dataset.pipeline.simulate import load_simulated
    from uw_dataset.pipeline.variants import parse_variants, variant_documents

    options.settings(0)                     # bad settings fail before anything is written
    axes = parse_variants(variants)
    check_blender(options.blender)
    wanted = load_scenario(scenario_path)   # a bad scenario fails here, before any output
    document = load_yaml_file(scenario_path)
    assert isinstance(document, dict)       # load_scenario accepted it
    documents = variant_documents(document, axes) if axes else []
    for name, document in documents:        # a bad variant fails here too
        parse_scenario(copy.deepcopy(document), f'{scenario_path} (variant {name})')
    _check_fits(wanted, out, len(documents), options.force)
    _step(0)
    _simulated(scenario_path, out, wanted, options.overwrite)
    scenario = load_simulated(out)
    path = _render_and_report(out, scenario, options, progress)
    for name, document in documents:
        _variant(out, scenario_path, name, document, scenario, options, progress)
    return path

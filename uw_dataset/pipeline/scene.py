# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``scene``: build the scenario's underwater world into ``OUT/scene/`` with Blender.

The world runs in its own process (docs/design.md, section 7): render/scene_builder.py,
through render/launch.py. ``OUT/scene/scene.json`` records the SHA-256 of what the
scene was built from (scene section, seed, vehicle paths); a later run with other
inputs refuses to replace it unless told to (``--overwrite``).
"""
from __future__ import annotations

import importlib.util
import logging
import os
from pathlib import Path
from typing import Any

from uw_dataset.config.scenario import Scenario
from uw_dataset.errors import ConfigError, OutputError, UwDatasetError
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.render.job import SceneJob, fingerprint, parse_line

__all__ = ['check_blender', 'scene_fingerprint', 'ensure_scene', 'build_scene_of',
           'run_blender_stage']

LOG = logging.getLogger(__name__)


def check_blender(blender: Path | None) -> None:
    """Raise ConfigError unless bpy imports here or ``blender`` is an executable."""
    if blender is None and importlib.util.find_spec('bpy') is None:
        raise ConfigError('no bpy and no Blender binary: pip install "uw_dataset[render]" '
                          '(the bpy 5.0.1 wheel, Python 3.11) or pass --blender PATH '
                          '(a Blender 4.2+ from https://www.blender.org/download/)')
    if blender is not None and not (Path(blender).is_file() and os.access(blender, os.X_OK)):
        raise ConfigError(f'--blender {blender}: not an executable file')


def run_blender_stage(what: str, module: str, job_path: Path, blender: Path | None,
                      on_line: Any = lambda line: None) -> None:
    """Run a Blender-side module; its failure as ConfigError (bad job) or UwDatasetError."""
    from uw_dataset.render.launch import BlenderFailed, run_blender
    try:
        run_blender(module, job_path, blender, on_line)
    except BlenderFailed as exc:
        raise (ConfigError if exc.code == 2 else UwDatasetError)(f'{what}: {exc}') from None


def _scene_inputs(scenario: Scenario) -> dict[str, Any]:
    from uw_dataset.config.scene import scene_to_dict
    seed = scenario.scene.seed if scenario.scene.seed is not None else scenario.seed
    paths = [[list(w.pose[:3]) for w in spec.waypoints.poses] for spec in scenario.vehicles]
    scene = scene_to_dict(scenario.scene)
    scene.pop('marine_snow', None)      # placed per frame by the render, not in the world
    scene.pop('conditions', None)       # its water is in scene['water']
    return {'scene': scene, 'seed': int(seed), 'paths': paths}


def scene_fingerprint(scenario: Scenario) -> str:
    """SHA-256 of everything the scene is built from."""
    return fingerprint(_scene_inputs(scenario))


def _build(scenario: Scenario, layout: DatasetLayout, blender: Path | None) -> dict[str, Any]:
    from uw_dataset.io.markers import write_markers_csv, write_platform_texture
    from uw_dataset.io.output import atomic_write_json, atomic_write_text

    layout.scene.mkdir(parents=True, exist_ok=True)
    inputs = _scene_inputs(scenario)
    textures = {p.name: str(write_platform_texture(layout.platform_texture(p.name), p)
                            .resolve()) for p in scenario.scene.markers}
    write_markers_csv(layout.markers, scenario.scene.markers)
    job = SceneJob(**inputs, textures=textures, output_dir=str(layout.scene.resolve()))
    atomic_write_text(layout.scene_job, job.to_json())
    stats: dict[str, Any] = {}

    def on_line(line: str) -> None:
        parsed = parse_line(line)
        if parsed is not None and parsed.event == 'scene':
            stats.update(parsed.fields)

    check_blender(blender)
    water = inputs['scene'].get('water') or {}
    if water.get('field'):                  # the medium exactly, beside the world it fills
        from uw_dataset.world.water_field import field_record
        atomic_write_json(layout.water, field_record(water, inputs['seed']))
    else:
        layout.water.unlink(missing_ok=True)
    run_blender_stage('scene builder', 'scene_builder', layout.scene_job, blender, on_line)
    record = {'fingerprint': fingerprint(inputs), 'seed': inputs['seed'], **stats}
    atomic_write_json(layout.scene_record, record)
    return record


def _scene_record(layout: DatasetLayout) -> dict[str, Any] | None:
    import json
    try:
        record = json.loads(layout.scene_record.read_text())
    except (OSError, ValueError):
        return None
    return record if all(f.exists() for f in layout.scene_files) else None


def ensure_scene(scenario: Scenario, out: Path, blender: Path | None, *,
                 overwrite: bool = False) -> dict[str, Any]:
    """Build ``OUT/scene`` unless it already holds this scenario's scene; returns its record."""
    layout = DatasetLayout(out)
    record = _scene_record(layout)
    if record is not None and record.get('fingerprint') == scene_fingerprint(scenario):
        return record
    if record is not None and not overwrite:
        raise OutputError(f'{layout.scene}: holds the scene of another scenario (scene '
                          'section, seed or waypoints differ); pass --overwrite to rebuild it')
    return _build(scenario, layout, blender)


def build_scene_of(scenario_path: Path, out: Path, *, blender: Path | None,
                   overwrite: bool) -> dict[str, Any]:
    """``uw-dataset scene``: (re)build OUT/scene/ from a scenario file; returns its record."""
    from uw_dataset.config.scenario import load_resolved_scenario, load_scenario
    layout = DatasetLayout(out)
    scenario = load_scenario(scenario_path)
    check_blender(blender)
    if layout.root.exists() and not layout.root.is_dir():
        raise OutputError(f'{out}: exists and is not a folder')
    if layout.root.exists() and any(layout.root.iterdir()) and not layout.resolved.exists() \
            and not layout.scene.exists():
        raise OutputError(f'{out}: folder is not empty and holds no dataset; refusing to '
                          'write into it')
    if layout.resolved.exists():
        existing = load_resolved_scenario(layout.resolved)
        if scene_fingerprint(existing) != scene_fingerprint(scenario) and not overwrite:
            raise OutputError(f'{out}: holds a dataset of another scenario; its scene would '
                              'not match it (pass --overwrite to build it anyway)')
    record = _scene_record(layout)
    if record is not None and record.get('fingerprint') != scene_fingerprint(scenario) \
            and not overwrite:
        raise OutputError(f'{layout.scene}: holds the scene of another scenario; pass '
                          '--overwrite to replace it')
    record = _build(scenario, layout, blender)
    LOG.info('scene: %d objects, %d triangles in %s (%.1f s)', record.get('objects', 0),
             record.get('triangles', 0), layout.scene, record.get('total_s', 0.0))
    return record

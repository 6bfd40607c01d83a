# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Condition variants: the same run rendered under other conditions (``generate --variants``).

``--variants water=clear,thesis,turbid`` renders the simulated sequence once more
per value into ``OUT/variants/<axis>-<value>/``: the trajectory, the IMU, pressure and
ground-truth files and the TUM/thesis CSVs are hard links to OUT's (one copy on disk,
byte-identical by construction), the scenario differs only in that axis, and the
world (same layout seed), the frames, the bag and the report are the variant's own.
Several ``--variants`` options combine (every combination is rendered).

An axis is a function that edits the scenario document: :data:`AXES`: ``water``
(a water preset) and ``conditions`` (a ``scene.conditions`` preset: water and marine
snow, replacing the scenario's own). A new condition (the lamps) is one more entry.
"""
from __future__ import annotations

import copy
import itertools
import logging
import os
from pathlib import Path
from typing import Any, Callable

from uw_dataset.config.scenario import Scenario
from uw_dataset.errors import ConfigError, OutputError
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['AXES', 'parse_variants', 'variant_documents', 'link_simulation', 'link_world',
           'Variant', 'variant_folders']

LOG = logging.getLogger(__name__)


def _water(doc: dict[str, Any], value: str) -> None:
    from uw_dataset.config.scene import WATER_PRESETS
    if value not in WATER_PRESETS:
        raise ConfigError(f'--variants water={value}: unknown water preset (known: '
                          f'{", ".join(WATER_PRESETS)})')
    doc.setdefault('scene', {})['water'] = {'preset': value}


def _conditions(doc: dict[str, Any], value: str) -> None:
    """Set the conditions preset, which replaces the scenario's own water and marine snow."""
    from uw_dataset.config.scene import CONDITIONS
    if value not in CONDITIONS:
        raise ConfigError(f'--variants conditions={value}: unknown conditions (known: '
                          f'{", ".join(CONDITIONS)})')
    scene = doc.setdefault('scene', {})
    scene.pop('water', None)
    scene.pop('marine_snow', None)
    scene['conditions'] = value


AXES: dict[str, Callable[[dict[str, Any], str], None]] = {'water': _water,
                                                          'conditions': _conditions}
Variant = tuple[str, dict[str, Any]]        # (folder name, scenario document)


def parse_variants(specs: list[str] | None) -> list[tuple[str, list[str]]]:
    """``['water=clear,turbid']`` -> ``[('water', ['clear', 'turbid'])]``."""
    axes: list[tuple[str, list[str]]] = []
    for spec in specs or []:
        axis, sep, values = spec.partition('=')
        names = [v.strip() for v in values.split(',') if v.strip()]
        if not sep or axis not in AXES or not names:
            raise ConfigError(f'--variants {spec}: expected AXIS=V1,V2,... with AXIS one of '
                              f'{", ".join(AXES)}')
        if any(a == axis for a, _ in axes):
            raise ConfigError(f'--variants {spec}: axis {axis} given twice')
        axes.append((axis, names))
    return axes


def variant_documents(document: dict[str, Any], axes: list[tuple[str, list[str]]]
                      ) -> list[Variant]:
    """Every combination of the axes' values applied to the scenario document."""
    out = []
    for combination in itertools.product(*[[(axis, v) for v in values] for axis, values in axes]):
        doc = copy.deepcopy(document)
        for axis, value in combination:
            AXES[axis](doc, value)
        out.append(('_'.join(f'{axis}-{value}' for axis, value in combination), doc))
    return out


def variant_folders(out: Path) -> list[tuple[str, Path]]:
    """Return ``('base', OUT)`` and (name, folder) of every variant of OUT, by name."""
    layout = DatasetLayout(out)
    parent = layout.variant('x').parent
    names = sorted(p.name for p in parent.iterdir() if p.is_dir()) if parent.is_dir() else []
    return [('base', layout.root)] + [(name, layout.variant(name)) for name in names]


def _link(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    if dst.exists() or dst.is_symlink():
        if os.path.samefile(src, dst):
            return
        dst.unlink()
    os.link(src, dst)


def link_simulation(source: DatasetLayout, target: DatasetLayout, scenario: Scenario) -> int:
    """Hard-link the simulation's files of ``source`` into ``target``; returns the count.

    The resolved scenario is not linked (the variant's differs); image folders that
    a render of ``source`` added are not either (the variant renders its own).
    """
    files = [source.summary]
    for index, spec in enumerate(scenario.vehicles):
        files += [source.trajectory(spec.id, index), source.events(spec.id, index)]
    cameras = {c.name for s in scenario.vehicles for c in s.sensors.cameras}
    for folder in [source.tum_dir, source.thesis_dir] + [source.mav(s.id)
                                                         for s in scenario.vehicles]:
        files += [p for p in sorted(folder.rglob('*')) if p.is_file()
                  and not _is_rendered(p.relative_to(folder), cameras)]
    for path in files:
        if not path.exists():
            raise OutputError(f'{path}: missing; simulate {source.root} first')
        _link(path, target.root / path.relative_to(source.root))
    return len(files)


def link_world(source: DatasetLayout, target: DatasetLayout) -> int:
    """Replace the variant's world geometry files by links to OUT's where byte-equal.

    The scene builder writes them again for each variant (its water lives in the
    .blend, which differs); the mesh, the object list and the markers do not.
    """
    import filecmp
    linked = 0
    for ours, theirs in zip(source.scene_files[1:], target.scene_files[1:]):
        if ours.exists() and theirs.exists() and not os.path.samefile(ours, theirs) and \
                filecmp.cmp(ours, theirs, shallow=False):
            temporary = theirs.with_name(f'.{theirs.name}.link-{os.getpid()}')
            os.link(ours, temporary)
            os.replace(temporary, theirs)
            linked += 1
    return linked


def _is_rendered(relative: Path, cameras: set[str]) -> bool:
    """Whether a file of a vehicle folder is a render's: an image, or an image folder's."""
    from uw_dataset.pipeline.export import IMAGE_FOLDERS, SNOW_FOLDERS
    parts = relative.parts
    if len(parts) >= 2 and parts[0] in cameras and parts[1] == 'data':
        return True
    return any(parts[0] == f'{cam}{suffix}' for cam in cameras
               for suffix in (*IMAGE_FOLDERS, *SNOW_FOLDERS) if suffix)

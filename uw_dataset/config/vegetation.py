# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``scene.vegetation``: seagrass and kelp patches on the sand (world/vegetation.py).

A list of entries; each has a ``kind`` (seagrass, kelp) whose defaults
(world/vegetation.py ``VEGETATION_KINDS``) any key overrides: ``patches`` (how many
patches), ``spread_m`` (patch centres within this of a waypoint path) or
``centers_m`` (the patch centres, [x, y] each, instead),
``patch_radius_m``, ``blades_per_m2``, ``height_m`` and ``width_m`` ranges, the rest
``lean_deg`` and the sway (``sway_deg``, ``period_s``, ``wavelength_m`` of the wave
running over the meadow towards ``heading_deg``), ``seed`` (default: the layout seed).
"""
from __future__ import annotations

import dataclasses
import math

from uw_dataset.config.reader import Section

__all__ = ['VegetationConfig', 'MAX_BLADES', 'parse_vegetation']

# every blade is an instance (a few bytes in Blender): a bound that keeps a typo (a density
# of 3e5 in a 3 m patch) from building millions
MAX_BLADES = 200000


@dataclasses.dataclass(frozen=True)
class VegetationConfig:
    """One vegetation entry, resolved."""

    kind: str
    patches: int
    spread_m: float
    centers_m: tuple[tuple[float, ...], ...] | None
    patch_radius_m: tuple[float, ...]
    blades_per_m2: float
    height_m: tuple[float, ...]
    width_m: tuple[float, ...]
    lean_deg: float
    sway_deg: float
    period_s: float
    wavelength_m: float
    heading_deg: float
    seed: int | None


def _centers(sec: Section) -> tuple[tuple[float, ...], ...] | None:
    """Read the optional explicit patch centres (then ``patches`` is their number)."""
    if not sec.has('centers_m'):
        return None
    raw = sec.raw('centers_m', None, kind='list')
    if not isinstance(raw, list) or not 1 <= len(raw) <= 1000:
        raise sec.error(f'expected a list of 1 to 1000 [x, y] centres, got {raw!r}',
                        'centers_m')
    if sec.has('patches') and sec.raw('patches') != len(raw):
        raise sec.error(f'{len(raw)} centers_m given but patches is {sec.raw("patches")!r}',
                        'patches')
    return tuple(sec.check_vector(c, f'{sec.field("centers_m")}[{i}]', 2)
                 for i, c in enumerate(raw))


def _entry(sec: Section) -> VegetationConfig:
    from uw_dataset.world.vegetation import VEGETATION_KINDS
    kind = sec.string('kind', choices=list(VEGETATION_KINDS))
    base = VEGETATION_KINDS[kind]
    centers = _centers(sec)
    patches = sec.integer('patches', 4 if centers is None else len(centers), minimum=1,
                          maximum=1000)
    entry = VegetationConfig(
        kind=kind, patches=patches, centers_m=centers,
        spread_m=sec.number('spread_m', 5.0, minimum=0.0, maximum=1000.0),
        patch_radius_m=sec.size_range('patch_radius_m', base['patch_radius_m'], 50.0),
        blades_per_m2=sec.number('blades_per_m2', base['blades_per_m2'], minimum=0.0,
                                 maximum=5000.0),
        height_m=sec.size_range('height_m', base['height_m'], 30.0),
        width_m=sec.size_range('width_m', base['width_m'], 2.0),
        lean_deg=sec.number('lean_deg', base['lean_deg'], minimum=0.0, maximum=45.0),
        sway_deg=sec.number('sway_deg', base['sway_deg'], minimum=0.0, maximum=45.0),
        period_s=sec.number('period_s', base['period_s'], exclusive_minimum=0.0),
        wavelength_m=sec.number('wavelength_m', base['wavelength_m'], exclusive_minimum=0.0),
        heading_deg=sec.number('heading_deg', 0.0), seed=sec.optional_seed())
    expected = entry.patches * entry.blades_per_m2 * math.pi * entry.patch_radius_m[1] ** 2
    if expected > MAX_BLADES:
        raise sec.error(f'up to {expected:.0f} blades (patches x blades_per_m2 x pi '
                        f'patch_radius_m^2) exceed {MAX_BLADES}', 'blades_per_m2')
    sec.finish()
    return entry


def parse_vegetation(sec: Section, key: str = 'vegetation') -> tuple[VegetationConfig, ...]:
    """Read the list ``key`` of ``sec`` (absent: no vegetation)."""
    raw = sec.raw(key, [], kind='list')
    if not isinstance(raw, list):
        raise sec.error(f'expected a list of vegetation patches, got {raw!r}', key)
    return tuple(_entry(Section(item, f'{sec.field(key)}[{i}]', sec.source))
                 for i, item in enumerate(raw))

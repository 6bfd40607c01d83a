# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ``scene:`` section of the scenario: the underwater world the cameras see.

Everything is optional; an absent ``scene:`` gives the default world: the
procedural terrain on the thesis scale (191 m x 161 m x 17.5 m, thesis 5.4.1)
with a sand zone in the middle third, rock slopes and cliffs in the east third
and a boulder field with arches in the west third, a pipeline crossing all
three (thesis table 5.1 assets), the thesis water (table 5.2), no markers.

* ``seed``: layout seed (default: the scenario seed).
* ``terrain``: ``kind`` procedural | mesh | none; extent ``size_m`` [x, y],
  ``height_m``, ``center_m``; grid ``resolution_m`` with finer
  ``detail_resolution_m`` tiles within ``detail_radius_m`` of any waypoint path
  (``tile_m`` squares); counts of ``boulders``, ``pillars``, ``arches``.
  ``mesh``: ``path`` (OBJ, PLY, glTF/GLB, FBX; relative to the scenario file),
  ``scale`` [sx, sy, sz] (thesis 5.4.1: 0.302147, 0.268642, 0.302147),
  OBJ/PLY coordinates are taken as written (z up), glTF is converted from its
  y-up convention by Blender's importer;
  ``rotation_rpy_rad``, ``translation_m``, ``merge_distance_m`` (weld, 5.4.2).
* ``sand_rock_threshold``: n_z above which a surface is sand (thesis 5.4.5).
* ``pipeline``: ``enabled``; ``start`` [x, y, yaw]; ``runs``: number of 3 m
  pipes per straight run; ``turns``: left/right 90 degree bends between runs;
  ``support_height_m`` (thesis: 2 m pillars).
* ``markers``: ArUco platforms. A platform is a square plate of ``size_m`` in
  its local x-y plane (normal +z) at ``pose`` ([x, y, z, roll, pitch, yaw],
  world frame, m and rad, R = Rz Ry Rx), carrying a 2 x 2 grid of markers of
  ``marker_size_m`` from an OpenCV ArUco dictionary.
* ``water``: ``preset`` (thesis, clear, coastal, turbid) and any of ``color``,
  ``density``, ``anisotropy``, ``absorption_color`` (Principled Volume inputs);
  ``field``: a turbidity field (world/water_field.py) of ``plumes`` (``amplitude``,
  ``scale_m``, ``waves``, ``seed``), a nepheloid ``layer`` (``density``,
  ``height_m``, ``floor_z_m``, ``color``) and sediment ``clouds`` (a list of
  ``center_m``, ``radius_m``, ``density``, ``color``).
* ``uniform_light``: ``strength`` of the white world light of the B images.
* ``marine_snow``: lit 3D particles in the water of the A images (render/snow.py;
  absent or ``density_per_m3: 0``: none): ``density_per_m3``, ``radius_m``
  [smallest, largest] with ``size_exponent`` k (n(r) ~ r^-k), ``flake_fraction``
  (oblate flakes; the others aggregates), ``sinking_m_s`` and ``current_m_s`` (the
  drift), ``turbulence_m`` and ``turbulence_period_s`` (a bounded wobble),
  ``range_m`` (particles are placed this far from a camera), ``color``,
  ``translucency``, ``first_hit_depth`` (also export the depth including the
  particles, type I), ``seed`` (default: the layout seed).
* ``growth``: marine growth (world/growth.py): barnacles on the objects of the kinds
  ``on`` (``barnacles_per_m2``, ``barnacle_radius_m``) and an algae film over
  ``algae_cover`` of their materials; ``seed`` (default: the layout seed).
* ``vegetation``: seagrass and kelp patches on the sand, swaying with the stamp
  (config/vegetation.py, world/vegetation.py); needs the procedural terrain.
* ``conditions``: a preset of :data:`CONDITIONS` (clear, thesis, murky, snowfall,
  blizzard) giving the water preset and the marine snow; keys given under
  ``water`` and ``marine_snow`` override it.
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import Any

from uw_dataset.config.mesh_header import check_ply_header
from uw_dataset.config.reader import REQUIRED, Section
from uw_dataset.config.vegetation import VegetationConfig, parse_vegetation

__all__ = ['MarkerPlatform', 'SceneConfig', 'TerrainConfig', 'TerrainMesh', 'PipelineConfig',
           'WaterConfig', 'WaterFieldConfig', 'PlumesConfig', 'LayerConfig', 'CloudConfig',
           'MarineSnowConfig', 'GrowthConfig', 'parse_scene', 'scene_to_dict',
           'ARUCO_DICTIONARIES',
           'WATER_PRESETS', 'CONDITIONS', 'MESH_SUFFIXES']

ARUCO_DICTIONARIES = ('DICT_4X4_50', 'DICT_4X4_100', 'DICT_5X5_50', 'DICT_5X5_100',
                      'DICT_6X6_50', 'DICT_6X6_250', 'DICT_ARUCO_ORIGINAL')
MESH_SUFFIXES = ('.obj', '.ply', '.gltf', '.glb', '.fbx')
MAX_MESH_BYTES = 2 * 2 ** 30       # a terrain mesh file (docs/reliability.md)

# Principled Volume settings of the world. thesis = table 5.2 (Trondheim fjord at
# 90 m); the others are ours: clear ocean water, green coastal water, a turbid harbour.
WATER_PRESETS: dict[str, dict[str, tuple[float, ...] | float]] = {
    'thesis': {'color': (0.014061, 0.146473, 0.34509), 'density': 0.125, 'anisotropy': 0.8,
               'absorption_color': (0.0, 0.394458, 1.0)},
    'clear': {'color': (0.05, 0.35, 0.6), 'density': 0.04, 'anisotropy': 0.9,
              'absorption_color': (0.05, 0.5, 1.0)},
    'coastal': {'color': (0.04, 0.2, 0.16), 'density': 0.25, 'anisotropy': 0.8,
                'absorption_color': (0.1, 0.7, 0.45)},
    'turbid': {'color': (0.16, 0.17, 0.12), 'density': 0.6, 'anisotropy': 0.6,
               'absorption_color': (0.35, 0.45, 0.3)},
}


# scene.conditions: a water preset, marine snow settings (unset keys: the defaults of
# scene.marine_snow) and a turbidity field (scene.water.field, used where none is given).
# Marine snow abundance in the sea spans ~1 to 10^4 aggregates per m^3 above 0.5 mm;
# these are visual grades, from a few glints to a storm.
CONDITIONS: dict[str, dict[str, Any]] = {
    'clear': {'water': 'clear', 'marine_snow': {}},
    'thesis': {'water': 'thesis', 'marine_snow': {}},
    'murky': {'water': 'turbid', 'marine_snow': {'density_per_m3': 150.0,
                                                 'radius_m': (0.0003, 0.002)},
              'water_field': {'layer': {'density': 0.4, 'height_m': 1.0}}},
    'snowfall': {'water': 'thesis', 'marine_snow': {'density_per_m3': 200.0,
                                                    'radius_m': (0.0003, 0.003)}},
    'blizzard': {'water': 'thesis', 'marine_snow': {'density_per_m3': 2000.0,
                                                    'radius_m': (0.0003, 0.005),
                                                    'size_exponent': 2.5}},
}


@dataclasses.dataclass(frozen=True)
class MarkerPlatform:
    """One ArUco platform, or (``pattern: checkerboard``) a calibration checkerboard.

    A checkerboard has ``inner_corners`` [columns, rows] inner corners of squares
    ``square_m`` wide, centred on the plate (OpenCV's and Kalibr's convention).
    """

    name: str
    dictionary: str
    ids: tuple[int, ...]
    pose: tuple[float, ...]
    size_m: float
    marker_size_m: float
    pattern: str = 'aruco'
    inner_corners: tuple[int, int] = (9, 6)
    square_m: float = 0.0


@dataclasses.dataclass(frozen=True)
class TerrainMesh:
    """A user's photogrammetry mesh used instead of the procedural terrain."""

    path: str
    scale: tuple[float, ...]
    rotation_rpy_rad: tuple[float, ...]
    translation_m: tuple[float, ...]
    merge_distance_m: float


@dataclasses.dataclass(frozen=True)
class TerrainConfig:
    """The seafloor."""

    kind: str
    size_m: tuple[float, ...]
    height_m: float
    center_m: tuple[float, ...]
    resolution_m: float
    detail_resolution_m: float
    detail_radius_m: float
    tile_m: float
    boulders: int
    pillars: int
    arches: int
    mesh: TerrainMesh | None


@dataclasses.dataclass(frozen=True)
class PipelineConfig:
    """A pipeline of 3 m pipes joined by 90 degree bends."""

    enabled: bool
    start: tuple[float, ...]
    runs: tuple[int, ...]
    turns: tuple[str, ...]
    support_height_m: float


@dataclasses.dataclass(frozen=True)
class PlumesConfig:
    """Density plumes: seeded plane waves (world/water_field.py)."""

    amplitude: float
    scale_m: float
    waves: int
    seed: int | None


@dataclasses.dataclass(frozen=True)
class LayerConfig:
    """A nepheloid layer: extra density decaying with height above ``floor_z_m``."""

    density: float
    height_m: float
    floor_z_m: float
    color: tuple[float, ...]


@dataclasses.dataclass(frozen=True)
class CloudConfig:
    """A sediment cloud: a Gaussian blob of density."""

    center_m: tuple[float, ...]
    radius_m: float
    density: float
    color: tuple[float, ...]


@dataclasses.dataclass(frozen=True)
class WaterFieldConfig:
    """Where the water is not uniform: plumes, a layer above the floor, clouds."""

    plumes: PlumesConfig | None
    layer: LayerConfig | None
    clouds: tuple[CloudConfig, ...]


@dataclasses.dataclass(frozen=True)
class WaterConfig:
    """The world volume."""

    preset: str
    color: tuple[float, ...]
    density: float
    anisotropy: float
    absorption_color: tuple[float, ...]
    field: WaterFieldConfig | None = None


@dataclasses.dataclass(frozen=True)
class MarineSnowConfig:
    """Marine snow particles (render/snow.py says how they are placed)."""

    density_per_m3: float
    radius_m: tuple[float, ...]
    size_exponent: float
    flake_fraction: float
    sinking_m_s: float
    current_m_s: tuple[float, ...]
    turbulence_m: float
    turbulence_period_s: float
    range_m: float
    color: tuple[float, ...]
    translucency: float
    first_hit_depth: bool
    seed: int | None


# upper bounds: a Poisson mean per 1 m cell well below render/snow.py MAX_PER_CELL, and
# particles that stay particles (a 5 cm radius is a jellyfish, not snow)
MAX_SNOW_DENSITY_PER_M3 = 20000.0
MAX_SNOW_RADIUS_M = 0.05
MAX_SNOW_RANGE_M = 20.0


@dataclasses.dataclass(frozen=True)
class GrowthConfig:
    """Marine growth on the structures (world/growth.py)."""

    on: tuple[str, ...]
    barnacles_per_m2: float
    barnacle_radius_m: tuple[float, ...]
    algae_cover: float
    seed: int | None


@dataclasses.dataclass(frozen=True)
class SceneConfig:
    """Everything ``scene:`` describes."""

    markers: tuple[MarkerPlatform, ...] = ()
    seed: int | None = None
    terrain: TerrainConfig | None = None
    sand_rock_threshold: float = 0.836
    pipeline: PipelineConfig | None = None
    water: WaterConfig | None = None
    uniform_light_strength: float = 1.0
    marine_snow: MarineSnowConfig | None = None
    conditions: str | None = None
    growth: GrowthConfig | None = None
    vegetation: tuple[VegetationConfig, ...] = ()


def _aruco_platform(sub: Section, name: str, i: int) -> MarkerPlatform:
    dictionary = sub.string('dictionary', 'DICT_4X4_50', choices=ARUCO_DICTIONARIES)
    ids = sub.raw('ids', [4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3], kind='integers')
    if not isinstance(ids, list) or len(ids) != 4 or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in ids):
        raise sub.error(f'expected 4 marker ids (integers >= 0), got {ids!r}', 'ids')
    if len(set(ids)) != 4:
        raise sub.error(f'marker ids must differ, got {ids}', 'ids')
    capacity = int(dictionary.rsplit('_', 1)[1]) if dictionary[-1].isdigit() else 1024
    if max(ids) >= capacity:
        raise sub.error(f'{dictionary} has ids 0..{capacity - 1}, got {max(ids)}', 'ids')
    size = sub.number('size_m', 2.0, exclusive_minimum=0.0)
    marker = sub.number('marker_size_m', 0.5, exclusive_minimum=0.0)
    if marker > size / 2:
        raise sub.error(f'{marker:g} m markers do not fit 2 x 2 on a {size:g} m platform',
                        'marker_size_m')
    return MarkerPlatform(name=name, dictionary=dictionary, ids=tuple(ids),
                          pose=sub.vector('pose', 6), size_m=size, marker_size_m=marker)


def _checkerboard(sub: Section, name: str) -> MarkerPlatform:
    corners = sub.vector('inner_corners', 2, (9, 6), minimum=2.0)
    if any(v != int(v) for v in corners):
        raise sub.error(f'expected whole numbers of corners, got {list(corners)}',
                        'inner_corners')
    cols, rows = int(corners[0]), int(corners[1])
    square = sub.number('square_m', 0.08, exclusive_minimum=0.0)
    board = square * (max(cols, rows) + 1)
    size = sub.number('size_m', round(board + 2 * square, 9), exclusive_minimum=0.0)
    if size < board:
        raise sub.error(f'a {cols + 1} x {rows + 1} board of {square:g} m squares needs '
                        f'{board:g} m, got {size:g}', 'size_m')
    return MarkerPlatform(name=name, dictionary='', ids=(), pose=sub.vector('pose', 6),
                          size_m=size, marker_size_m=0.0, pattern='checkerboard',
                          inner_corners=(cols, rows), square_m=square)


def _platform_dict(p: MarkerPlatform) -> dict[str, Any]:
    """Return the resolved form of a platform (ArUco ones as before checkerboards existed)."""
    out = _plain(dataclasses.asdict(p))
    if p.pattern == 'aruco':
        for key in ('pattern', 'inner_corners', 'square_m'):
            del out[key]
    else:
        for key in ('dictionary', 'ids', 'marker_size_m'):
            del out[key]
    return out


def _parse_markers(sec: Section) -> tuple[MarkerPlatform, ...]:
    raw = sec.raw('markers', [], kind='list')
    if not isinstance(raw, list):
        raise sec.error(f'expected a list of marker platforms, got {raw!r}', 'markers')
    platforms = []
    names: set[str] = set()
    for i, item in enumerate(raw):
        sub = Section(item, f'{sec.field("markers")}[{i}]', sec.source)
        name = sub.string('name', f'aruco{i}')
        if name in names:
            raise sub.error(f'duplicate platform name {name!r}', 'name')
        names.add(name)
        pattern = sub.string('pattern', 'aruco', choices=('aruco', 'checkerboard'))
        platforms.append(_checkerboard(sub, name) if pattern == 'checkerboard'
                         else _aruco_platform(sub, name, i))
        sub.finish()
    return tuple(platforms)


def _parse_mesh(sec: Section) -> TerrainMesh:
    path = sec.string('path')
    resolved = Path(path)
    if not resolved.is_absolute() and sec.source not in ('', '<scenario>'):
        resolved = Path(sec.source).parent / resolved
    if resolved.suffix.lower() not in MESH_SUFFIXES:
        raise sec.error(f'{path}: unsupported mesh format (use {", ".join(MESH_SUFFIXES)})',
                        'path')
    try:
        with open(resolved, 'rb') as stream:
            if not stream.read(1):
                raise sec.error(f'{resolved}: empty file', 'path')
            size = os.fstat(stream.fileno()).st_size
            if size > MAX_MESH_BYTES:
                raise sec.error(f'{resolved}: larger than {MAX_MESH_BYTES // 2 ** 30} GiB '
                                '(the terrain mesh size limit)', 'path')
        if resolved.suffix.lower() == '.ply':
            check_ply_header(resolved, size)
    except FileNotFoundError:
        raise sec.error(f'{resolved}: no such mesh file', 'path') from None
    except OSError as exc:
        raise sec.error(f'{resolved}: cannot read: {exc.strerror}', 'path') from None
    except ValueError as exc:
        raise sec.error(f'{resolved}: {exc}', 'path') from None
    mesh = TerrainMesh(path=str(resolved.resolve()),
                       scale=sec.vector('scale', 3, (1.0, 1.0, 1.0), exclusive_minimum=0.0),
                       rotation_rpy_rad=sec.vector('rotation_rpy_rad', 3, (0.0, 0.0, 0.0)),
                       translation_m=sec.vector('translation_m', 3, (0.0, 0.0, 0.0)),
                       merge_distance_m=sec.number('merge_distance_m', 0.0, minimum=0.0))
    sec.finish()
    return mesh


def _parse_terrain(sec: Section) -> TerrainConfig:
    kind = sec.string('kind', 'mesh' if sec.has('mesh') else 'procedural',
                      choices=('procedural', 'mesh', 'none'))
    mesh = None
    if kind == 'mesh':
        if not sec.has('mesh'):
            raise sec.error('kind mesh needs mesh: {path: ...}', 'mesh')
        mesh = _parse_mesh(sec.section('mesh'))
    elif sec.has('mesh'):
        raise sec.error(f'mesh given but kind is {kind}', 'mesh')
    resolution = sec.number('resolution_m', 0.5, exclusive_minimum=0.0)
    detail = sec.number('detail_resolution_m', 0.125, exclusive_minimum=0.0)
    if detail > resolution:
        raise sec.error(f'must be <= resolution_m ({resolution:g}), got {detail:g}',
                        'detail_resolution_m')
    if abs(resolution / detail - round(resolution / detail)) > 1e-9:
        raise sec.error(f'resolution_m ({resolution:g}) must be a whole multiple of it',
                        'detail_resolution_m')
    tile = sec.number('tile_m', 8.0, exclusive_minimum=0.0)
    if abs(tile / resolution - round(tile / resolution)) > 1e-9:
        raise sec.error(f'must be a whole multiple of resolution_m ({resolution:g})', 'tile_m')
    size = sec.vector('size_m', 2, (191.0, 161.0), exclusive_minimum=0.0)
    if any(abs(v / resolution - round(v / resolution)) > 1e-9 for v in size):
        raise sec.error(f'must be a whole multiple of resolution_m ({resolution:g}), got '
                        f'{list(size)}', 'size_m')
    terrain = TerrainConfig(
        kind=kind, size_m=size, height_m=sec.number('height_m', 17.5, exclusive_minimum=0.0),
        center_m=sec.vector('center_m', 2, (0.0, 0.0)), resolution_m=resolution,
        detail_resolution_m=detail,
        detail_radius_m=sec.number('detail_radius_m', 15.0, minimum=0.0), tile_m=tile,
        boulders=sec.integer('boulders', 400, minimum=0),
        pillars=sec.integer('pillars', 8, minimum=0),
        arches=sec.integer('arches', 3, minimum=0), mesh=mesh)
    sec.finish()
    return terrain


def _parse_pipeline(sec: Section) -> PipelineConfig:
    enabled = sec.boolean('enabled', True)
    start = sec.vector('start', 3, (-80.0, 10.0, 0.0))
    runs = sec.raw('runs', [30, 8, 25], kind='integers')
    if not isinstance(runs, list) or not runs or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in runs):
        raise sec.error(f'expected a list of pipe counts (integers >= 1), got {runs!r}', 'runs')
    turns = sec.raw('turns', ['right', 'left'][:len(runs) - 1], kind='strings')
    if not isinstance(turns, list) or not all(t in ('left', 'right') for t in turns):
        raise sec.error(f'expected a list of left/right, got {turns!r}', 'turns')
    if len(turns) != len(runs) - 1:
        raise sec.error(f'{len(runs)} runs need {len(runs) - 1} turns, got {len(turns)}',
                        'turns')
    pipeline = PipelineConfig(enabled=enabled, start=start, runs=tuple(runs),
                              turns=tuple(turns),
                              support_height_m=sec.number('support_height_m', 2.0,
                                                          exclusive_minimum=0.0))
    sec.finish()
    return pipeline


_SEDIMENT_COLOR = (0.3, 0.25, 0.15)       # suspended sediment: brownish scattering


def _extent(sec: Section, key: str, default: Any = REQUIRED) -> float:
    """Read a length a field part spreads over: > 0 (a field with no extent is an error)."""
    value = sec.number(key, default)
    if value <= 0.0:
        raise sec.error(f'a field needs an extent: must be > 0 m, got {value:g}', key)
    return value


def _parse_plumes(sec: Section) -> PlumesConfig | None:
    if not sec.has('amplitude') and not sec.has('scale_m'):
        sec.finish()
        return None
    seed = sec.optional_seed()
    plumes = PlumesConfig(
        amplitude=sec.number('amplitude', 0.5, minimum=0.0, maximum=3.0),
        scale_m=_extent(sec, 'scale_m', 5.0),
        waves=sec.integer('waves', 12, minimum=1, maximum=64), seed=seed)
    sec.finish()
    return plumes


def _parse_field(sec: Section) -> WaterFieldConfig | None:
    plumes = _parse_plumes(sec.section('plumes'))
    layer = None
    layer_sec = sec.section('layer')
    if layer_sec.has('density'):
        layer = LayerConfig(density=layer_sec.number('density', minimum=0.0),
                            height_m=_extent(layer_sec, 'height_m', 1.0),
                            floor_z_m=layer_sec.number('floor_z_m', 0.0),
                            color=layer_sec.vector('color', 3, _SEDIMENT_COLOR, minimum=0.0))
    layer_sec.finish()
    raw = sec.raw('clouds', [], kind='list')
    if not isinstance(raw, list):
        raise sec.error(f'expected a list of clouds, got {raw!r}', 'clouds')
    clouds = []
    for i, item in enumerate(raw):
        sub = Section(item, f'{sec.field("clouds")}[{i}]', sec.source)
        clouds.append(CloudConfig(center_m=sub.vector('center_m', 3),
                                  radius_m=_extent(sub, 'radius_m'),
                                  density=sub.number('density', minimum=0.0),
                                  color=sub.vector('color', 3, _SEDIMENT_COLOR, minimum=0.0)))
        sub.finish()
    sec.finish()
    if plumes is None and layer is None and not clouds:
        return None
    return WaterFieldConfig(plumes=plumes, layer=layer, clouds=tuple(clouds))


def _parse_water(sec: Section, preset_default: str = 'thesis',
                 field_default: dict[str, Any] | None = None) -> WaterConfig:
    preset = sec.string('preset', preset_default)
    if preset not in WATER_PRESETS:
        raise sec.error(f'unknown water preset {preset!r} (known: {", ".join(WATER_PRESETS)})',
                        'preset')
    base = WATER_PRESETS[preset]
    water = WaterConfig(
        preset=preset,
        color=sec.vector('color', 3, base['color'], minimum=0.0),
        density=sec.number('density', base['density'], minimum=0.0),
        anisotropy=sec.number('anisotropy', base['anisotropy'], minimum=-1.0, maximum=1.0),
        absorption_color=sec.vector('absorption_color', 3, base['absorption_color'],
                                    minimum=0.0),
        field=_parse_field(sec.section('field') if sec.has('field') or not field_default
                           else Section(field_default, sec.field('field'), sec.source)))
    sec.finish()
    return water


def _parse_marine_snow(sec: Section, base: dict[str, Any]) -> MarineSnowConfig | None:
    density = sec.number('density_per_m3', base.get('density_per_m3', 0.0), minimum=0.0,
                         maximum=MAX_SNOW_DENSITY_PER_M3)
    radius = sec.size_range('radius_m', base.get('radius_m', (0.0003, 0.003)),
                            MAX_SNOW_RADIUS_M)
    seed = sec.optional_seed()
    snow = MarineSnowConfig(
        density_per_m3=density, radius_m=radius,
        size_exponent=sec.number('size_exponent', base.get('size_exponent', 3.0), minimum=0.0,
                                 maximum=6.0),
        flake_fraction=sec.number('flake_fraction', 0.5, minimum=0.0, maximum=1.0),
        sinking_m_s=sec.number('sinking_m_s', 0.001, minimum=0.0, maximum=1.0),
        current_m_s=sec.vector('current_m_s', 3, (0.0, 0.0, 0.0)),
        turbulence_m=sec.number('turbulence_m', 0.01, minimum=0.0, maximum=0.5),
        turbulence_period_s=sec.number('turbulence_period_s', 4.0, exclusive_minimum=0.0),
        range_m=sec.number('range_m', 4.0, exclusive_minimum=0.0, maximum=MAX_SNOW_RANGE_M),
        color=sec.vector('color', 3, (0.8, 0.8, 0.75), minimum=0.0),
        translucency=sec.number('translucency', 0.5, minimum=0.0, maximum=1.0),
        first_hit_depth=sec.boolean('first_hit_depth', False),
        seed=seed)
    if any(abs(v) > 5.0 for v in snow.current_m_s):
        raise sec.error(f'must be within +-5 m/s, got {list(snow.current_m_s)}', 'current_m_s')
    sec.finish()
    return snow if density > 0.0 else None


def _parse_growth(sec: Section) -> GrowthConfig | None:
    from uw_dataset.world.growth import GROWTH_KINDS
    if not sec.has('on'):
        sec.finish()
        return None
    kinds = sec.raw('on', kind='list')
    if not isinstance(kinds, list) or not kinds:
        raise sec.error(f'expected a list of object kinds, got {kinds!r}', 'on')
    for i, kind in enumerate(kinds):
        if kind not in GROWTH_KINDS:
            raise sec.error(f'unknown object kind {kind!r} (known: {", ".join(GROWTH_KINDS)})',
                            f'on[{i}]')
    radius = sec.size_range('barnacle_radius_m', (0.004, 0.015), 0.1)
    seed = sec.optional_seed()
    growth = GrowthConfig(
        on=tuple(kinds), barnacle_radius_m=radius,
        barnacles_per_m2=sec.number('barnacles_per_m2', 40.0, minimum=0.0, maximum=2000.0),
        algae_cover=sec.number('algae_cover', 0.5, minimum=0.0, maximum=1.0), seed=seed)
    sec.finish()
    return growth


def parse_scene(sec: Section) -> SceneConfig:
    """Parse ``scene:`` (absent: the default world without markers)."""
    seed = sec.raw('seed', None, kind='integer')
    if seed is not None:
        seed = sec.integer('seed', minimum=0, maximum=2 ** 63 - 1)
    light = sec.section('uniform_light')
    strength = light.number('strength', 1.0, exclusive_minimum=0.0)
    light.finish()
    conditions = sec.raw('conditions', None, kind='string')
    if conditions is not None:
        conditions = sec.string('conditions', None, choices=list(CONDITIONS))
    preset = CONDITIONS[conditions or 'thesis']
    scene = SceneConfig(
        markers=_parse_markers(sec), seed=seed, terrain=_parse_terrain(sec.section('terrain')),
        sand_rock_threshold=sec.number('sand_rock_threshold', 0.836, minimum=0.0, maximum=1.0),
        pipeline=_parse_pipeline(sec.section('pipeline')),
        water=_parse_water(sec.section('water'), preset['water'], preset.get('water_field')),
        uniform_light_strength=strength, conditions=conditions,
        marine_snow=_parse_marine_snow(sec.section('marine_snow'), preset['marine_snow']),
        growth=_parse_growth(sec.section('growth')), vegetation=parse_vegetation(sec))
    if scene.vegetation and (scene.terrain is None or scene.terrain.kind != 'procedural'):
        raise sec.error('vegetation grows on the procedural terrain: set terrain.kind: '
                        'procedural', 'vegetation')
    sec.finish()
    return scene


def _plain(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items() if v is not None}
    return value


def scene_to_dict(scene: SceneConfig) -> dict[str, Any]:
    """Return the resolved form of a SceneConfig (loads back to an equal object)."""
    out: dict[str, Any] = {}
    if scene.seed is not None:
        out['seed'] = scene.seed
    if scene.terrain is not None:
        out['terrain'] = _plain(dataclasses.asdict(scene.terrain))
    out['sand_rock_threshold'] = scene.sand_rock_threshold
    if scene.pipeline is not None:
        out['pipeline'] = _plain(dataclasses.asdict(scene.pipeline))
    out['markers'] = [_platform_dict(p) for p in scene.markers]
    if scene.water is not None:
        out['water'] = _plain(dataclasses.asdict(scene.water))
    out['uniform_light'] = {'strength': scene.uniform_light_strength}
    if scene.marine_snow is not None:
        out['marine_snow'] = _plain(dataclasses.asdict(scene.marine_snow))
    if scene.conditions is not None:
        out['conditions'] = scene.conditions
    if scene.growth is not None:
        out['growth'] = _plain(dataclasses.asdict(scene.growth))
    if scene.vegetation:
        out['vegetation'] = [_plain(dataclasses.asdict(v)) for v in scene.vegetation]
    return out

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Where everything in the world goes: terrain, rocks, pipeline, platforms (numpy only).

Input is the resolved ``scene:`` mapping (``config.scene.scene_to_dict``), the
layout seed and the vehicles' waypoint paths; output is a :class:`SceneLayout`:
meshes by key, objects (name, kind, mesh key, material, 4x4 world pose) and
the terrain mesh. The same inputs give the same layout bit for bit; the Blender
side (render.scene_builder) only turns it into objects and materials.

Pipeline (thesis table 5.1): straight pipes 3 m long, 0.5 m outer diameter
(20 mm wall); 90 degree bends reaching 1 m along each leg from the corner
(bend radius 0.5 m); a flange with 8 bolts at every joint; a concrete pillar
2 m high, 0.8 m wide, 0.2 m deep under the middle of every pipe, two bolts in
its top; the pipe rests on the pillars.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Sequence

import numpy as np

from uw_dataset.world import meshes
from uw_dataset.world.gradient_noise import GradientNoise
from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.world.terrain import Flatten, HeightField, TerrainMesh, mesh_terrain

__all__ = ['SceneObject', 'SceneLayout', 'build_layout', 'PIPE_LENGTH_M', 'PIPE_RADIUS_M']

PIPE_LENGTH_M = 3.0
PIPE_RADIUS_M = 0.25
PIPE_WALL_M = 0.02
BEND_LEG_M = 1.0
BEND_RADIUS_M = 0.5
FLANGE_RADIUS_M = 0.32
FLANGE_LENGTH_M = 0.1
FLANGE_BOLTS = 8
SUPPORT_SIZE_M = (0.2, 0.8)           # along the pipe, across it; height from the scenario
PLATFORM_THICKNESS_M = 0.05
CORRIDOR_RADIUS_M = 2.0
CORRIDOR_BLEND_M = 3.0


@dataclasses.dataclass(frozen=True)
class SceneObject:
    """One object of the world."""

    name: str
    kind: str
    mesh: str
    material: str
    matrix: np.ndarray      # 4x4 world pose


@dataclasses.dataclass
class SceneLayout:
    """Meshes, objects and terrain of one scene."""

    meshes: dict[str, meshes.Mesh]
    objects: list[SceneObject]
    terrain: TerrainMesh | None
    field: HeightField | None
    vegetation: list = dataclasses.field(default_factory=list)   # world/vegetation.Blades


def _pose(rotation: np.ndarray, translation: Sequence[float] | np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation
    return out


def _yaw(psi: float) -> np.ndarray:
    return euler_xyz_matrix(np.array([0.0, 0.0, psi]))


def _axis_to_z(direction: np.ndarray) -> np.ndarray:
    """Return a rotation taking local +z to ``direction`` (unit)."""
    z = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def pipeline_objects(pipe: dict[str, Any]) -> tuple[list[SceneObject], list[Flatten]]:
    """Objects of the pipeline and the corridors to level under it."""
    x, y, psi = (float(v) for v in pipe['start'])
    height = float(pipe['support_height_m'])
    z = height + PIPE_RADIUS_M
    objects: list[SceneObject] = []
    corridors: list[Flatten] = []
    joints: list[tuple[np.ndarray, np.ndarray]] = []
    counter = {'pipe': 0, 'bend': 0, 'support': 0}

    def add(kind: str, mesh: str, material: str, matrix: np.ndarray) -> None:
        index = counter.get(kind, 0)
        counter[kind] = index + 1
        objects.append(SceneObject(f'{kind}{index:03d}', kind, mesh, material, matrix))

    runs, turns = list(pipe['runs']), list(pipe['turns'])
    for r, count in enumerate(runs):
        d = np.array([np.cos(psi), np.sin(psi), 0.0])
        start = np.array([x, y])
        for _ in range(count):
            p = np.array([x, y, z])
            joints.append((p, d))
            add('pipe', 'pipe', 'pipe_paint', _pose(_yaw(psi), p))
            mid = p + d * PIPE_LENGTH_M / 2
            support = _pose(_yaw(psi), [mid[0], mid[1], height / 2])
            add('support', 'support', 'concrete', support)
            across = np.array([-d[1], d[0], 0.0])
            for side in (-1.0, 1.0):
                bolt = mid + across * side * 0.32
                add('bolt', 'bolt', 'bolt_metal', _pose(np.eye(3), [bolt[0], bolt[1], height]))
            x, y = x + d[0] * PIPE_LENGTH_M, y + d[1] * PIPE_LENGTH_M
        joints.append((np.array([x, y, z]), d))
        end = np.array([x, y])
        if r < len(turns):
            corner = np.array([x, y]) + d[:2] * BEND_LEG_M
            add('bend', f'bend_{turns[r]}', 'pipe_paint',
                _pose(_yaw(psi), [corner[0], corner[1], z]))
            psi += np.pi / 2 if turns[r] == 'left' else -np.pi / 2
            d = np.array([np.cos(psi), np.sin(psi), 0.0])
            x, y = corner[0] + d[0] * BEND_LEG_M, corner[1] + d[1] * BEND_LEG_M
            end = corner
        corridors.append(Flatten(tuple(start), tuple(end), CORRIDOR_RADIUS_M, CORRIDOR_BLEND_M))
    for p, d in joints:
        rot = _axis_to_z(d)
        add('flange', 'flange', 'pipe_paint', _pose(rot, p))
        for k in range(FLANGE_BOLTS):
            a = 2 * np.pi * (k + 0.5) / FLANGE_BOLTS
            radial = rot[:, 0] * np.cos(a) + rot[:, 1] * np.sin(a)
            add('bolt', 'bolt', 'bolt_metal',
                _pose(rot, p + d * FLANGE_LENGTH_M / 2 + radial * 0.29))
    return objects, corridors


def _asset_meshes() -> dict[str, meshes.Mesh]:
    inner = PIPE_RADIUS_M - PIPE_WALL_M
    straight = np.array([[0.0, 0.0, 0.0], [PIPE_LENGTH_M, 0.0, 0.0]])
    bend = meshes.bend_path(BEND_LEG_M, BEND_RADIUS_M)
    flange_path = np.array([[0.0, 0.0, -FLANGE_LENGTH_M / 2], [0.0, 0.0, FLANGE_LENGTH_M / 2]])
    return {
        'pipe': meshes.tube(straight, PIPE_RADIUS_M, inner),
        'bend_left': meshes.tube(bend, PIPE_RADIUS_M, inner),
        'bend_right': meshes.tube(bend * np.array([1.0, -1.0, 1.0]), PIPE_RADIUS_M, inner),
        'flange': meshes.tube(flange_path, FLANGE_RADIUS_M, PIPE_RADIUS_M - 0.005),
        'bolt': meshes.hex_bolt(),
    }


def _free(x: float, y: float, clearance: float, keep_out: Sequence[Flatten]) -> bool:
    from uw_dataset.world.terrain import segment_distance
    return all(float(segment_distance(np.array(x), np.array(y), f.start, f.end))
               > f.radius_m + f.blend_m + clearance for f in keep_out)


def _scatter(rng: np.random.Generator, count: int, u_range: tuple[float, float],
             terrain: dict[str, Any], clearance: float, keep_out: Sequence[Flatten],
             tries: int = 50) -> list[tuple[float, float]]:
    (cx, cy), (sx, sy) = terrain['center_m'], terrain['size_m']
    out: list[tuple[float, float]] = []
    for _ in range(count):
        for _ in range(tries):
            x = cx + sx * rng.uniform(*u_range)
            y = cy + sy * rng.uniform(-0.47, 0.47)
            if _free(x, y, clearance, keep_out):
                out.append((x, y))
                break
    return out


def _rocks(seed: int, terrain: dict[str, Any], field: HeightField,
           keep_out: Sequence[Flatten]) -> tuple[dict[str, meshes.Mesh], list[SceneObject]]:
    rng = np.random.default_rng([seed, 7])
    noise = GradientNoise(seed + 1)
    found: dict[str, meshes.Mesh] = {}
    objects: list[SceneObject] = []

    def place(kind: str, index: int, mesh: meshes.Mesh, xy: tuple[float, float], z: float,
              yaw: float) -> None:
        name = f'{kind}{index:03d}'
        v, f = mesh
        found[name] = (v, f)
        objects.append(SceneObject(name, kind, name, 'rock', _pose(_yaw(yaw), [xy[0], xy[1], z])))

    for i, xy in enumerate(_scatter(rng, terrain['pillars'], (0.26, 0.46), terrain, 3.0,
                                    keep_out)):
        radii = (rng.uniform(1.0, 2.5), rng.uniform(1.0, 2.5), rng.uniform(3.0, 7.0))
        v, f = meshes.rock(noise, radii, 5, 0.3)
        ground = float(field.height(xy[0], xy[1])[0])
        place('pillar', i, (v, f), xy, ground + 0.6 * radii[2], rng.uniform(0, 2 * np.pi))
    for i, xy in enumerate(_scatter(rng, terrain['arches'], (-0.46, -0.26), terrain, 6.0,
                                    keep_out)):
        span, thick = rng.uniform(5.0, 9.0), rng.uniform(1.0, 1.6)
        mesh = meshes.arch(noise, span, thick)
        ground = float(field.height(xy[0], xy[1])[0])
        place('arch', i, mesh, xy, ground, rng.uniform(0, 2 * np.pi))
    for i, xy in enumerate(_scatter(rng, terrain['boulders'], (-0.40, -0.24), terrain, 1.0,
                                    keep_out)):
        r = float(np.clip(0.4 * rng.pareto(1.5) + 0.35, 0.35, 3.0))
        radii = (r * rng.uniform(0.8, 1.2), r * rng.uniform(0.8, 1.2), r * rng.uniform(0.5, 0.8))
        mesh = meshes.rock(noise, radii, 4 if r > 0.8 else 3, 0.25)
        ground = float(field.height(xy[0], xy[1])[0])
        place('boulder', i, mesh, xy, ground - 0.25 * radii[2], rng.uniform(0, 2 * np.pi))
    return found, objects


def _platforms(scene: dict[str, Any]) -> tuple[list[SceneObject], list[Flatten],
                                               dict[str, meshes.Mesh]]:
    objects, flats, found = [], [], {}
    for p in scene.get('markers', []):
        rot = euler_xyz_matrix(np.array(p['pose'][3:]))
        plate = _pose(rot, p['pose'][:3])
        key = f'platform_{p["size_m"]:g}'
        found[key] = meshes.box((p['size_m'], p['size_m'], PLATFORM_THICKNESS_M))
        below = plate @ _pose(np.eye(3), [0.0, 0.0, -PLATFORM_THICKNESS_M / 2 - 0.0005])
        objects.append(SceneObject(f'{p["name"]}_plate', 'marker_platform', key, 'platform',
                                   below))
        xy = (float(p['pose'][0]), float(p['pose'][1]))
        flats.append(Flatten(xy, xy, 0.75 * p['size_m'], 2.0))
    return objects, flats, found


def _growth(growth: dict[str, Any], seed: int, objects: list[SceneObject],
            found: dict[str, meshes.Mesh]) -> list[SceneObject]:
    """Barnacles on every object of the grown kinds (world/growth.py), one mesh each."""
    from uw_dataset.world.growth import scatter_barnacles
    grown = []
    seed = int(growth.get('seed', seed))
    for index, obj in enumerate(objects):
        if obj.kind not in growth['on']:
            continue
        vertices, faces = found[obj.mesh]
        barnacles = scatter_barnacles(np.asarray(vertices), faces, growth, seed, index)
        if barnacles is not None:
            key = f'growth_{obj.name}'
            found[key] = barnacles
            grown.append(SceneObject(key, 'growth', key, 'barnacle', obj.matrix))
    return grown


def _world_box(vertices: Any, matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest corner of an object's axis-aligned box in the world."""
    world = np.asarray(vertices, dtype=np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
    return world.min(axis=0), world.max(axis=0)


def build_layout(scene: dict[str, Any], seed: int,
                 paths: Sequence[np.ndarray] = ()) -> SceneLayout:
    """Lay out the world of a resolved ``scene:`` mapping (see the module docstring)."""
    found = _asset_meshes()
    objects: list[SceneObject] = []
    flats: list[Flatten] = []
    pipe = scene.get('pipeline') or {'enabled': False}
    if pipe.get('enabled'):
        pipe_objects, corridors = pipeline_objects(pipe)
        objects += pipe_objects
        flats += corridors
        found['support'] = meshes.box((*SUPPORT_SIZE_M, float(pipe['support_height_m'])))
    plat_objects, plat_flats, plat_meshes = _platforms(scene)
    objects += plat_objects
    flats += plat_flats
    found.update(plat_meshes)
    terrain_cfg = scene.get('terrain') or {'kind': 'none'}
    terrain_mesh, field = None, None
    if terrain_cfg['kind'] == 'procedural':
        field = HeightField(seed, terrain_cfg['size_m'], terrain_cfg['center_m'],
                            terrain_cfg['height_m'], flats)
        terrain_mesh = mesh_terrain(field, terrain_cfg['resolution_m'],
                                    terrain_cfg['detail_resolution_m'], terrain_cfg['tile_m'],
                                    terrain_cfg['detail_radius_m'], paths)
        rock_meshes, rock_objects = _rocks(seed, terrain_cfg, field, flats)
        found.update(rock_meshes)
        objects += rock_objects
    if scene.get('growth'):
        objects += _growth(scene['growth'], seed, objects, found)
    vegetation = []
    if field is not None and scene.get('vegetation'):
        from uw_dataset.world.vegetation import scatter_blades
        boxes = [_world_box(found[o.mesh][0], o.matrix) for o in objects]
        vegetation = [scatter_blades(entry, index, seed, field, boxes, paths, terrain_cfg,
                                     float(scene.get('sand_rock_threshold', 0.836)))
                      for index, entry in enumerate(scene['vegetation'])]
    used = {o.mesh for o in objects}
    return SceneLayout(meshes={k: v for k, v in found.items() if k in used}, objects=objects,
                       terrain=terrain_mesh, field=field, vegetation=vegetation)

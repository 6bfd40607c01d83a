# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Seagrass and kelp on the sand: seeded blades whose sway is a pure function of the stamp.

Every ``scene.vegetation`` entry scatters ``patches`` round patches (centres within
``spread_m`` of a waypoint path, so the cameras pass them; uniform over the terrain
without paths; or at the given ``centers_m``). A patch of radius r has a Poisson
number (``blades_per_m2`` x pi r^2) of blades at area-uniform points; a blade is kept
where the seafloor is sand (normal z above ``sand_rock_threshold``) and where it
cannot reach into an object (its base outside the object's footprint grown by the
blade's reach, unless the object is higher than the blade: grass grows under a raised
pipe, not through a boulder). The base stands 2 cm in the ground.

A blade is one of two unit prototypes (:func:`blade_prototype`: a strip curved in its
local x-z plane, height 1, width 1 along y) scaled to (height, width, height) and
turned by

    R(t) = Rz(heading) Ry(theta(t)) Rz(facing - heading)
    theta(t) = lean + sway sin(2 pi t / period + phase + 2 pi (d . p) / wavelength)

with d = (cos heading, sin heading) the direction the sway wave runs over the meadow
(the current) and p the base's x, y: the blade spins to its facing, then bends with
the wave. Every term is per blade and exported (``OUT/scene/vegetation.csv``), so the
surface at any stamp is :func:`blade_mesh` of the rows; the scene mesh (scene.ply)
holds the blades at rest (sway 0), the depth and normals of every frame the blades at
that frame's stamp. Pure numpy: runs in Blender's scene builder and the render worker.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from uw_dataset.base.rotations import euler_xyz_matrix

__all__ = ['VEGETATION_KINDS', 'VEGETATION_HEADER', 'Blades', 'blade_prototype',
           'scatter_blades', 'sway_angle_rad', 'blade_rotations',
           'blade_mesh', 'write_blades', 'read_blades']

# defaults of each kind: eelgrass meadows (Zostera marina: leaves 0.2-0.6 m, 4-12 mm
# wide, hundreds of shoots a square metre) and kelp (Laminaria: 1-3 m, 0.1-0.3 m wide)
VEGETATION_KINDS: dict[str, dict[str, Any]] = {
    'seagrass': {'blades_per_m2': 300.0, 'height_m': (0.2, 0.5), 'width_m': (0.005, 0.01),
                 'patch_radius_m': (0.5, 1.5), 'lean_deg': 15.0, 'sway_deg': 12.0,
                 'period_s': 4.0, 'wavelength_m': 3.0},
    'kelp': {'blades_per_m2': 4.0, 'height_m': (1.0, 2.5), 'width_m': (0.1, 0.25),
             'patch_radius_m': (1.5, 3.0), 'lean_deg': 10.0, 'sway_deg': 8.0,
             'period_s': 8.0, 'wavelength_m': 6.0},
}
VEGETATION_HEADER = ('id,entry,kind,x,y,z,height_m,width_m,facing_rad,lean_rad,phase_rad,sway_rad,'
                     'period_s,heading_rad,wavelength_m')
SINK_M = 0.02
_SEGMENTS = 8
_CURVE_RAD = 0.5                 # the prototype's own bend over its length


@dataclasses.dataclass
class Blades:
    """The blades of one vegetation entry; arrays of one value per blade."""

    kind: str
    base_m: np.ndarray           # (N, 3) the point the blade turns about (2 cm in the ground)
    height_m: np.ndarray
    width_m: np.ndarray
    facing_rad: np.ndarray
    lean_rad: np.ndarray
    phase_rad: np.ndarray
    sway_rad: float
    period_s: float
    heading_rad: float
    wavelength_m: float

    def __len__(self) -> int:
        return len(self.base_m)


def _width_profile(kind: str, s: np.ndarray) -> np.ndarray:
    """Blade width (share of the widest) along the blade, s in [0, 1]."""
    if kind == 'kelp':                       # a stipe widening into a blade, a narrow tip
        return np.interp(s, [0.0, 0.12, 0.35, 0.8, 1.0], [0.15, 0.15, 1.0, 0.85, 0.15])
    return np.interp(s, [0.0, 0.8, 1.0], [1.0, 1.0, 0.1])          # a rounded tip


def blade_prototype(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """Return the unit blade of ``kind``: vertices (2 per station along it), triangles."""
    s = np.linspace(0.0, 1.0, _SEGMENTS + 1)
    x = (1.0 - np.cos(_CURVE_RAD * s)) / _CURVE_RAD
    z = np.sin(_CURVE_RAD * s) / _CURVE_RAD
    half = 0.5 * _width_profile(kind, s)
    vertices = np.empty((2 * len(s), 3))
    vertices[0::2] = np.column_stack([x, -half, z])
    vertices[1::2] = np.column_stack([x, half, z])
    k = 2 * np.arange(_SEGMENTS)
    faces = np.concatenate([np.column_stack([k, k + 1, k + 3]),
                            np.column_stack([k, k + 3, k + 2])])
    return vertices, faces.astype(np.int64)


def _patch_centres(rng: np.random.Generator, count: int, spread_m: float,
                   paths: Sequence[np.ndarray], terrain: dict[str, Any]) -> np.ndarray:
    """Patch centres: near a random point of a waypoint path, else uniform on the terrain."""
    points = [np.asarray(p, dtype=np.float64)[:, :2] for p in paths if len(p)]
    if not points:
        size, centre = np.asarray(terrain['size_m']), np.asarray(terrain['center_m'])
        return centre + (rng.random((count, 2)) - 0.5) * 0.9 * size
    segments = np.concatenate([np.stack([p[:-1], p[1:]], 1) if len(p) > 1 else
                               np.stack([p, p], 1) for p in points])
    length = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1) + 1e-9
    chosen = rng.choice(len(segments), size=count, p=length / length.sum())
    along = rng.random(count)[:, None]
    on_path = segments[chosen, 0] + along * (segments[chosen, 1] - segments[chosen, 0])
    angle, radius = rng.uniform(0, 2 * np.pi, count), spread_m * np.sqrt(rng.random(count))
    return on_path + radius[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


def _disc_points(rng: np.random.Generator, centres: np.ndarray, radii: np.ndarray,
                 density: float) -> np.ndarray:
    counts = rng.poisson(density * np.pi * radii ** 2)
    owner = np.repeat(np.arange(len(centres)), counts)
    angle = rng.uniform(0, 2 * np.pi, len(owner))
    radius = radii[owner] * np.sqrt(rng.random(len(owner)))
    return centres[owner] + radius[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


def _on_sand(field: Any, xy: np.ndarray, sand_nz: float) -> np.ndarray:
    if not len(xy):
        return np.zeros(0, dtype=bool)
    return field.normal(xy[:, 0], xy[:, 1])[:, 2] > sand_nz


def _clear_of(boxes: Sequence[tuple[np.ndarray, np.ndarray]], base: np.ndarray,
              reach: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Mark the blades that cannot touch an object.

    A blade is kept when its base is outside every box (grown by the blade's reach)
    whose bottom is below the blade's top: grass under a raised pipe stays.
    """
    keep = np.ones(len(base), dtype=bool)
    for low, high in boxes:
        inside = np.all((base[:, :2] > low[:2] - reach[:, None])
                        & (base[:, :2] < high[:2] + reach[:, None]), axis=1)
        keep &= ~(inside & (top > low[2]))
    return keep


def scatter_blades(entry: dict[str, Any], index: int, seed: int, field: Any,
                   boxes: Sequence[tuple[np.ndarray, np.ndarray]], paths: Sequence[np.ndarray],
                   terrain: dict[str, Any], sand_nz: float) -> Blades:
    """Scatter the blades of the resolved ``scene.vegetation[index]`` on the height field.

    ``boxes``: the world bounding boxes (lowest, highest corner) of the objects.
    """
    rng = np.random.default_rng([int(entry.get('seed', seed)), 0x5EA6, index])
    centres = _patch_centres(rng, int(entry['patches']), float(entry['spread_m']), paths,
                             terrain)
    if entry.get('centers_m'):                # given: drawn all the same (same stream after)
        centres = np.asarray(entry['centers_m'], dtype=np.float64).reshape(-1, 2)
    low_r, high_r = entry['patch_radius_m']
    radii = rng.uniform(low_r, high_r, len(centres))
    xy = _disc_points(rng, centres, radii, float(entry['blades_per_m2']))
    n = len(xy)
    height = rng.uniform(entry['height_m'][0], entry['height_m'][1], n)
    width = rng.uniform(entry['width_m'][0], entry['width_m'][1], n)
    facing = rng.uniform(0.0, 2 * np.pi, n)
    lean = np.radians(float(entry['lean_deg'])) * rng.uniform(-1.0, 1.0, n)
    phase = rng.normal(0.0, 0.6, n)                 # neighbours sway nearly together
    base = np.column_stack([xy, field.height(xy[:, 0], xy[:, 1]) - SINK_M]) if n else \
        np.zeros((0, 3))
    tilt = np.radians(float(entry['lean_deg']) + float(entry['sway_deg']))
    keep = _on_sand(field, xy, sand_nz) & _clear_of(
        boxes, base, height * np.sin(min(tilt + _CURVE_RAD, np.pi / 2)), base[:, 2] + height)
    return Blades(kind=entry['kind'], base_m=base[keep], height_m=height[keep],
                  width_m=width[keep], facing_rad=facing[keep], lean_rad=lean[keep],
                  phase_rad=phase[keep], sway_rad=float(np.radians(entry['sway_deg'])),
                  period_s=float(entry['period_s']),
                  heading_rad=float(np.radians(entry['heading_deg'])),
                  wavelength_m=float(entry['wavelength_m']))


def sway_angle_rad(blades: Blades, stamp_s: float | None) -> np.ndarray:
    """Return every blade's bend theta at ``stamp_s`` (None: at rest, the lean alone)."""
    if stamp_s is None:
        return blades.lean_rad.copy()
    d = np.array([np.cos(blades.heading_rad), np.sin(blades.heading_rad)])
    wave = 2 * np.pi * (blades.base_m[:, :2] @ d) / blades.wavelength_m
    return blades.lean_rad + blades.sway_rad * np.sin(
        2 * np.pi * float(stamp_s) / blades.period_s + blades.phase_rad + wave)


def blade_rotations(blades: Blades, stamp_s: float | None) -> np.ndarray:
    """R(t) of every blade (N, 3, 3), the module docstring's formula."""
    theta = sway_angle_rad(blades, stamp_s)
    zero, heading = np.zeros(len(theta)), np.full(len(theta), blades.heading_rad)
    return (euler_xyz_matrix(np.column_stack([zero, zero, heading]))
            @ euler_xyz_matrix(np.column_stack([zero, theta, zero]))
            @ euler_xyz_matrix(np.column_stack([zero, zero, blades.facing_rad - heading])))


def blade_mesh(blades: Blades, stamp_s: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Every blade's triangles in the world at ``stamp_s`` (None: at rest): vertices, faces."""
    unit_v, unit_f = blade_prototype(blades.kind)
    scale = np.column_stack([blades.height_m, blades.width_m, blades.height_m])
    shaped = unit_v[None, :, :] * scale[:, None, :]
    placed = np.einsum('nij,nvj->nvi', blade_rotations(blades, stamp_s), shaped) \
        + blades.base_m[:, None, :]
    offsets = (np.arange(len(blades)) * len(unit_v))[:, None, None]
    return placed.reshape(-1, 3), (unit_f[None, :, :] + offsets).reshape(-1, 3)


def write_blades(path: Path, entries: Sequence[Blades]) -> None:
    """Write every blade of every entry to a CSV (:data:`VEGETATION_HEADER`)."""
    lines, first = ['#' + VEGETATION_HEADER], 0
    for entry, blades in enumerate(entries):
        for i in range(len(blades)):
            values = (*blades.base_m[i], blades.height_m[i], blades.width_m[i],
                      blades.facing_rad[i], blades.lean_rad[i], blades.phase_rad[i],
                      blades.sway_rad, blades.period_s, blades.heading_rad, blades.wavelength_m)
            lines.append(f'{first + i},{entry},{blades.kind},'
                         + ','.join(repr(float(v)) for v in values))
        first += len(blades)
    Path(path).write_text('\n'.join(lines) + '\n')


def read_blades(path: Path) -> dict[int, Blades]:
    """Read :func:`write_blades`' CSV back: the Blades of every entry that has blades."""
    rows = [line.split(',') for line in Path(path).read_text().splitlines()
            if line and not line.startswith('#')]
    out: dict[int, Blades] = {}
    for entry in sorted({int(row[1]) for row in rows}):
        mine = [row for row in rows if int(row[1]) == entry]
        v = np.array([[float(x) for x in row[3:]] for row in mine])
        out[entry] = Blades(kind=mine[0][2], base_m=v[:, 0:3], height_m=v[:, 3], width_m=v[:, 4],
                            facing_rad=v[:, 5], lean_rad=v[:, 6], phase_rad=v[:, 7],
                            sway_rad=float(v[0, 8]), period_s=float(v[0, 9]),
                            heading_rad=float(v[0, 10]), wavelength_m=float(v[0, 11]))
    return out

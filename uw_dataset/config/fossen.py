# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``vehicle: {model: fossen}``: the parameters of a Fossen 6-DOF vehicle with thrusters.

Values start from a preset (config/presets.py) and any key overrides them. The body
frame is base_link (x forward, y left, z up); ``inertia_kg_m2`` is about the centre of
gravity, ``added_mass`` the diagonal (or the full symmetric 6x6 matrix) of M_A,
damping the diagonals of D_l and D_q (both positive: the force is -D nu).
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from uw_dataset.config.presets import FOSSEN_CONTROLLER_PRESETS, FOSSEN_PRESETS
from uw_dataset.config.reader import Section
from uw_dataset.errors import ConfigError

__all__ = ['Thruster', 'FossenConfig', 'FossenControllerConfig', 'parse_fossen',
           'parse_fossen_controller', 'fossen_to_dict', 'MAX_THRUSTERS']

MAX_THRUSTERS = 32


@dataclasses.dataclass(frozen=True)
class Thruster:
    """One thruster: where it sits, which way it pushes, its limit and lag."""

    position_m: tuple[float, ...]
    direction: tuple[float, ...]
    max_thrust_n: float
    time_constant_s: float


@dataclasses.dataclass(frozen=True)
class FossenConfig:
    """Rigid body, hydrodynamics and thrusters of a Fossen vehicle (preset + overrides)."""

    preset: str
    mass_kg: float
    volume_m3: float
    inertia_kg_m2: tuple[tuple[float, ...], ...]
    cg_m: tuple[float, ...]
    cb_m: tuple[float, ...]
    added_mass: tuple[tuple[float, ...], ...]
    linear_damping: tuple[float, ...]
    quadratic_damping: tuple[float, ...]
    thrusters: tuple[Thruster, ...]
    model: str = 'fossen'


@dataclasses.dataclass(frozen=True)
class FossenControllerConfig:
    """LQR weights of the Fossen controller: Q (error, velocity) per DOF, R per force."""

    preset: str
    Q: tuple[float, ...]
    R: tuple[float, ...]
    max_position_error_m: float
    max_attitude_error_rad: float


def _parse_thrusters(sec: Section, base: dict[str, Any]) -> tuple[Thruster, ...]:
    max_thrust = sec.number('max_thrust_n', base['max_thrust_n'], exclusive_minimum=0.0)
    lag = sec.number('time_constant_s', base['time_constant_s'], minimum=0.0)
    raw = sec.raw('thrusters', base['thrusters'], kind='list')
    where = sec.field('thrusters')
    if not isinstance(raw, list) or not raw:
        raise sec.error(f'expected a non-empty list of thrusters, got {raw!r}', 'thrusters')
    if len(raw) > MAX_THRUSTERS:
        raise sec.error(f'at most {MAX_THRUSTERS} thrusters, got {len(raw)}', 'thrusters')
    out = []
    for i, item in enumerate(raw):
        sub = Section(item, f'{where}[{i}]', sec.source)
        direction = np.array(sub.vector('direction', 3))
        norm = float(np.linalg.norm(direction))
        if norm < 1e-9:
            raise sub.error('the direction is the zero vector', 'direction')
        out.append(Thruster(position_m=sub.vector('position_m', 3),
                            direction=tuple(float(v) for v in direction / norm),
                            max_thrust_n=sub.number('max_thrust_n', max_thrust,
                                                    exclusive_minimum=0.0),
                            time_constant_s=sub.number('time_constant_s', lag, minimum=0.0)))
        sub.finish()
    return tuple(out)


def parse_fossen(sec: Section) -> FossenConfig:
    """Parse ``vehicle:`` with ``model: fossen`` (the caller has read ``model``)."""
    name = sec.string('preset', 'bluerov2_heavy', choices=tuple(FOSSEN_PRESETS))
    base = FOSSEN_PRESETS[name]
    cfg = FossenConfig(
        preset=name,
        mass_kg=sec.number('mass_kg', base['mass_kg'], exclusive_minimum=0.0),
        volume_m3=sec.number('volume_m3', base['volume_m3'], minimum=0.0),
        inertia_kg_m2=sec.square('inertia_kg_m2', 3, base['inertia_kg_m2']),
        cg_m=sec.vector('cg_m', 3, base['cg_m']),
        cb_m=sec.vector('cb_m', 3, base['cb_m']),
        added_mass=sec.square('added_mass', 6, base['added_mass']),
        linear_damping=sec.vector('linear_damping', 6, base['linear_damping'], minimum=0.0),
        quadratic_damping=sec.vector('quadratic_damping', 6, base['quadratic_damping'],
                                     minimum=0.0),
        thrusters=_parse_thrusters(sec, base),
    )
    sec.finish()
    inertia = np.array(cfg.inertia_kg_m2)
    if np.linalg.eigvalsh(inertia).min() <= 0.0:
        raise ConfigError(f'{sec.source}: {sec.field("inertia_kg_m2")}: not positive '
                          'definite')
    return cfg


def parse_fossen_controller(sec: Section) -> FossenControllerConfig:
    """Parse ``controller:`` for a Fossen vehicle (LQR weights only)."""
    name = sec.string('preset', 'bluerov2_heavy', choices=tuple(FOSSEN_CONTROLLER_PRESETS))
    base = FOSSEN_CONTROLLER_PRESETS[name]
    cfg = FossenControllerConfig(
        preset=name, Q=sec.vector('Q', 12, base['Q'], minimum=0.0),
        R=sec.vector('R', 6, base['R'], exclusive_minimum=0.0),
        max_position_error_m=sec.number('max_position_error_m', base['max_position_error_m'],
                                        exclusive_minimum=0.0),
        max_attitude_error_rad=sec.number('max_attitude_error_rad',
                                          base['max_attitude_error_rad'],
                                          exclusive_minimum=0.0, maximum=3.0))
    sec.finish()
    return cfg


def fossen_to_dict(cfg: FossenConfig) -> dict[str, Any]:
    """Return the resolved form of a FossenConfig (loads back to an equal object)."""
    def rows(matrix: tuple[tuple[float, ...], ...]) -> list[list[float]]:
        return [list(r) for r in matrix]

    return {
        'model': 'fossen', 'preset': cfg.preset, 'mass_kg': cfg.mass_kg,
        'volume_m3': cfg.volume_m3, 'inertia_kg_m2': rows(cfg.inertia_kg_m2),
        'cg_m': list(cfg.cg_m), 'cb_m': list(cfg.cb_m), 'added_mass': rows(cfg.added_mass),
        'linear_damping': list(cfg.linear_damping),
        'quadratic_damping': list(cfg.quadratic_damping),
        'thrusters': [{'position_m': list(t.position_m), 'direction': list(t.direction),
                       'max_thrust_n': t.max_thrust_n, 'time_constant_s': t.time_constant_s}
                      for t in cfg.thrusters],
    }

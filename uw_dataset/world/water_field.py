# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Turbidity fields: the water's density and scattering colour as exact functions of position.

The medium at a world point x (metres) is the preset's water plus three optional
parts (the scenario's ``scene.water.field``)::

    plume(x)  = sum_k cos(k_k . x + phi_k) / sqrt(N / 2)              (N seeded waves)
    d_water   = density * max(0, 1 + amplitude * plume(x))
    d_layer   = layer.density * exp(-max(0, z - layer.floor_z_m) / layer.height_m)
    d_cloud_i = cloud_i.density * exp(-|x - cloud_i.center_m|^2 / (2 cloud_i.radius_m^2))
    density(x) = d_water + d_layer + sum_i d_cloud_i
    color(x)   = (color d_water + layer.color d_layer + sum_i cloud_i.color d_cloud_i)
                 / density(x)                     (the preset's color where density is 0)

``plume`` is a sum of plane waves with seeded directions (uniform on the sphere),
wave numbers 2 pi / scale_m x U(0.5, 1.5) and phases: unit variance, smooth at
``scale_m``, and -- unlike a renderer's noise texture -- recomputable by anyone from
``OUT/scene/water.json`` (:func:`field_record`). The absorption colour and the
anisotropy stay the preset's everywhere. render/water_nodes.py builds the same
formula as Cycles shader nodes; the test renders it and compares with
:func:`density_and_color`. numpy and the standard library only (runs in Blender).
"""
from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ['plume_waves', 'density_and_color', 'field_record', 'FIELD_FORMULA']

_STREAM = 0x7E4B           # keeps the plumes' random stream apart from others

FIELD_FORMULA = ('density = d_water + d_layer + sum(d_cloud); d_water = density_0 * '
                 'max(0, 1 + amplitude * sum_k cos(k_k . x + phi_k) / sqrt(N / 2)); '
                 'd_layer = layer.density * exp(-max(0, z - floor_z_m) / height_m); '
                 'd_cloud = cloud.density * exp(-|x - center_m|^2 / (2 radius_m^2)); '
                 'color = density-weighted mean of the parts\' colors')


def plume_waves(plumes: dict[str, Any], seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the plumes' wave vectors (N, 3) in rad/m and phases (N,) in rad."""
    count = int(plumes['waves'])
    rng = np.random.default_rng([int(plumes.get('seed', seed)), _STREAM])
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    number = 2.0 * np.pi / float(plumes['scale_m']) * rng.uniform(0.5, 1.5, count)
    return direction * number[:, None], rng.uniform(0.0, 2.0 * np.pi, count)


def _parts(water: dict[str, Any], seed: int, points: np.ndarray
           ) -> list[tuple[np.ndarray, np.ndarray]]:
    """(density (N,), color (3,)) of every part of the medium at ``points`` (N, 3)."""
    field = water.get('field') or {}
    base = np.full(len(points), float(water['density']))
    if field.get('plumes'):
        vectors, phases = plume_waves(field['plumes'], seed)
        plume = np.cos(points @ vectors.T + phases).sum(axis=1) / np.sqrt(len(phases) / 2.0)
        base = base * np.maximum(0.0, 1.0 + float(field['plumes']['amplitude']) * plume)
    parts = [(base, np.asarray(water['color'], dtype=float))]
    layer = field.get('layer')
    if layer:
        height = np.maximum(0.0, points[:, 2] - float(layer['floor_z_m']))
        parts.append((float(layer['density']) * np.exp(-height / float(layer['height_m'])),
                      np.asarray(layer['color'], dtype=float)))
    for cloud in field.get('clouds', []):
        squared = np.sum((points - np.asarray(cloud['center_m'], dtype=float)) ** 2, axis=1)
        parts.append((float(cloud['density']) * np.exp(-squared / (2.0 * float(
            cloud['radius_m']) ** 2)), np.asarray(cloud['color'], dtype=float)))
    return parts


def density_and_color(water: dict[str, Any], seed: int, points) -> tuple[np.ndarray, np.ndarray]:
    """Return the medium's density (N,) and scattering colour (N, 3) at world ``points``."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    parts = _parts(water, seed, points)
    density = np.sum([d for d, _ in parts], axis=0)
    weighted = np.sum([d[:, None] * c for d, c in parts], axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        color = np.where(density[:, None] > 0.0, weighted / density[:, None],
                         np.asarray(water['color'], dtype=float))
    return density, color


def field_record(water: dict[str, Any], seed: int) -> dict[str, Any]:
    """Return ``OUT/scene/water.json``: the medium exactly, to recompute it anywhere."""
    out: dict[str, Any] = {'formula': FIELD_FORMULA,
                           'water': {k: v for k, v in water.items() if k != 'field'}}
    field = water.get('field') or {}
    if field.get('plumes'):
        vectors, phases = plume_waves(field['plumes'], seed)
        out['plumes'] = {**field['plumes'], 'seed': int(field['plumes'].get('seed', seed)),
                         'wave_vectors_rad_m': vectors.tolist(), 'phases_rad': phases.tolist()}
    if field.get('layer'):
        out['layer'] = field['layer']
    out['clouds'] = list(field.get('clouds', []))
    return out

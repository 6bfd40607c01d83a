# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ``scene:`` section of the scenario: what the scene builder adds to the world.

So far: ArUco marker platforms (thesis table 5.1, issue 5 item 3). A platform is a
square plate of ``size_m`` lying in its local x-y plane (normal +z) at ``pose``
([x, y, z, roll, pitch, yaw], world frame, m and rad, R = Rz Ry Rx), carrying a
2 x 2 grid of markers of ``marker_size_m`` from an OpenCV ArUco dictionary.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from uw_dataset.config.reader import Section

__all__ = ['MarkerPlatform', 'SceneConfig', 'parse_scene', 'scene_to_dict', 'ARUCO_DICTIONARIES']

ARUCO_DICTIONARIES = ('DICT_4X4_50', 'DICT_4X4_100', 'DICT_5X5_50', 'DICT_5X5_100',
                      'DICT_6X6_50', 'DICT_6X6_250', 'DICT_ARUCO_ORIGINAL')


@dataclasses.dataclass(frozen=True)
class MarkerPlatform:
    """One ArUco platform."""

    name: str
    dictionary: str
    ids: tuple[int, int, int, int]
    pose: tuple[float, ...]
    size_m: float
    marker_size_m: float


@dataclasses.dataclass(frozen=True)
class SceneConfig:
    """Everything ``scene:`` adds."""

    markers: tuple[MarkerPlatform, ...]


def parse_scene(sec: Section) -> SceneConfig:
    """Parse ``scene:`` (absent: no markers)."""
    raw = sec.raw('markers', [])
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
        dictionary = sub.string('dictionary', 'DICT_4X4_50', choices=ARUCO_DICTIONARIES)
        ids = sub.raw('ids', [4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3])
        if not isinstance(ids, list) or len(ids) != 4 or not all(
                isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in ids):
            raise sub.error(f'expected 4 marker ids (integers >= 0), got {ids!r}', 'ids')
        if len(set(ids)) != 4:
            raise sub.error(f'marker ids must differ, got {ids}', 'ids')
        size = sub.number('size_m', 2.0, exclusive_minimum=0.0)
        marker = sub.number('marker_size_m', 0.5, exclusive_minimum=0.0)
        if marker > size / 2:
            raise sub.error(f'{marker:g} m markers do not fit 2 x 2 on a {size:g} m platform',
                            'marker_size_m')
        platforms.append(MarkerPlatform(name=name, dictionary=dictionary, ids=tuple(ids),
                                        pose=sub.vector('pose', 6), size_m=size,
                                        marker_size_m=marker))
        sub.finish()
    sec.finish()
    return SceneConfig(markers=tuple(platforms))


def scene_to_dict(scene: SceneConfig) -> dict[str, Any]:
    """Return the resolved form of a SceneConfig."""
    return {'markers': [{'name': p.name, 'dictionary': p.dictionary, 'ids': list(p.ids),
                         'pose': list(p.pose), 'size_m': p.size_m,
                         'marker_size_m': p.marker_size_m} for p in scene.markers]}

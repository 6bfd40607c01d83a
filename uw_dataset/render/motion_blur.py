# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Cycles motion blur and rolling shutter from the true poses of a frame's exposure.

The frame's :class:`MotionKey` poses (sub-frame instants of the trajectory, the
pipeline's pipeline/exposure.py) become keyframes of the camera and lamp objects,
linear in between (1 ms apart at 1 kHz), around Blender frame 1: one Blender frame
is the whole shutter interval (``fps = 1``, ``fps_base = interval``), motion blur
centred on frame 1 with shutter 1, and Cycles samples every key (object motion
steps 2^(n-1) >= keys). A rolling shutter is Cycles' top-to-bottom one with
``rolling_shutter_duration`` = one row's exposure / interval: row r (0 = top) is
exposed around (r + 1/2) / H of the interval's rolling span (measured against
ArUco corners: test/test_render_exposure.py). A shutter ``curve`` (weights equally
spaced over the interval) becomes Cycles' motion-blur shutter curve, vector handles:
linear in between.

Only bpy, numpy and the standard library are used (render worker contract).
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from typing import Any, Iterator

__all__ = ['moving_exposure']


def _key_object(obj: Any, keys: list[tuple[float, list[list[float]]]], interval: float) -> None:
    import mathutils
    obj.animation_data_clear()
    obj.rotation_mode = 'QUATERNION'
    previous = None
    for t_s, matrix in keys:
        obj.matrix_world = mathutils.Matrix(matrix)
        q = obj.rotation_quaternion.copy()
        if previous is not None and previous.dot(q) < 0.0:    # one hemisphere: no flips
            q.negate()
        obj.rotation_quaternion = q
        previous = q
        frame = 1.0 + t_s / interval
        obj.keyframe_insert('location', frame=frame)
        obj.keyframe_insert('rotation_quaternion', frame=frame)
    for curve in _fcurves(obj):
        for point in curve.keyframe_points:
            point.interpolation = 'LINEAR'
    obj.cycles.motion_steps = max(1, min(7, 1 + math.ceil(math.log2(max(len(keys) - 1, 1)))))


def _fcurves(obj: Any) -> list:
    """Return the F-curves of an object's action (Blender 5 layered actions, or legacy)."""
    action = obj.animation_data.action
    curves = list(getattr(action, 'fcurves', []) or [])
    if curves:
        return curves
    for layer in getattr(action, 'layers', []):
        for strip in layer.strips:
            for bag in strip.channelbags:
                curves += list(bag.fcurves)
    return curves


@contextmanager
def _shutter_curve(render: Any, curve: list[float] | None) -> Iterator[None]:
    """Set the render's shutter curve to ``curve`` (None: keep the box); restore after."""
    if curve is None:
        yield
        return
    mapping = render.motion_blur_shutter_curve
    points = mapping.curves[0].points
    saved = [(tuple(p.location), p.handle_type) for p in points]

    def put(values: list[tuple[tuple[float, float], str]]) -> None:
        while len(points) > 2:
            points.remove(points[len(points) - 1])
        for k, (location, handle) in enumerate(values):
            point = points[k] if k < len(points) else points.new(*location)
            point.location, point.handle_type = location, handle
        mapping.update()

    try:
        n = len(curve) - 1
        put([((k / n, float(w)), 'VECTOR') for k, w in enumerate(curve)])
        yield
    finally:
        put(saved)


@contextmanager
def moving_exposure(scene: Any, frame: Any, shutter: Any, cam_obj: Any,
                    lamps: dict[str, Any]) -> Iterator[None]:
    """Render inside with the frame's motion blur (and rolling shutter); restore after."""
    if shutter is None or not frame.motion:
        yield
        return
    render, cycles = scene.render, scene.cycles
    saved = (render.use_motion_blur, render.motion_blur_shutter, render.motion_blur_position,
             render.fps, render.fps_base, cycles.rolling_shutter_type,
             cycles.rolling_shutter_duration, scene.frame_current)
    objects = [(cam_obj, [(k.t_s, k.camera) for k in frame.motion])]
    objects += [(lamps[name], [(k.t_s, k.lights[name]) for k in frame.motion])
                for name in frame.lights if name in lamps]
    poses = [(obj, obj.matrix_world.copy(), obj.rotation_mode) for obj, _ in objects]
    try:
        render.fps, render.fps_base = 1, shutter.interval_s
        render.use_motion_blur = True
        render.motion_blur_shutter = 1.0
        render.motion_blur_position = 'CENTER'
        cycles.rolling_shutter_type = 'TOP' if shutter.rolling else 'NONE'
        cycles.rolling_shutter_duration = shutter.rolling_duration
        for obj, keys in objects:
            _key_object(obj, keys, shutter.interval_s)
        scene.frame_set(1)
        with _shutter_curve(render, getattr(shutter, 'curve', None)):
            yield
    finally:
        (render.use_motion_blur, render.motion_blur_shutter, render.motion_blur_position,
         render.fps, render.fps_base, cycles.rolling_shutter_type,
         cycles.rolling_shutter_duration, frame_current) = saved
        for obj, matrix, mode in poses:
            obj.animation_data_clear()
            obj.rotation_mode = mode
            obj.matrix_world = matrix
        scene.frame_set(frame_current)

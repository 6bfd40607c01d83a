# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Render preview images of a built scene (docs/previews): one view per zone, B and A.

``python tools/scene_previews.py OUT/scene/scene.blend docs/previews [--width 1280
--samples 32]`` renders, for every view below, the uniformly lit image (B: white
world, no water, lamps off) and the water image (A: thesis water, two vehicle
spotlights beside the camera) with the EELY500 optics, then writes them at full
resolution to a temporary folder and as 640-pixel-wide JPEG previews into the
output folder. Views (camera position, look-at point) are for the default scene
(seed 1). Needs bpy.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from uw_dataset.pipeline.layout import SCENE_OBJECTS

# zone -> (object of objects.csv, camera and look-at offsets in its local frame, m);
# sand: the demo's start pose
VIEWS = {
    'sand': (None, ((0.0, -1.0, 2.0), (6.0, 0.0, 0.0))),
    'pipeline': ('bend000', (-6.0, -4.0, 1.5), (0.0, 0.0, 0.0)),
    'rock': (None, ((31.0, -1.0, 3.5), (40.0, 1.0, 4.0))),
    'complex': ('arch000', (1.0, -9.0, 2.5), (0.0, 0.0, 1.5)),
}


def view_pose(name: str, objects_csv: Path) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, look-at point) of a named view."""
    target, *spec = VIEWS[name]
    if target is None:
        return tuple(np.array(v, float) for v in spec[0])
    for line in objects_csv.read_text().splitlines()[1:]:
        fields = line.split(',')
        if fields[1] == target:
            at = np.array([float(v) for v in fields[3:6]])
            from uw_dataset.base.rotations import quaternion_wxyz_matrix
            rot = quaternion_wxyz_matrix(np.array([float(v) for v in fields[6:10]]))
            return at + rot @ np.array(spec[0]), at + rot @ np.array(spec[1])
    raise SystemExit(f'{objects_csv}: no object {target}')


def look_at(position, target) -> tuple[np.ndarray, np.ndarray]:
    """R_world_optical (z forward, x right, y down) of a camera at position looking at target."""
    p, t = np.asarray(position, float), np.asarray(target, float)
    z = (t - p) / np.linalg.norm(t - p)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z]), p


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('blend', type=Path)
    parser.add_argument('out', type=Path)
    parser.add_argument('--width', type=int, default=1280)
    parser.add_argument('--samples', type=int, default=32)
    parser.add_argument('--views', nargs='+', default=list(VIEWS))
    args = parser.parse_args()
    import bpy
    import mathutils

    from uw_dataset.render.camera import add_camera, blender_camera_matrix
    from uw_dataset.render.presets import apply_preset
    bpy.context.preferences.filepaths.use_scripts_auto_execute = False
    bpy.ops.wm.open_mainfile(filepath=str(args.blend), load_ui=False, use_scripts=False)
    scene = bpy.context.scene
    apply_preset(scene, 'balanced', args.samples)
    scene.view_settings.view_transform = 'Standard'
    height = args.width * 9 // 16
    cam = add_camera(scene, 'preview', lens_mm=3.4, sensor_width_mm=6.624, width_px=args.width,
                     height_px=height, f_stop=1.7, focus_distance_m=4.0)
    lamps = []
    for side in (-0.25, 0.25):
        data = bpy.data.lights.new(f'preview_spot{side}', 'SPOT')
        data.energy, data.spot_size, data.spot_blend, data.shadow_soft_size = 150, 1.2, 0.5, 0.05
        lamp = bpy.data.objects.new(data.name, data)
        scene.collection.objects.link(lamp)
        lamps.append((lamp, side))
    water = scene.world
    uniform = bpy.data.worlds['uw_uniform_world']
    args.out.mkdir(parents=True, exist_ok=True)
    full = Path(tempfile.mkdtemp(prefix='uw_previews_'))
    import cv2
    for name in args.views:
        rot, pos = look_at(*view_pose(name, args.blend.parent / SCENE_OBJECTS))
        cam.matrix_world = mathutils.Matrix(blender_camera_matrix(rot, pos).tolist())
        for lamp, side in lamps:
            lamp.matrix_world = mathutils.Matrix(
                blender_camera_matrix(rot, pos + rot[:, 0] * side).tolist())
        for kind, world, lit in (('B', uniform, False), ('A', water, True)):
            scene.world = world
            for lamp, _ in lamps:
                lamp.hide_render = not lit
            start = time.monotonic()
            path = full / f'{name}_{kind}.png'
            scene.render.filepath = str(path)
            bpy.ops.render.render(write_still=True)
            image = cv2.imread(str(path))
            small = cv2.resize(image, (640, 360), interpolation=cv2.INTER_AREA)
            cv2.imwrite(str(args.out / f'{name}_{kind}.jpg'), small,
                        [cv2.IMWRITE_JPEG_QUALITY, 85])
            print(f'{name} {kind}: {time.monotonic() - start:.1f} s -> {path}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())

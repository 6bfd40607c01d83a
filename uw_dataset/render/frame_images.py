# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker's images: the RGB render of A (with its passes) and B's uniform light.

B is the same frame uniformly lit: a white world light, no water volume, lamps off.
"""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

from uw_dataset.render.frame_files import tmp_path
from uw_dataset.render.materials import use_nodes

__all__ = ['render_rgb', 'uniform_light']


def render_rgb(scene, exr: Path, png: Path, passes: Path | None = None) -> None:
    """Render the scene once; save raw float EXR and the view-transformed 8-bit PNG.

    With ``passes``, also the multilayer EXR of every enabled pass (Blender 5 writes
    it as a multi-part file: one part per pass).
    """
    import bpy

    from uw_dataset.render.metadata import scrub_render_times
    from uw_dataset.render.split_denoise import split_denoising
    settings = scene.render.image_settings

    def single_exr() -> None:
        settings.media_type = 'IMAGE'
        settings.file_format = 'OPEN_EXR'
        settings.color_depth = '32'
        settings.color_mode = 'RGB'

    split = passes is not None and bool(scene.get('uw_split_guiding'))
    if passes is not None and not split:
        settings.media_type = 'MULTI_LAYER_IMAGE'
        settings.file_format = 'OPEN_EXR_MULTILAYER'
        settings.color_depth = '16'
        scene.render.filepath = str(tmp_path(passes))
        bpy.ops.render.render(write_still=True)
        single_exr()
        bpy.data.images['Render Result'].save_render(str(tmp_path(exr)), scene=scene)
    else:                               # split: the composite is A, the compositor the passes
        single_exr()
        scene.render.filepath = str(tmp_path(exr))
        with split_denoising(scene, scene['uw_split_guiding'], tmp_path(passes)) \
                if split and passes is not None else contextlib.nullcontext():
            bpy.ops.render.render(write_still=True)
    settings.file_format = 'PNG'
    settings.color_depth = '8'
    settings.color_mode = 'RGB'
    bpy.data.images['Render Result'].save_render(str(tmp_path(png)), scene=scene)
    written = (exr, png) if passes is None else (exr, png, passes)
    for path in written:                  # render timings in the files: load-dependent bytes
        scrub_render_times(tmp_path(path))
    os.replace(tmp_path(exr), exr)
    os.replace(tmp_path(png), png)
    if passes is not None:
        os.replace(tmp_path(passes), passes)


@contextlib.contextmanager
def uniform_light(scene, strength: float = 1.0, samples: int | None = None):
    """Thesis image type B: no water volume, no lamps, a uniform white world light."""
    import bpy
    world = bpy.data.worlds.get('uw_uniform_world')     # the scene builder's, if any
    if world is None:
        world = bpy.data.worlds.new('uw_uniform_world')
        use_nodes(world)
        background = world.node_tree.nodes.get('Background')
        background.inputs['Color'].default_value = (1.0, 1.0, 1.0, 1.0)
        background.inputs['Strength'].default_value = strength
    saved_world, saved_samples = scene.world, scene.cycles.samples
    lamps = [o for o in scene.objects if o.type == 'LIGHT' and not o.hide_render]
    try:
        scene.world = world
        scene.cycles.samples = samples or saved_samples
        for lamp in lamps:
            lamp.hide_render = True
        yield
    finally:
        scene.world = saved_world
        scene.cycles.samples = saved_samples
        for lamp in lamps:
            lamp.hide_render = False

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Cycles presets: the thesis's bounces and samples, our balanced preset."""
from __future__ import annotations

import pytest

from uw_dataset.render.presets import PRESETS, apply_preset

bpy = pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')


def test_thesis_preset_is_table_5_6():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    apply_preset(scene, 'thesis')
    c = scene.cycles
    assert (c.samples, c.max_bounces, c.diffuse_bounces, c.glossy_bounces,
            c.transparent_max_bounces, c.transmission_bounces, c.volume_bounces) == \
        (375, 16, 4, 4, 2, 2, 14)
    assert c.use_denoising and c.denoising_input_passes == 'RGB'
    assert not c.use_adaptive_sampling


def test_fast_and_balanced_and_override():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    apply_preset(scene, 'fast')
    assert scene.cycles.samples == 20
    apply_preset(scene, 'balanced', samples=8)
    c = scene.cycles
    assert c.samples == 8 and c.use_adaptive_sampling and c.volume_bounces == 4
    assert c.denoising_input_passes == 'RGB_ALBEDO_NORMAL'
    with pytest.raises(ValueError, match='unknown render preset'):
        apply_preset(scene, 'ultra')
    assert set(PRESETS) == {'thesis', 'fast', 'balanced'}

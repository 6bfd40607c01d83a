# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Cycles presets: the thesis's bounces and samples, our balanced preset."""
from __future__ import annotations

import pytest

from uw_dataset.render.presets import apply_preset, DENOISE_GUIDING, PRESETS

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
    assert not c.use_adaptive_sampling and not c.volume_biased


def test_fast_and_balanced_and_override():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    apply_preset(scene, 'fast')
    assert scene.cycles.samples == 20
    apply_preset(scene, 'balanced', samples=8)
    c = scene.cycles
    assert c.samples == 8 and c.use_adaptive_sampling and c.volume_bounces == 4
    assert c.volume_biased                       # ray-marched water: measured better
    assert c.denoising_input_passes == 'RGB_ALBEDO_NORMAL'
    with pytest.raises(ValueError, match='unknown render preset'):
        apply_preset(scene, 'ultra')
    assert set(PRESETS) == {'thesis', 'fast', 'balanced'}


def test_denoise_guiding_overrides_the_preset_and_bad_values_are_named():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    for guiding, passes in DENOISE_GUIDING.items():
        assert apply_preset(scene, 'thesis', guiding=guiding)['guided'] == guiding
        assert scene.cycles.denoising_input_passes == passes
    apply_preset(scene, 'balanced', guiding='none')
    assert scene.cycles.denoising_input_passes == 'RGB'
    with pytest.raises(ValueError, match="unknown denoise guiding 'normal' .*albedo_normal"):
        apply_preset(scene, 'balanced', guiding='normal')


def test_the_uniformly_lit_b_renders_with_its_own_sample_count():
    from uw_dataset.render.worker import _configure, _uniform_light
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    _configure(scene, {'preset': 'thesis'})
    assert scene['uw_uniform_samples'] == 375            # the thesis renders B like A
    _configure(scene, {'preset': 'thesis', 'samples': 40, 'uniform_samples': 6})
    assert scene['uw_uniform_samples'] == 6
    with _uniform_light(scene, samples=scene['uw_uniform_samples']):
        assert scene.cycles.samples == 6 and scene.world.name == 'uw_uniform_world'
    assert scene.cycles.samples == 40


def test_any_cycles_setting_can_be_overridden_by_name_and_bad_ones_are_named():
    from uw_dataset.render.worker import _configure, JobError
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new('water')
    _configure(scene, {'preset': 'balanced', 'cycles': {'volume_biased': True,
                                                        'sample_clamp_indirect': 2.5},
                       'world_cycles': {'volume_sampling': 'DISTANCE'}})
    assert scene.cycles.volume_biased and scene.cycles.sample_clamp_indirect == 2.5
    assert scene.world.cycles.volume_sampling == 'DISTANCE'
    with pytest.raises(JobError, match=r'settings\.cycles\.warp_drive: no such Cycles setting'):
        _configure(scene, {'cycles': {'warp_drive': 1}})
    with pytest.raises(JobError, match=r'settings\.world_cycles\.volume_sampling: .*DISTANCE'):
        _configure(scene, {'world_cycles': {'volume_sampling': 'TELEPORT'}})

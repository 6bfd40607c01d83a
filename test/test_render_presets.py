# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Cycles presets: the thesis's bounces and samples, our balanced and quick presets."""
from __future__ import annotations

import pytest

from uw_dataset.render.job import Settings
from uw_dataset.render.presets import apply_preset, DENOISE_GUIDING, PRESETS

bpy = pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')


def _settings(data: dict) -> Settings:
    return Settings.from_dict(data)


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


def test_fast_balanced_quick_and_override():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    assert apply_preset(scene, 'fast')['split'] is False
    assert scene.cycles.samples == 20
    applied = apply_preset(scene, 'balanced')
    c = scene.cycles
    assert (c.samples, applied['uniform_samples']) == (96, 32)
    assert c.adaptive_threshold == pytest.approx(0.005)      # a float32 property
    assert c.use_adaptive_sampling and c.volume_bounces == 4
    assert c.volume_biased                       # ray-marched water: measured better
    assert c.denoising_input_passes == 'RGB_ALBEDO_NORMAL' and applied['split']
    applied = apply_preset(scene, 'quick', samples=8)
    assert (c.samples, applied['uniform_samples']) == (8, None)
    assert c.adaptive_threshold == pytest.approx(0.01)
    assert applied['split'] and not apply_preset(scene, 'quick', split=False)['split']
    assert apply_preset(scene, 'thesis', split=True)['split']
    with pytest.raises(ValueError, match='unknown render preset'):
        apply_preset(scene, 'ultra')
    assert set(PRESETS) == {'thesis', 'fast', 'balanced', 'quick'}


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
    from uw_dataset.render.cycles_setup import configure as _configure
    from uw_dataset.render.frame_images import uniform_light as _uniform_light
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    _configure(scene, _settings({'preset': 'thesis'}))
    assert scene['uw_uniform_samples'] == 375            # the thesis renders B like A
    _configure(scene, _settings({'preset': 'balanced'}))
    assert scene['uw_uniform_samples'] == 32 and scene.cycles.samples == 96
    _configure(scene, _settings({'preset': 'balanced', 'samples': 8}))
    assert scene['uw_uniform_samples'] == 8               # never more than A's
    _configure(scene, _settings({'preset': 'thesis', 'samples': 40, 'uniform_samples': 6}))
    assert scene['uw_uniform_samples'] == 6
    with _uniform_light(scene, samples=scene['uw_uniform_samples']):
        assert scene.cycles.samples == 6 and scene.world.name == 'uw_uniform_world'
    assert scene.cycles.samples == 40


def test_any_cycles_setting_can_be_overridden_by_name_and_bad_ones_are_named():
    from uw_dataset.render.cycles_setup import JobError, configure as _configure
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new('water')
    _configure(scene, _settings({'preset': 'balanced',
                                 'cycles': {'volume_biased': True, 'sample_clamp_indirect': 2.5},
                                 'world_cycles': {'volume_sampling': 'DISTANCE'}}))
    assert scene.cycles.volume_biased and scene.cycles.sample_clamp_indirect == 2.5
    assert scene.world.cycles.volume_sampling == 'DISTANCE'
    with pytest.raises(JobError, match=r'settings\.cycles\.warp_drive: no such Cycles setting'):
        _configure(scene, _settings({'cycles': {'warp_drive': 1}}))
    with pytest.raises(JobError, match=r'settings\.world_cycles\.volume_sampling: .*DISTANCE'):
        _configure(scene, _settings({'world_cycles': {'volume_sampling': 'TELEPORT'}}))


def test_split_denoising_follows_the_preset_denoising_and_bad_values_are_named():
    from uw_dataset.render.cycles_setup import JobError, configure as _configure
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    _configure(scene, _settings({'preset': 'balanced'}))
    assert scene['uw_split_guiding'] == 'albedo_normal'
    _configure(scene, _settings({'preset': 'quick', 'denoise_guiding': 'albedo'}))
    assert scene['uw_split_guiding'] == 'albedo'
    for settings in ({'preset': 'thesis'}, {'preset': 'balanced', 'denoise_split': False},
                     {'preset': 'balanced', 'denoise': False},
                     {'preset': 'balanced', 'deterministic': True}):
        _configure(scene, _settings(settings))
        assert scene['uw_split_guiding'] == '', settings      # nothing to split
    with pytest.raises(JobError, match=r"settings\.denoise_split: expected bool, got 'on'"):
        _configure(scene, _settings({'denoise_split': 'on'}))

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker's Cycles set-up: the job's settings and preset, the device."""
from __future__ import annotations

from typing import Any

from uw_dataset.render.job import JobError, Settings

__all__ = ['configure', 'select_device']

_GPU_BACKENDS = ('OPTIX', 'CUDA', 'HIP', 'METAL', 'ONEAPI')   # AUTO takes the first present


def configure(scene, settings: Settings) -> None:
    import bpy

    from uw_dataset.render.presets import apply_preset
    scene.render.engine = 'CYCLES'
    cycles = scene.cycles
    try:
        preset = apply_preset(scene, settings.preset, settings.samples,
                              settings.denoise_guiding, settings.denoise_split)
    except ValueError as exc:
        raise JobError(str(exc)) from None
    # samples of the uniformly lit B (no water: converges far sooner than A): the preset's,
    # never more than A's (so --samples 8 renders B with 8 too); kept on the scene for
    # _render_frame
    scene['uw_uniform_samples'] = int(settings.uniform_samples or min(
        preset['uniform_samples'] or preset['samples'], preset['samples']))
    if settings.denoise is not None:
        cycles.use_denoising = settings.denoise
    _override(cycles, 'cycles', settings.cycles)
    if scene.world is not None:
        _override(scene.world.cycles, 'world_cycles', settings.world_cycles)
    if settings.deterministic:
        # measured: OIDN and Cycles' multithreaded light-tree build vary between runs
        cycles.use_denoising = False
        cycles.use_light_tree = False
    # split denoising of A (render/split_denoise.py): the surface part's guides, or '' (off)
    scene['uw_split_guiding'] = preset['guided'] if preset['split'] and cycles.use_denoising \
        else ''
    cycles.seed = settings.seed
    # persistent data (scene kept synced between renders) is off by default: with it, the
    # Dask kill test gave frame bytes that depended on what the process rendered before
    # (2 of 3 runs); off, 3 of 3 identical. Job setting persistent_data turns it on.
    scene.render.use_persistent_data = settings.persistent_data
    # no date, render time or host name in the files: reruns give identical bytes
    for attr in dir(scene.render):
        if attr.startswith('use_stamp'):
            setattr(scene.render, attr, False)
    device = select_device(cycles, settings.device.upper())
    print(f'uw_dataset: device {device}', flush=True)
    scene.view_settings.view_transform = settings.view_transform
    scene.view_settings.exposure = settings.exposure_ev
    # thesis table 4.5 F and G: the volume light passes of the water image
    layer = bpy.context.view_layer
    layer.cycles.use_pass_volume_direct = True
    layer.cycles.use_pass_volume_indirect = True
    if scene['uw_split_guiding']:
        from uw_dataset.render.split_denoise import store_guides
        store_guides(layer)


def select_device(cycles, device: str) -> str:
    """Point Cycles at ``device`` (CPU, AUTO or a GPU backend); returns the one used."""
    import bpy
    if device != 'CPU':
        prefs = bpy.context.preferences.addons['cycles'].preferences
        available = []
        for backend in _GPU_BACKENDS:
            try:
                prefs.compute_device_type = backend
            except TypeError:       # backend not compiled into this Blender
                continue
            prefs.get_devices()
            if any(d.type == backend for d in prefs.devices):
                available.append(backend)
        if device == 'AUTO':
            device = available[0] if available else 'CPU'
        elif device not in available:
            raise JobError(f'device {device} not available (available: '
                           f'{", ".join(["CPU", "AUTO"] + available)})')
    if device != 'CPU':
        prefs.compute_device_type = device
        prefs.get_devices()
        for d in prefs.devices:
            d.use = d.type == device
        cycles.device = 'GPU'
    else:
        cycles.device = 'CPU'
    return device


def _override(target, key: str, values: dict[str, Any]) -> None:
    """Set Blender properties by name (job settings ``cycles``, ``world_cycles``)."""
    for name, value in values.items():
        if name.startswith('_') or name not in target.bl_rna.properties:
            raise JobError(f'settings.{key}.{name}: no such Cycles setting')
        try:
            setattr(target, name, value)
        except (TypeError, ValueError, AttributeError) as exc:
            raise JobError(f'settings.{key}.{name}: {exc}') from None

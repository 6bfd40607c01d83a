# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Cycles quality presets (issue 6 item 5).

* ``thesis``: thesis table 5.5/5.6 -- 375 samples, bounces total 16, diffuse 4,
  glossy 4, transparency 2, transmission 2, volume 14; OpenImageDenoise on the
  noisy pass without albedo/normal guiding (thesis 5.7.1).
* ``fast``: the thesis's "Fast" sample count (20) with the same bounces.
* ``balanced`` (ours): adaptive sampling (threshold 0.01) up to 32 samples,
  volume bounces 4, OpenImageDenoise guided by albedo and normal, ray-marched
  ("biased") water volume. Measured in the default world at 320x180
  (tools/bench_render.py, README "Rendering"): 10.0x faster than ``thesis``,
  2.25 dB lower PSNR against a noise-corrected reference (54.0 vs 56.3 dB); 64
  samples: 5.9x faster, -1.2 dB. Ray marching instead of Blender 5's null
  scattering, same time, 32 / 64 samples: +0.8 / +0.4 dB (thesis water), +0.8 /
  +0.6 (coastal), -0.05 / -0.2 (turbid); reruns bit-identical. Guided denoising
  measured better than unguided in every water preset tried: +0.7 dB (thesis
  water), +1.1 (coastal), and in turbid water it keeps 94 % of the far-field
  detail of three 512-sample references where unguided keeps 53 % (the thesis's
  fear, 5.7.1, that guides stamp texture through the haze, measured not to hold
  here; README).

Every preset renders the uniformly lit B with A's samples unless the job setting
``uniform_samples`` (``--uniform-samples``) says otherwise; ``denoise_guiding``
(``--denoise-guiding``, a key of DENOISE_GUIDING) overrides the guide passes.

Determinism (measured on CPU, bpy 5.0.1, fixed seed): the pixels of reruns are
identical, also with OpenImageDenoise (guided or not), the light tree and
adaptive sampling, also with the CPU loaded by other processes. What differed
between runs were the files' bytes: Cycles writes its render timings into every
EXR header and PNG text chunk; the worker zeroes them (render/metadata.py).
(An earlier note here blamed the denoiser and the light tree; that was this.)
``--deterministic`` (job setting ``deterministic``) still switches denoising and
the light tree off, for renderers or GPUs where they are not reproducible.
"""
from __future__ import annotations

from typing import Any

__all__ = ['PRESETS', 'DENOISE_GUIDING', 'apply_preset']

# denoiser guide passes: job setting / --denoise-guiding value -> Cycles input passes
DENOISE_GUIDING = {'none': 'RGB', 'albedo': 'RGB_ALBEDO', 'albedo_normal': 'RGB_ALBEDO_NORMAL'}

_THESIS_BOUNCES = {'max_bounces': 16, 'diffuse_bounces': 4, 'glossy_bounces': 4,
                   'transparent_max_bounces': 2, 'transmission_bounces': 2,
                   'volume_bounces': 14}

# guided: a key of DENOISE_GUIDING; volume_biased: Cycles' ray-marched volumes instead
# of Blender 5's null scattering
PRESETS: dict[str, dict[str, Any]] = {
    'thesis': {'samples': 375, 'adaptive': False, 'denoise': True, 'guided': 'none',
               'volume_biased': False, **_THESIS_BOUNCES},
    'fast': {'samples': 20, 'adaptive': False, 'denoise': True, 'guided': 'none',
             'volume_biased': False, **_THESIS_BOUNCES},
    'balanced': {'samples': 32, 'adaptive': True, 'adaptive_threshold': 0.01, 'denoise': True,
                 'guided': 'albedo_normal', 'volume_biased': True,
                 **{**_THESIS_BOUNCES, 'volume_bounces': 4}},
}


def apply_preset(scene, name: str, samples: int | None = None,
                 guiding: str | None = None) -> dict[str, Any]:
    """Set the Cycles settings of preset ``name`` (``samples``, ``guiding`` override).

    ``guiding`` is a key of DENOISE_GUIDING. Returns the settings applied.
    """
    if name not in PRESETS:
        raise ValueError(f'unknown render preset {name!r} (known: {", ".join(PRESETS)})')
    if guiding is not None and guiding not in DENOISE_GUIDING:
        raise ValueError(f'unknown denoise guiding {guiding!r} '
                         f'(known: {", ".join(DENOISE_GUIDING)})')
    preset = dict(PRESETS[name])
    if samples is not None:
        preset['samples'] = int(samples)
    if guiding is not None:
        preset['guided'] = guiding
    cycles = scene.cycles
    cycles.samples = preset['samples']
    cycles.use_adaptive_sampling = preset['adaptive']
    if preset['adaptive']:
        cycles.adaptive_threshold = preset['adaptive_threshold']
    cycles.use_denoising = preset['denoise']
    cycles.denoiser = 'OPENIMAGEDENOISE'
    cycles.denoising_input_passes = DENOISE_GUIDING[preset['guided']]
    cycles.volume_biased = preset['volume_biased']
    for key in _THESIS_BOUNCES:
        setattr(cycles, key, preset[key])
    return preset

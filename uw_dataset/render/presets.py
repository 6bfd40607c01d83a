# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Cycles quality presets (issue 6 item 5).

* ``thesis``: thesis table 5.5/5.6 -- 375 samples, bounces total 16, diffuse 4,
  glossy 4, transparency 2, transmission 2, volume 14; OpenImageDenoise on the
  noisy pass without albedo/normal guiding (thesis 5.7.1).
* ``fast``: the thesis's "Fast" sample count (20) with the same bounces.
* ``balanced`` (ours, the default): adaptive sampling (threshold 0.005) up to 96
  samples, the uniformly lit B at 32, volume bounces 4, ray-marched ("biased")
  water volume, and *split denoising*: the light of the water volume (Cycles'
  Volume Direct and Volume Indirect passes, thesis types F and G) is denoised
  apart from the rest (the surfaces' light), the surfaces guided by albedo and
  normal, the volume unguided, and A is their sum (render/split_denoise.py).
  Why these: the measurements behind them are in docs/benchmarks.md.
* ``quick`` (ours): the same at 32 samples, threshold 0.01, B at A's samples.

A preset renders the uniformly lit B with its ``uniform_samples`` (None: A's
samples; never more than A's, so ``--samples 8`` renders B with 8) unless the job
setting ``uniform_samples`` (``--uniform-samples``) says otherwise;
``denoise_split`` (``--denoise-split on|off``) overrides the split,
``denoise_guiding`` (``--denoise-guiding``, a key of DENOISE_GUIDING) the guide
passes (with split denoising: the surface part's).

Reruns give identical bytes on CPU (docs/benchmarks.md, "Determinism").
``--deterministic`` (job setting ``deterministic``) still switches denoising and
the light tree off, for renderers or GPUs where they are not reproducible.
"""
from __future__ import annotations

from typing import Any

__all__ = ['PRESETS', 'PRESET_REVISION', 'DENOISE_GUIDING', 'apply_preset']

# denoiser guide passes: job setting / --denoise-guiding value -> Cycles input passes
DENOISE_GUIDING = {'none': 'RGB', 'albedo': 'RGB_ALBEDO', 'albedo_normal': 'RGB_ALBEDO_NORMAL'}

_THESIS_BOUNCES = {'max_bounces': 16, 'diffuse_bounces': 4, 'glossy_bounces': 4,
                   'transparent_max_bounces': 2, 'transmission_bounces': 2,
                   'volume_bounces': 14}

# guided: a key of DENOISE_GUIDING (the surface part's guides when split); split: denoise
# the water volume's light apart from the surfaces'; volume_biased: Cycles' ray-marched
# volumes instead of Blender 5's null scattering; uniform_samples: B's (None: A's)
_THESIS = {'adaptive': False, 'denoise': True, 'guided': 'none', 'split': False,
           'volume_biased': False, 'uniform_samples': None, **_THESIS_BOUNCES}
_OURS = {'adaptive': True, 'denoise': True, 'guided': 'albedo_normal', 'split': True,
         'volume_biased': True, 'uniform_samples': None,
         **{**_THESIS_BOUNCES, 'volume_bounces': 4}}
PRESETS: dict[str, dict[str, Any]] = {
    'thesis': {**_THESIS, 'samples': 375},
    'fast': {**_THESIS, 'samples': 20},
    'balanced': {**_OURS, 'samples': 96, 'adaptive_threshold': 0.005, 'uniform_samples': 32},
    'quick': {**_OURS, 'samples': 32, 'adaptive_threshold': 0.01},
}

# bumped when a preset's settings change: part of a render job's fingerprint, so that
# `uw-dataset render` never resumes frames of the old settings with the new ones (a preset
# without an entry is at revision 1, which stays out of the fingerprints written before)
PRESET_REVISION = {'balanced': 2}       # 2: 96 samples, threshold 0.005, B 32, split


def apply_preset(scene, name: str, samples: int | None = None,
                 guiding: str | None = None, split: bool | None = None) -> dict[str, Any]:
    """Set the Cycles settings of preset ``name`` (``samples``, ``guiding``, ``split`` override).

    ``guiding`` is a key of DENOISE_GUIDING. Returns the preset's settings as applied
    (``split`` is carried out by the worker, render/split_denoise.py).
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
    if split is not None:
        preset['split'] = bool(split)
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

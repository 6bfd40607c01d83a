# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""tools/bench_render.py without Blender: preset specs and where an image's error sits."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
import bench_render  # noqa: E402


def test_preset_specs_become_worker_job_settings():
    assert bench_render.preset_settings('thesis', 'CPU') == {
        'preset': 'thesis', 'samples': None, 'device': 'CPU'}
    settings = bench_render.preset_settings(
        'balanced:64,denoise_guiding=none,uniform_samples=8,cycles.volume_biased=false,'
        'world_cycles.volume_sampling=DISTANCE', 'AUTO')
    assert settings == {'preset': 'balanced', 'samples': 64, 'device': 'AUTO',
                        'denoise_guiding': 'none', 'uniform_samples': 8,
                        'cycles': {'volume_biased': False},
                        'world_cycles': {'volume_sampling': 'DISTANCE'}}
    assert bench_render._folder_name('balanced:64,cycles.volume_biased=false') == \
        'balanced_64_cycles.volume_biased-false'
    with pytest.raises(SystemExit, match="'samples' is not KEY=VALUE"):
        bench_render.preset_settings('balanced,samples', 'CPU')


def test_error_split_finds_the_error_where_it_was_put():
    rng = np.random.default_rng(2)
    truth = np.full((40, 60, 3), 0.4)
    references = [truth + rng.normal(0, 0.02, truth.shape) for _ in range(3)]
    ranges = np.full((40, 60), 8.0)
    ranges[:, :10] = np.nan                   # open water
    ranges[:, 10:20] = 4.0
    image = truth.copy()
    image[:, 10:20] += rng.normal(0, 0.05, (40, 10, 3))    # fine noise on the 3-6 m band only
    line = bench_render.error_split(image, references, ranges)
    shares = dict(part.rsplit(' / ', 1) for part in line.split(': ', 1)[1].split('; ')[:3])
    assert float(shares['3-6 m 17% of the pixels'].rstrip('%')) > 90, line
    assert float(line.split('3 px blur ')[1].split('%')[0]) < 10, line      # fine-scale error
    biased = bench_render.error_split(truth + 0.01, references, ranges)
    bias = [float(v) for v in biased.split('mean bias RGB ')[1].split(', ')]
    assert bias == pytest.approx([0.01] * 3, abs=1e-3), biased       # all of it coarse:
    assert float(biased.split('3 px blur ')[1].split('%')[0]) > 90, biased

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The world generator runs inside Blender's Python: numpy and the standard library only."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from uw_dataset.config.scenario import load_scenario
from uw_dataset.config.scene import scene_to_dict

ROOT = Path(__file__).resolve().parents[1]

# refuses every import but the standard library, numpy and the layers the world may use
GUARD = r'''
import importlib.abc, json, sys
ALLOWED_OURS = ('uw_dataset', 'uw_dataset.errors', 'uw_dataset.base', 'uw_dataset.world')


class Guard(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        top = name.partition('.')[0]
        if top in sys.stdlib_module_names or top == 'numpy':
            return None
        if top == 'uw_dataset' and (name in ALLOWED_OURS or name.startswith(
                ('uw_dataset.base.', 'uw_dataset.world.'))):
            return None
        raise ImportError(f'world import guard: {name} may not be imported')


sys.meta_path.insert(0, Guard())
from uw_dataset.world.scene_layout import build_layout
import numpy as np
job = json.loads(sys.argv[1])
layout = build_layout(job['scene'], job['seed'], [np.asarray(p) for p in job['paths']])
print(json.dumps({'objects': len(layout.objects)}))
'''


def test_world_builds_with_only_numpy_and_the_standard_library():
    scenario = load_scenario(ROOT / 'config' / 'demo.yaml')
    paths = [[list(w.pose[:3]) for w in spec.waypoints.poses] for spec in scenario.vehicles]
    job = {'scene': scene_to_dict(scenario.scene), 'seed': 7, 'paths': paths}
    proc = subprocess.run([sys.executable, '-c', GUARD, json.dumps(job)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr.strip().splitlines()[-1:]
    assert json.loads(proc.stdout.splitlines()[-1])['objects'] > 10

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker runs inside Blender's Python: bpy, numpy and the standard library only.

Every module the worker can reach (its imports inside functions included, found by
walking the source) is imported in a fresh interpreter that refuses any other
third-party package (PyYAML, SciPy, OpenCV, numba, rosbags ...): a user's own Blender
has none of them.
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLENDER_SIDE = ('bpy', 'mathutils', 'bmesh', 'numpy')

GUARD = r'''
import importlib, importlib.abc, sys
ALLOWED = set(sys.argv[1].split(','))


class Guard(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        top = name.partition('.')[0]
        if top in sys.stdlib_module_names or top in ALLOWED or top == 'uw_dataset':
            return None
        raise ImportError(f'render import guard: {name} may not be imported')


sys.meta_path.insert(0, Guard())
for module in sys.argv[2:]:
    importlib.import_module(module)
print(len(sys.argv) - 2)
'''


def _reachable(start: str) -> list[str]:
    """Every uw_dataset module ``start`` imports, at module level or inside functions."""
    seen: list[str] = []
    stack = [start]
    while stack:
        name = stack.pop()
        path = ROOT / Path(*name.split('.'))
        path = path.with_suffix('.py') if path.with_suffix('.py').exists() else path / \
            '__init__.py'
        if name in seen or not path.exists():
            continue
        seen.append(name)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f'{node.module}.{a.name}' for a in node.names]
            else:
                continue
            for full in names:
                parts = full.split('.')
                if parts[0] == 'uw_dataset':
                    stack += ['.'.join(parts[:i]) for i in range(2, len(parts) + 1)]
    return sorted(seen)


def test_the_render_worker_imports_only_what_blender_has():
    modules = _reachable('uw_dataset.render.worker')
    assert {'uw_dataset.render.ground_truth', 'uw_dataset.core.port',
            'uw_dataset.config.sensors'} <= set(modules)           # the walk is not blind
    assert 'uw_dataset.config.scenario' not in modules
    proc = subprocess.run([sys.executable, '-c', GUARD, ','.join(BLENDER_SIDE), *modules],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert int(proc.stdout.split()[-1]) == len(modules)


def test_the_guard_refuses_pyyaml():
    """The guard is not blind: importing PyYAML under it fails."""
    proc = subprocess.run([sys.executable, '-c', GUARD, ','.join(BLENDER_SIDE), 'yaml'],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and 'render import guard: yaml' in proc.stderr

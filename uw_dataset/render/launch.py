# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The command line that runs one of our Blender-side modules, with bpy or a Blender binary.

``render/worker.py`` and ``render/scene_builder.py`` run either as
``python -m uw_dataset.render.<module>`` (the ``bpy`` wheel in this Python) or
inside a user's Blender (``blender --background --python <module>.py -- ARGS``,
this package put on ``PYTHONPATH``). Used by the CLI (cli/render_commands.py)
and by the Dask tasks (render/dask_render.py).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ['blender_module_command']

_PACKAGE_ROOT = Path(__file__).resolve().parents[2]


def blender_module_command(module: str, args: list[str], blender: str | os.PathLike | None
                           ) -> tuple[list[str], dict[str, str]]:
    """Return (argv, environment) running ``uw_dataset.render.<module> ARGS``."""
    env = dict(os.environ)
    if blender is None:
        return [sys.executable, '-m', f'uw_dataset.render.{module}', *args], env
    script = _PACKAGE_ROOT / 'uw_dataset' / 'render' / f'{module}.py'
    env['PYTHONPATH'] = str(_PACKAGE_ROOT)   # only ours: not this Python's packages
    return [str(blender), '--background', '--python-exit-code', '2', '--python', str(script),
            '--', *args], env

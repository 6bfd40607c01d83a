# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Run one of our Blender-side modules, with bpy or a Blender binary.

``render/worker.py`` and ``render/scene_builder.py`` run either as
``python -m uw_dataset.render.<module>`` (the ``bpy`` wheel in this Python) or
inside a user's Blender (``blender --background --python <module>.py -- ARGS``,
this package put on ``PYTHONPATH``). Used by the pipeline (pipeline/render.py,
pipeline/scene.py), the Dask tasks (render/dask_render.py) and tools/.

:func:`run_blender` reads the child's stdout and stderr concurrently (a Blender that
writes much to stderr cannot fill the pipe and stall), passes SIGINT and SIGTERM on
to the child while it runs and returns once it is gone, so that a killed command
leaves no render behind (each frame's files are written atomically, and a rerun
resumes).
"""
from __future__ import annotations

import collections
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any, Callable

__all__ = ['blender_module_command', 'run_blender', 'BlenderFailed']

_HERE = Path(__file__).resolve().parent           # uw_dataset/render
_PACKAGE_ROOT = _HERE.parents[1]


class BlenderFailed(RuntimeError):
    """The Blender-side module exited non-zero; ``code`` and its last error line."""

    def __init__(self, code: int, line: str) -> None:
        super().__init__(line)
        self.code = code


def blender_module_command(module: str, args: list[str], blender: str | os.PathLike | None
                           ) -> tuple[list[str], dict[str, str]]:
    """Return (argv, environment) running ``uw_dataset.render.<module> ARGS``."""
    env = dict(os.environ)
    if blender is None:
        return [sys.executable, '-m', f'uw_dataset.render.{module}', *args], env
    script = _HERE / f'{module}.py'
    env['PYTHONPATH'] = str(_PACKAGE_ROOT)   # only ours: not this Python's packages
    return [str(blender), '--background', '--python-exit-code', '2', '--python', str(script),
            '--', *args], env


def _forwarding(proc: subprocess.Popen, received: list[int]) -> Any:
    """Install SIGINT/SIGTERM handlers that signal the child; returns the previous ones."""
    if threading.current_thread() is not threading.main_thread():
        return {}

    def forward(signum: int, frame: Any) -> None:
        received.append(signum)
        if proc.poll() is None:
            proc.send_signal(signum)

    return {sig: signal.signal(sig, forward) for sig in (signal.SIGINT, signal.SIGTERM)}


def run_blender(module: str, job_path: Path, blender: str | os.PathLike | None,
                on_line: Callable[[str], None] = lambda line: None,
                stderr_lines: int = 200) -> None:
    """Run ``uw_dataset.render.<module> JOB``; each stdout line goes to ``on_line``.

    Raises :class:`BlenderFailed` with the last ``uw_dataset`` line of stderr (else its
    last line) when the child exits non-zero. A SIGINT or SIGTERM received meanwhile is
    passed on to the child; once it has gone, SIGINT raises KeyboardInterrupt and
    SIGTERM exits with 143 (128 + SIGTERM), as the signal would have without us.
    """
    cmd, env = blender_module_command(module, [str(job_path)], blender)
    # errors='replace': Blender's importers echo a user's file's bytes in their warnings
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            errors='replace', env=env, bufsize=1)
    tail: collections.deque[str] = collections.deque(maxlen=stderr_lines)
    ours: collections.deque[str] = collections.deque(maxlen=1)

    def drain() -> None:
        for line in proc.stderr:                # type: ignore[union-attr]
            tail.append(line.rstrip('\n'))
            if line.startswith('uw_dataset'):
                ours.append(line.rstrip('\n'))

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    received: list[int] = []
    previous = _forwarding(proc, received)
    try:
        for line in proc.stdout:                # type: ignore[union-attr]
            on_line(line)
        code = proc.wait()
    except BaseException:                       # on_line raised: do not leave the child
        proc.send_signal(signal.SIGINT)
        proc.wait()
        raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        reader.join(timeout=5.0)
    if signal.SIGTERM in received:
        raise SystemExit(128 + signal.SIGTERM)
    if signal.SIGINT in received or code == -signal.SIGINT:
        raise KeyboardInterrupt
    if code != 0:
        lines = [x for x in tail if x.strip()]
        last = (list(ours) or lines or [f'exit code {code}'])[-1]
        if code < 0 and not ours:               # killed by a signal: Blender itself crashed
            last = f'Blender crashed ({signal.Signals(-code).name}); its last line: {last.strip()}'
        raise BlenderFailed(code, last)

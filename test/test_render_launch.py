# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""render/launch.py: Blender's output drained concurrently, signals passed on to it."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

from uw_dataset.render.launch import BlenderFailed, run_blender


def _fake_blender(tmp_path: Path, body: str) -> Path:
    """An executable that stands in for a Blender binary (it ignores Blender's arguments)."""
    path = tmp_path / 'blender'
    path.write_text(f'#!{sys.executable}\nimport sys, os, signal, time\n' + textwrap.dedent(body))
    path.chmod(0o755)
    return path


def test_much_stderr_does_not_stall_and_the_last_error_line_is_reported(tmp_path):
    # 4 MB on stderr before any stdout: a reader of stdout alone would block the child forever
    blender = _fake_blender(tmp_path, '''
        sys.stderr.write(('Blender log line ' * 8 + '\\n') * 30000)
        sys.stderr.flush()
        for i in range(3):
            print(f'uw_dataset: frame {i + 1}/3 cam0 stamp={i} 0.10 s', flush=True)
        sys.stderr.write('uw_dataset render worker: render failed: RuntimeError()\\n')
        sys.exit(3)
    ''')
    lines: list[str] = []
    errors: list[BaseException] = []

    def run() -> None:
        try:
            run_blender('worker', tmp_path / 'job.json', blender, lines.append)
        except BlenderFailed as exc:
            errors.append(exc)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=60)
    assert not thread.is_alive(), 'run_blender stalled on a full stderr pipe'
    assert len(errors) == 1 and isinstance(errors[0], BlenderFailed)
    assert errors[0].code == 3
    assert str(errors[0]) == 'uw_dataset render worker: render failed: RuntimeError()'
    assert [x.split()[2] for x in lines] == ['1/3', '2/3', '3/3']


def test_sigterm_is_passed_to_blender_and_we_leave_after_it_with_143(tmp_path):
    marker = tmp_path / 'child_got_sigterm'
    blender = _fake_blender(tmp_path, f'''
        def stop(signum, frame):
            open({str(marker)!r}, 'w').write(str(signum))
            sys.exit(0)
        signal.signal(signal.SIGTERM, stop)
        print('uw_dataset: ready', flush=True)
        time.sleep(60)
    ''')
    parent = subprocess.Popen(
        [sys.executable, '-c', 'import sys; from pathlib import Path; '
         'from uw_dataset.render.launch import run_blender; '
         f'run_blender("worker", Path("job.json"), {str(blender)!r}, '
         'lambda line: print(line, end="", flush=True))'],
        stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    assert parent.stdout is not None
    assert parent.stdout.readline().startswith('uw_dataset: ready')
    os.kill(parent.pid, signal.SIGTERM)
    assert parent.wait(timeout=30) == 143
    assert marker.read_text() == str(int(signal.SIGTERM))

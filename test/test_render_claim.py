# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""One renderer per frame: the frame lock of the render worker (render/frame_files.py; no
Blender needed)."""
from __future__ import annotations

import errno
import json
import threading
import time

from uw_dataset.render import frame_files
from uw_dataset.render.job import frame_files as files_of, is_done


def _finish(files):
    for kind, path in files.items():
        if kind != 'done':
            path.write_bytes(b'x')
    files['done'].write_text(json.dumps({'files': [str(p) for k, p in files.items()
                                                   if k != 'done']}))


def test_a_second_renderer_waits_for_the_first_and_then_finds_the_frame_done(tmp_path):
    files = files_of(tmp_path, 'cam0', 100)
    inside, order = threading.Event(), []

    def first():
        with frame_files.claim(files):
            inside.set()
            time.sleep(0.5)
            _finish(files)
            order.append('first done')

    thread = threading.Thread(target=first)
    thread.start()
    inside.wait(5)
    start = time.monotonic()
    with frame_files.claim(files):
        waited = time.monotonic() - start
        order.append('second in')
        assert is_done(files)             # so _render_index skips the frame
    thread.join()
    assert order == ['first done', 'second in'] and waited > 0.3
    assert list(tmp_path.rglob('.*')) == []      # the lock is gone once the frame is done


def test_the_lock_of_an_unfinished_frame_stays_and_is_free_again(tmp_path):
    files = files_of(tmp_path, 'cam0', 100)
    try:
        with frame_files.claim(files):
            raise RuntimeError('render failed')
    except RuntimeError:
        pass
    assert [p.name for p in tmp_path.rglob('.*')] == ['.100.lock']
    start = time.monotonic()
    with frame_files.claim(files):                   # not held by anyone any more
        pass
    assert time.monotonic() - start < 1.0


def test_a_file_system_without_locks_renders_with_one_warning(tmp_path, monkeypatch, capsys):
    def no_locks(stream, operation):
        raise OSError(errno.ENOLCK, 'No locks available')

    monkeypatch.setattr(frame_files.fcntl, 'flock', no_locks)
    monkeypatch.setattr(frame_files, '_WARNED', set())
    for stamp in (1, 2):
        with frame_files.claim(files_of(tmp_path, 'cam0', stamp)):
            pass
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and 'no file locks here (No locks available)' in err[0]

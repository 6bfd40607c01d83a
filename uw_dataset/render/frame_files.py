# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker's frame files: temporary names, locks, room on the disk, arrays.

Every file of a frame is written under a temporary name unique to its writer
(``.<name>.tmp-<host>-<pid><suffix>``) and renamed when whole; one process renders a
frame at a time (an flock on ``.<stamp>.lock``); a frame starts only where it fits.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import socket
import sys
from pathlib import Path

import numpy as np

from uw_dataset.render.job import JobError, is_done

__all__ = ['tmp_path', 'abandoned', 'writer_name', 'claim', 'check_room', 'save_arrays',
           'FRAME_BYTES_PER_PIXEL', 'FILE_BYTES_PER_PIXEL']

_HOST = socket.gethostname().replace('-', '_')
_WARNED: set[str] = set()
# the most a frame's files take a pixel (float EXRs of A, B and the passes, the .npy
# ground truth), and its largest file: Blender does not report a failed image write, so
# a frame starts only where it fits, and a full disk stops the render between frames
FRAME_BYTES_PER_PIXEL = 200
FILE_BYTES_PER_PIXEL = 100


def tmp_path(path: Path) -> Path:
    """Temporary name: ``.<name>.tmp-<host>-<pid><suffix>`` (unique per writer)."""
    return path.with_name(f'.{path.name}.tmp-{_HOST}-{os.getpid()}{path.suffix}')


def abandoned(path: Path) -> bool:
    """Whether a temporary file's writer is gone (same host, no such process)."""
    try:
        host, pid = path.name.rsplit('.tmp-', 1)[1].split('.')[0].rsplit('-', 1)
        pid_number = int(pid)
    except ValueError:
        return True                      # not our naming: an old leftover
    if host != _HOST:
        return False                     # another machine's writer: not ours to judge
    try:
        os.kill(pid_number, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return pid_number == os.getpid()


def save_arrays(files: dict[str, Path], arrays: dict[str, np.ndarray]) -> None:
    """Write each array to its frame file (``.npy``) under a temporary name, then rename."""
    for kind, array in arrays.items():
        with open(tmp_path(files[kind]), 'wb') as stream:
            np.save(stream, array)
        os.replace(tmp_path(files[kind]), files[kind])


def writer_name() -> str:
    """Who renders here: the Dask worker's name (``UW_DATASET_WORKER``) or host-pid."""
    return os.environ.get('UW_DATASET_WORKER') or f'{socket.gethostname()}-{os.getpid()}'


def _warn_once(message: str) -> None:
    if message not in _WARNED:
        _WARNED.add(message)
        sys.stderr.write(message + '\n')


@contextlib.contextmanager
def claim(files: dict[str, Path]):
    """Hold the frame's lock (``.<stamp>.lock``, flock) while rendering it.

    One renderer per frame, whatever runs them: a render process orphaned by a
    dead Dask worker finishes its frame while the retried task waits here, then
    finds the frame done and skips it -- so no final name is written twice. The
    kernel releases the lock of a killed process. The lock file is removed only
    once the frame is done (whoever takes the lock re-checks that first).
    """
    lock = files['done'].with_name(f'.{files["done"].name.split(".")[0]}.lock')
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, 'a') as stream:
        try:
            fcntl.flock(stream, fcntl.LOCK_EX)
        except OSError as exc:      # e.g. an NFS mount without a lock daemon: ENOLCK
            if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                raise
            _warn_once(f'uw_dataset: warning: {lock.parent}: no file locks here ({exc.strerror});'
                       ' frames are not protected against two renderers at once')
        try:
            yield
        finally:
            if is_done(files):
                lock.unlink(missing_ok=True)


def check_room(folder: Path, width: int, height: int) -> None:
    """Raise JobError unless a ``width`` x ``height`` frame fits the disk and the size limit."""
    import resource
    import shutil
    folder.mkdir(parents=True, exist_ok=True)
    need, free = width * height * FRAME_BYTES_PER_PIXEL, shutil.disk_usage(folder).free
    if free < need:
        raise JobError(f'{folder}: {free / 1e6:.1f} MB free, a {width}x{height} frame needs '
                       f'up to {need / 1e6:.1f} MB (the disk is full): free space and rerun, '
                       'every finished frame is kept')
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if limit != resource.RLIM_INFINITY and limit < width * height * FILE_BYTES_PER_PIXEL:
        raise JobError(f'{folder}: the file size limit ({limit} bytes) is below what a '
                       f'{width}x{height} frame\'s images need (a file size limit was hit): '
                       'raise it and rerun, every finished frame is kept')

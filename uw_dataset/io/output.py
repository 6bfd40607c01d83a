# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Output folders that never lose data and never look complete when they are not.

Files are written under a temporary name in the destination folder and renamed
into place (atomic on POSIX), so a reader sees either the old file, the new one,
or nothing -- never a truncated file under a final name.
"""
from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path
from typing import Any, BinaryIO, Callable, Iterator

from uw_dataset.errors import OutputError

__all__ = ['atomic_write', 'atomic_write_text', 'atomic_write_json', 'output_folder',
           'remove_stale_temporaries']


def atomic_write(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """Call ``write(stream)`` on a temporary file, then rename it to ``path``."""
    path = Path(path)
    tmp = path.with_name(f'.{path.name}.tmp-{os.getpid()}')
    try:
        with open(tmp, 'wb') as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def remove_stale_temporaries(folder: Path) -> int:
    """Delete temporary files a killed writer left in ``folder`` (``.<name>.tmp-<pid>``).

    Only call this where no other process writes at the same time. Returns the count.
    """
    count = 0
    for path in Path(folder).glob('.*.tmp-*'):
        if path.is_file():
            path.unlink()
            count += 1
    return count


def atomic_write_text(path: Path, text: str) -> None:
    """Write UTF-8 text atomically."""
    atomic_write(path, lambda stream: stream.write(text.encode('utf-8')))


def atomic_write_json(path: Path, data: Any) -> None:
    """Write a record as indented JSON with a final newline (the records under OUT)."""
    import json
    atomic_write_text(path, json.dumps(data, indent=1) + '\n')


@contextlib.contextmanager
def output_folder(path: str | Path, *, markers: tuple[str, ...],
                  overwrite: bool) -> Iterator[Path]:
    """Open ``path`` as an output folder for a run that writes the files ``markers``.

    An existing folder holding any of ``markers`` (a finished or interrupted
    earlier run) is only reused with ``overwrite``; an existing non-empty folder
    without them is refused (it is somebody else's data).
    If the run fails, a folder this call created is removed again, so no
    half-written output is left behind; files of an existing folder are kept.

    Raises:
        OutputError: If the folder cannot be used without losing data.
    """
    path = Path(path)
    created = False
    if path.exists():
        if not path.is_dir():
            raise OutputError(f'{path}: exists and is not a folder')
        found = [m for m in markers if (path / m).exists()]
        if found:
            if not overwrite:
                raise OutputError(f'{path}: already holds a dataset ({found[0]}); pass '
                                  '--overwrite to replace it')
        elif any(path.iterdir()):
            raise OutputError(f'{path}: folder is not empty and holds no dataset; refusing '
                              'to write into it')
    else:
        try:
            path.mkdir(parents=True)
        except OSError as exc:
            raise OutputError(f'{path}: cannot create output folder: {exc.strerror}') from None
        created = True
    try:
        yield path
    except BaseException:
        if created:
            shutil.rmtree(path, ignore_errors=True)
        raise

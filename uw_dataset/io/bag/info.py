# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset info BAG``: topics, types, counts, rates and duration of a bag."""
from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Iterator

from uw_dataset.errors import (DISK_FULL_TEXT, DatasetError, OutputError, UwDatasetError,
                               disk_full)

__all__ = ['bag_summary', 'reading_bag', 'reading_folder']


@contextlib.contextmanager
def reading_bag(path: Path, dst: Path | None = None) -> Iterator[None]:
    """Turn whatever a malformed bag makes its reader raise into one DatasetError line.

    A bag is untrusted input: random bytes, a truncated chunk or a hostile
    ``metadata.yaml`` make rosbags (and the YAML, zstd, lz4 and SQLite below it)
    raise anything from UnicodeDecodeError to struct.error. Our own errors pass
    through; a failure to write ``dst`` (disk full) is an OutputError.
    """
    try:
        yield
    except UwDatasetError:
        raise
    except OSError as exc:
        full = disk_full(exc)
        if dst is not None and (full or (exc.filename and
                                         str(exc.filename).startswith(str(dst)))):
            why = f' ({DISK_FULL_TEXT})' if full else ''
            raise OutputError(f'{dst}: cannot write: {exc.strerror or exc}{why}') from None
        raise DatasetError(f'{path}: cannot read bag: {exc.strerror or exc}') from None
    except Exception as exc:  # noqa: BLE001 - any decoder error of untrusted bytes
        text = str(exc).splitlines()[0] if str(exc) else ''
        raise DatasetError(f'{path}: cannot read bag ({type(exc).__name__}'
                           f'{": " + text if text else ""})') from None


@contextlib.contextmanager
def reading_folder(path: Path) -> Iterator[None]:
    """Turn what a malformed EuRoC folder makes our readers raise into one DatasetError.

    A folder from elsewhere is untrusted input like a bag: a sensor.yaml without a key,
    a cell that is not a number, a file that is not text. Our own errors and OSErrors
    (a full disk) pass through.
    """
    try:
        yield
    except (UwDatasetError, OSError):
        raise
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as exc:
        text = str(exc).splitlines()[0] if str(exc) else ''
        raise DatasetError(f'{path}: malformed EuRoC folder ({type(exc).__name__}'
                           f'{": " + text[:200] if text else ""})') from None


def bag_summary(path: Path) -> str:
    """Return a human-readable summary of a rosbag2 (or ROS 1) bag, read with rosbags."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.rosbag1 import ReaderError as Rosbag1Error
    from rosbags.rosbag2 import ReaderError as Rosbag2Error

    path = Path(path)
    if not path.exists():
        raise DatasetError(f'{path}: no such bag')
    try:
        with reading_bag(path), AnyReader([path]) as reader:
            duration_ns = reader.duration if reader.message_count else 0
            lines = [f'bag:      {path}',
                     f'duration: {duration_ns / 1e9:.3f} s',
                     f'start:    {reader.start_time / 1e9:.9f} s',
                     f'messages: {reader.message_count}',
                     '',
                     f'{"topic":<32} {"type":<34} {"count":>8} {"rate_hz":>9}']
            first: dict[str, int] = {}
            last: dict[str, int] = {}
            for conn, stamp, _ in reader.messages():
                first.setdefault(conn.topic, stamp)
                last[conn.topic] = stamp
            for conn in sorted(reader.connections, key=lambda c: c.topic):
                count = conn.msgcount
                span = (last.get(conn.topic, 0) - first.get(conn.topic, 0)) / 1e9
                rate = (count - 1) / span if count > 1 and span > 0 else 0.0
                lines.append(f'{conn.topic:<32} {conn.msgtype:<34} {count:>8} {rate:>9.3f}')
    except (AnyReaderError, Rosbag1Error, Rosbag2Error, OSError) as exc:
        raise DatasetError(f'{path}: cannot read bag: {exc}') from None
    return '\n'.join(lines) + '\n'

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Exceptions raised by uw_dataset.

Every error a user can cause derives from :class:`UwDatasetError`; the command
line prints those as one line and exits with a non-zero code.
"""
from __future__ import annotations

import errno

__all__ = ['UwDatasetError', 'ConfigError', 'OutputError', 'DatasetError', 'disk_full',
           'DISK_FULL_TEXT']

# what a failed write on a full disk (ENOSPC), past a file size limit (EFBIG) or over a
# quota (EDQUOT) adds to its one error line
DISK_FULL_TEXT = 'the disk is full or a file size limit was hit'


def disk_full(exc: OSError) -> bool:
    """Whether ``exc`` is a write that failed for want of space."""
    return exc.errno in (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)


class UwDatasetError(Exception):
    """Root of all errors uw_dataset raises on purpose."""


class ConfigError(UwDatasetError, ValueError):
    """A scenario file or option is malformed or inconsistent."""


class OutputError(UwDatasetError, OSError):
    """An output location cannot be written without losing data."""


class DatasetError(UwDatasetError, ValueError):
    """A dataset folder on disk is missing files or is malformed."""

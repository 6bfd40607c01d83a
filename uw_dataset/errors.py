# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Exceptions raised by uw_dataset.

Every error a user can cause derives from :class:`UwDatasetError`; the command
line prints those as one line and exits with a non-zero code.
"""
from __future__ import annotations

__all__ = ['UwDatasetError', 'ConfigError', 'OutputError', 'DatasetError']


class UwDatasetError(Exception):
    """Root of all errors uw_dataset raises on purpose."""


class ConfigError(UwDatasetError, ValueError):
    """A scenario file or option is malformed or inconsistent."""


class OutputError(UwDatasetError, OSError):
    """An output location cannot be written without losing data."""


class DatasetError(UwDatasetError, ValueError):
    """A dataset folder on disk is missing files or is malformed."""

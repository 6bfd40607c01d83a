# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ``--slurm`` file of ``render``: dask-jobqueue's SLURMCluster options, read safely."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from uw_dataset.config.yaml_loader import load_yaml_file
from uw_dataset.render.dask_render import ClusterError

__all__ = ['read_slurm_options']


def read_slurm_options(path: Path) -> tuple[int, dict[str, Any]]:
    """Read a ``--slurm`` file: (workers, the rest as SLURMCluster keyword arguments).

    Read within the scenario file's input limits (base/untrusted.py); a mapping of
    option names, ``workers`` a positive integer (default 1).
    """
    options = load_yaml_file(path, error=lambda text: ClusterError(f'--slurm {text}')) or {}
    if not isinstance(options, dict):
        raise ClusterError(f'--slurm {path}: expected a mapping of SLURMCluster options, got '
                           f'{type(options).__name__}')
    for key in options:
        if not isinstance(key, str) or not key.isidentifier():
            raise ClusterError(f'--slurm {path}: {str(key)[:40]!r} is not an option name')
    count = options.pop('workers', 1)
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 100_000:
        raise ClusterError(f'--slurm {path}: workers: expected an integer from 1 to 100000, '
                           f'got {str(count)[:40]!r}')
    return count, options

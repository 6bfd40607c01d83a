# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset estimator-config OUT --for STACK``: a VIO stack's files from a dataset.

The rig (io/estimators/rig.py) of one vehicle becomes the stack's own calibration and
settings (io/estimators/<stack>.py). The files are written into a hidden folder beside
``DIR`` and renamed when complete, so ``DIR`` is whole or absent; an existing ``DIR`` is
replaced only with ``overwrite``.
"""
from __future__ import annotations

import shutil
from pathlib import Path

from uw_dataset.errors import ConfigError, OutputError
from uw_dataset.io.estimators import WRITERS, read_rig
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['estimator_config', 'STACKS']

STACKS = tuple(WRITERS)


def estimator_config(out: Path, stack: str, folder: Path | None = None, *, vehicle: str = '0',
                     noise_scale: float = 1.0, overwrite: bool = False) -> list[Path]:
    """Write ``stack``'s files for vehicle ``vehicle`` of dataset ``out``; returns them.

    ``folder`` defaults to ``OUT/estimators/<stack>``; ``noise_scale`` multiplies every
    IMU noise figure (1: the dataset's true model; the stacks' own EuRoC files inflate
    them for unmodelled effects a simulation does not have).
    """
    if stack not in WRITERS:
        raise ConfigError(f'--for {stack}: expected one of {", ".join(STACKS)}')
    if not noise_scale > 0.0:
        raise ConfigError(f'--noise-scale: must be > 0, got {noise_scale}')
    rig = read_rig(Path(out), vehicle)
    folder = Path(folder) if folder is not None else DatasetLayout(Path(out)).estimators(stack)
    if folder.exists() and not overwrite and (not folder.is_dir() or any(folder.iterdir())):
        raise OutputError(f'{folder}: exists; pass --overwrite to replace it')
    staging = folder.parent / f'.{folder.name}.partial'
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    try:
        written = WRITERS[stack](rig, staging, noise_scale)
        if folder.exists():
            shutil.rmtree(folder) if folder.is_dir() else folder.unlink()
        staging.rename(folder)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return [folder / path.name for path in written]

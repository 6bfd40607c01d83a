# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``bag``: ``OUT/bag/``, the rosbag2 (MCAP) bag of a dataset folder."""
from __future__ import annotations

import logging
from pathlib import Path

from uw_dataset.base.naming import GROUND_TRUTH_TF
from uw_dataset.errors import OutputError
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.simulate import load_simulated

__all__ = ['bag']

LOG = logging.getLogger(__name__)


def bag(out: Path, *, compression: str = 'zstd', overwrite: bool = False,
        topics: list[str] | None = None,
        ground_truth_tf: str = GROUND_TRUTH_TF) -> dict[str, int]:
    """Build the bag; returns messages per topic (``ground_truth_tf``: build_bag's)."""
    from uw_dataset.io.bag.export import build_bag

    layout = DatasetLayout(out)
    load_simulated(out)
    if layout.bag.exists() and not overwrite:
        raise OutputError(f'{layout.bag}: bag already exists; pass --overwrite to rebuild it')
    counts = build_bag(out, layout.bag, compression=compression, select=topics,
                       overwrite=overwrite, scenario_file=layout.resolved,
                       ground_truth_tf=ground_truth_tf)
    LOG.info('wrote %s: %d messages on %d topics', layout.bag, sum(counts.values()),
             len(counts))
    return counts

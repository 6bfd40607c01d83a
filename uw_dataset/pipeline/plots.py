# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``plots``: the VCS and sensor plots of a simulated dataset into ``OUT/plots/``."""
from __future__ import annotations

from pathlib import Path

from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.simulate import load_simulated

__all__ = ['plot']


def plot(out: Path) -> list[Path]:
    """Draw the plots; returns the written files."""
    from uw_dataset.io.trajectory_csv import read_events, read_trajectory
    from uw_dataset.plot.sensors import plot_sensors
    from uw_dataset.plot.vcs import plot_vcs

    layout = DatasetLayout(out)
    scenario = load_simulated(out)
    first = scenario.vehicles[0].id
    stamps, data = read_trajectory(layout.trajectory(first))
    events = read_events(layout.events(first))
    written = plot_vcs(layout.plots, scenario, stamps, data, events)
    if layout.mav(first).is_dir() or len(scenario.vehicles) > 1:
        written += plot_sensors(layout, scenario)
    return written

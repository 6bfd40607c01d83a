# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Shared fixtures: bundled scenarios and cached simulations."""
from __future__ import annotations

import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config'


# the files that start ROS 2 graphs (DDS on fixed domain ids): one worker runs them in turn
ROS_GRAPH_FILES = {'test_nodes.py', 'test_nodes_acoustic.py', 'test_teleop.py',
                   'test_node_parameters.py'}


def pytest_collection_modifyitems(config, items):
    """Keep each file on one worker (its module fixtures built once), the ROS files on one.

    With pytest-xdist (``-n 2 --dist loadgroup`` in setup.cfg) two workers take whole
    groups: a file, or all ROS graph files together. Without xdist the mark is inert.
    """
    for item in items:
        name = item.path.name
        item.add_marker(pytest.mark.xdist_group('ros_graph' if name in ROS_GRAPH_FILES
                                                else name))


@functools.lru_cache(maxsize=None)
def simulated(name: str):
    """Simulate a bundled scenario once per test session."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.core.simulate import simulate

    scenario = load_scenario(CONFIG / name)
    return scenario, simulate(scenario)


@pytest.fixture
def config_dir() -> Path:
    return CONFIG

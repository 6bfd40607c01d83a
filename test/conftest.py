# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Shared fixtures: bundled scenarios and cached simulations."""
from __future__ import annotations

import fcntl
import functools
import os
import tempfile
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


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """Run a ROS graph file's test alone: the other worker waits (a file lock, shared/own).

    Their paced runs follow the wall clock (the teleop test holds the stick 5 s of wall
    time at real_time_factor 1): a render on the other core delayed the pilot by 3.9 s in
    one run. Every other test takes the lock shared, so those still run two at a time.
    Fixture setup and teardown are inside the protocol: a module's render is covered too.
    """
    run = os.environ.get('PYTEST_XDIST_TESTRUNUID')
    if run is None:                     # one process: nothing runs beside the test
        yield
        return
    alone = item.path.name in ROS_GRAPH_FILES
    with open(Path(tempfile.gettempdir()) / f'uw_dataset_tests_{run}.lock', 'a') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX if alone else fcntl.LOCK_SH)
        yield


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

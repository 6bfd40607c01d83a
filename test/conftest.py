# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Shared fixtures: bundled scenarios and cached simulations."""
from __future__ import annotations

import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config'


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

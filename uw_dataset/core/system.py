# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Plant and controller of one vehicle, built and checked from a scenario.

Kept apart from :mod:`uw_dataset.core.simulate` (numba) so that ``uw-dataset
check`` validates a scenario, controller design included, without compiling or
importing the simulation kernels.
"""
from __future__ import annotations

import dataclasses

from uw_dataset.config.fossen import FossenConfig, FossenControllerConfig
from uw_dataset.config.scenario import ControllerConfig, Scenario
from uw_dataset.core.controller import ControllerDesign, design_controller
from uw_dataset.core.fossen import FossenModel, fossen_model
from uw_dataset.core.fossen_control import FossenDesign, design_fossen
from uw_dataset.core.vehicle import ThesisModel, vehicle_model
from uw_dataset.errors import ConfigError

__all__ = ['System', 'build_system', 'build_systems']


@dataclasses.dataclass(frozen=True)
class System:
    """Plant and controller built from a scenario (validated, stable)."""

    plant: ThesisModel | FossenModel
    design: ControllerDesign | FossenDesign


def build_system(scenario: Scenario, vehicle: int = 0) -> System:
    """Build the plant and controller of a vehicle; raises ConfigError if unusable."""
    spec = scenario.vehicles[vehicle]
    try:
        if isinstance(spec.vehicle, FossenConfig):
            assert isinstance(spec.controller, FossenControllerConfig)
            fossen = fossen_model(spec.vehicle, scenario.environment)
            return System(plant=fossen, design=design_fossen(fossen, spec.controller))
        assert isinstance(spec.controller, ControllerConfig)
        plant = vehicle_model(spec.vehicle)
        return System(plant=plant, design=design_controller(plant, spec.controller))
    except ConfigError as exc:
        if len(scenario.vehicles) == 1:
            raise
        raise ConfigError(f'vehicles[{vehicle}].{exc}') from None


def build_systems(scenario: Scenario, source: str, *, offline: bool = True) -> list[System]:
    """Build every vehicle's system and read its pilot file, before anything is written.

    ``offline``: a velocity reference must name its pilot file (live runs take the
    setpoints from the teleop bridge instead).

    Raises:
        ConfigError: One line naming ``source`` (the scenario file) and the field, or the
            pilot file and its line.
    """
    from uw_dataset.core.pilot import read_pilot
    systems = []
    for i, spec in enumerate(scenario.vehicles):
        try:
            systems.append(build_system(scenario, i))
        except ConfigError as exc:
            raise ConfigError(f'{source}: {exc}') from None
        if spec.reference is None:
            continue
        if spec.reference.file is not None:
            read_pilot(spec.reference.file, scenario.rates.sim_hz)
        elif offline:
            where = 'reference' if len(scenario.vehicles) == 1 else f'vehicles[{i}].reference'
            raise ConfigError(f'{source}: {where}.file: an offline run of a velocity reference '
                              'needs the pilot file (the teleop_bridge node records one)')
    return systems

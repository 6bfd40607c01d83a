# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Plant model: the thesis's published poles and controllability (section 2.3-2.4)."""
from __future__ import annotations

import numpy as np

from uw_dataset.config.scenario import parse_scenario
from uw_dataset.core.vehicle import controllability_matrix, vehicle_model

THESIS_POLES = [0, -0.07854, 0, -0.07854, 0, -0.07854, 0, -0.00358, 0, -0.00358, 0, -0.00358]


def _vehicle(**vehicle):
    return parse_scenario({'sequence': {'id': '01', 'duration_s': 1}, 'vehicle': vehicle,
                           'waypoints': {'poses': [[0] * 6, [1] * 6]}}).vehicle


def test_thesis_preset_reproduces_published_open_loop_poles():
    model = vehicle_model(_vehicle(preset='thesis'))
    poles = np.round(np.sort(model.open_loop_poles.real), 5)
    np.testing.assert_array_equal(poles, np.sort(THESIS_POLES))
    # and the poles sit on the DOF they belong to (eq. 2.8 block structure)
    np.testing.assert_array_equal(np.round(np.diag(model.A)[1::2], 5), THESIS_POLES[1::2])


def test_controllability_matrix_is_12_by_72_with_rank_12():
    model = vehicle_model(_vehicle(preset='thesis'))
    ctrb = controllability_matrix(model.A, model.B)
    assert ctrb.shape == (12, 72)
    assert np.linalg.matrix_rank(ctrb) == 12


def test_seawater_preset_is_water_and_neutrally_buoyant():
    cfg = _vehicle(preset='seawater')
    assert cfg.fluid_density_kg_m3 == 1025.0
    volume = 4.0 / 3.0 * np.pi * cfg.radius_m ** 3
    assert abs(cfg.mass_kg - cfg.fluid_density_kg_m3 * volume) < 0.01
    assert abs(cfg.added_mass_kg - 0.5 * cfg.mass_kg) < 0.01
    model = vehicle_model(cfg)
    # secant drag at the cruise speed: force at 0.5 m/s equals 1/2 rho C_d A v^2
    quadratic = 0.5 * 1025.0 * 0.47 * np.pi * 0.3 ** 2 * 0.5 ** 2
    assert abs(model.linear_damping_n_s_per_m * 0.5 - quadratic) < 1e-9


def test_explicit_parameters_override_the_preset():
    model = vehicle_model(_vehicle(preset='thesis', mass_kg=40.0))
    assert abs(model.damping[0] - (-np.pi / 2 / 40.0)) < 1e-12
    assert abs(model.gain[3] - 1.0 / (0.4 * 40.0)) < 1e-12

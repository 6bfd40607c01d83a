# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Named parameter sets for the vehicle and the controller.

``thesis`` reproduces the published model exactly (section 2 of the thesis):
a 20 kg sphere of radius 1 m in a fluid of density 1 kg/m^3 -- not water, but the
values that give the published open-loop poles. ``seawater`` is a physically
meaningful vehicle: a neutrally buoyant 0.6 m sphere in sea water with added mass
and drag linearised at a cruise speed.
"""
from __future__ import annotations

import math
from typing import Any

__all__ = ['VEHICLE_PRESETS', 'CONTROLLER_PRESETS', 'FOSSEN_PRESETS', 'FOSSEN_CONTROLLER_PRESETS']

_SEAWATER_DENSITY = 1025.0
_SEAWATER_RADIUS = 0.3
_SEAWATER_VOLUME = 4.0 / 3.0 * math.pi * _SEAWATER_RADIUS ** 3

VEHICLE_PRESETS: dict[str, dict[str, Any]] = {
    # Thesis section 2.3: m = 20 kg, r = 1 m, rho = 1, C_d = 1, zeta at 5 degC.
    # The thesis replaces the quadratic drag 1/2 rho C_d A v^2 by 1/2 rho C_d A v,
    # i.e. the secant linearisation at a reference speed of 1 m/s.
    'thesis': {
        'mass_kg': 20.0,
        'radius_m': 1.0,
        'added_mass_kg': 0.0,
        'fluid_density_kg_m3': 1.0,
        'drag_coefficient': 1.0,
        'drag_reference_speed_m_s': 1.0,
        'dynamic_viscosity_pa_s': 1.5193e-3,
    },
    # Sea water (35 PSU, 5 degC): rho = 1025 kg/m^3, mu = 1.6e-3 Pa s.
    # Neutrally buoyant sphere of radius 0.3 m (mass = rho V = 115.9 kg), added
    # mass of a sphere 1/2 rho V, C_d = 0.47 (sphere, Re ~ 1e5), drag linearised
    # with the secant at 0.5 m/s cruise speed (exact drag force at cruise).
    'seawater': {
        'mass_kg': round(_SEAWATER_DENSITY * _SEAWATER_VOLUME, 3),
        'radius_m': _SEAWATER_RADIUS,
        'added_mass_kg': round(0.5 * _SEAWATER_DENSITY * _SEAWATER_VOLUME, 3),
        'fluid_density_kg_m3': _SEAWATER_DENSITY,
        'drag_coefficient': 0.47,
        'drag_reference_speed_m_s': 0.5,
        'dynamic_viscosity_pa_s': 1.6e-3,
    },
}

CONTROLLER_PRESETS: dict[str, dict[str, Any]] = {
    # Thesis section 2.4.4-2.4.5: LQR weights, input-dynamics poles. The thesis
    # gives no values for the v1 limits; ours saturate u at 10 N (translation)
    # and 5 N m (rotation): in steady state u = v1 / |lambda|.
    'thesis': {
        'Q': [100.0, 2000.0] * 6,
        'R': [0.005, 0.005, 0.005, 0.05, 0.05, 0.05],
        'input_poles': [-8.0, -8.0, -10.0, -7.0, -7.0, -7.0],
        'v1_max': [80.0, 80.0, 100.0, 35.0, 35.0, 35.0],
    },
    # For the seawater vehicle: same Q, R scaled by (thesis inertia / seawater
    # inertia)^2 so that b^2 / R -- and with it the closed-loop speed -- matches the
    # thesis loop; v1 limits for 40 N thrust (top speed ~1.2 m/s against the
    # linearised drag) and 5 N m torque.
    'seawater': {
        'Q': [100.0, 2000.0] * 6,
        'R': [0.005 * (20.0 / 173.85) ** 2] * 3 + [0.05 * (8.0 / 4.172) ** 2] * 3,
        'input_poles': [-8.0, -8.0, -10.0, -7.0, -7.0, -7.0],
        'v1_max': [320.0, 320.0, 400.0, 35.0, 35.0, 35.0],
    },
}

# IMU noise, Kalibr continuous-time parameters (docs/design.md, section 5).
IMU_NOISE_PRESETS: dict[str, dict[str, float]] = {
    'none': {
        'gyroscope_noise_density': 0.0,
        'gyroscope_random_walk': 0.0,
        'accelerometer_noise_density': 0.0,
        'accelerometer_random_walk': 0.0,
    },
    # ADIS16448 as published with EuRoC (mav0/imu0/sensor.yaml of every sequence).
    'adis16448': {
        'gyroscope_noise_density': 1.6968e-04,     # rad / s / sqrt(Hz)
        'gyroscope_random_walk': 1.9393e-05,       # rad / s^2 / sqrt(Hz)
        'accelerometer_noise_density': 2.0000e-3,  # m / s^2 / sqrt(Hz)
        'accelerometer_random_walk': 3.0000e-3,    # m / s^3 / sqrt(Hz)
    },
}

# Cameras. EELY500 front camera, thesis table 5.3 / section 5.5.3: CIS VCC-HD3
# (3.45 um pixels, 1920 x 1080 output) behind a 3.4 mm f/1.7 lens, rendered at
# 1280 x 720 with the field of view of the full 1920 x 1080 active area
# (sensor width 3.45 um * 1920 = 6.624 mm).
CAMERA_PRESETS: dict[str, dict] = {
    'eely500': {
        'resolution': [1280, 720],
        'lens_mm': 3.4,
        'sensor_width_mm': 6.624,
        'f_stop': 1.7,
        'focus_distance_m': 2.0,
    },
}

# Fossen 6-DOF vehicles (vehicle: {model: fossen, preset: ...}). Body frame base_link:
# x forward, y left, z up (REP-103); the published values are in NED (x forward, y right,
# z down) and are turned into it here.
#
# bluerov2_heavy: F. von Benzon, F. F. Sorensen, E. Uth, J. Jouffroy, J. Liniger,
# S. Pedersen, "An Open-Source Benchmark Simulator: Control of a BlueROV2 Underwater
# Robot", J. Mar. Sci. Eng. 10(12), 1898 (2022), table of model parameters (after
# C.-J. Wu, "6-DoF Modelling and Control of a Remotely Operated Vehicle", Flinders
# University, 2018). CB 1 cm above CG (NED z_b = -0.01). Eight T200 thrusters; positions
# chosen so that r x d reproduces the paper's allocation matrix (horizontal moment arm
# 0.1888 m about z, vertical arms 0.218 m (roll) and 0.120 m (pitch)); +-40 N as the
# paper's thrust curve saturates. The paper models the thrusters as static; the 0.05 s
# first-order lag is ours (the T200 spins up in a few tens of ms).
_H = math.sqrt(0.5)
FOSSEN_PRESETS: dict[str, dict[str, Any]] = {
    'bluerov2_heavy': {
        'mass_kg': 13.5,
        'volume_m3': 0.0134,
        'inertia_kg_m2': [0.26, 0.23, 0.37],
        'cg_m': [0.0, 0.0, 0.0],
        'cb_m': [0.0, 0.0, 0.01],
        'added_mass': [6.36, 7.12, 18.68, 0.189, 0.135, 0.222],
        'linear_damping': [13.7, 0.0, 33.0, 0.0, 0.8, 0.0],
        'quadratic_damping': [141.0, 217.0, 190.0, 1.19, 0.47, 1.5],
        'thrusters': [
            {'position_m': [0.156, -0.111, 0.0], 'direction': [_H, _H, 0.0]},
            {'position_m': [0.156, 0.111, 0.0], 'direction': [_H, -_H, 0.0]},
            {'position_m': [-0.156, -0.111, 0.0], 'direction': [-_H, _H, 0.0]},
            {'position_m': [-0.156, 0.111, 0.0], 'direction': [-_H, -_H, 0.0]},
            {'position_m': [0.12, 0.218, 0.0], 'direction': [0.0, 0.0, 1.0]},
            {'position_m': [-0.12, 0.218, 0.0], 'direction': [0.0, 0.0, 1.0]},
            {'position_m': [0.12, -0.218, 0.0], 'direction': [0.0, 0.0, 1.0]},
            {'position_m': [-0.12, -0.218, 0.0], 'direction': [0.0, 0.0, 1.0]},
        ],
        'max_thrust_n': 40.0,
        'time_constant_s': 0.05,
    },
}

# LQR on the Fossen model linearised at rest (restoring forces compensated): Q over the
# body-frame error and velocity, (position error, velocity) per degree of freedom in the
# order x, y, z, roll, pitch, yaw; R over the six generalised forces. Chosen for an ROV's
# way of moving: cruise below 0.5 m/s (the position error is clamped at 1 m), roll and pitch
# held stiff (20 N m/rad) against the Munk moment of the added masses at speed (without it,
# (Z_wdot - X_udot) u^2 ~ 12 N m/rad at 1 m/s pitches the vehicle over), gentle yaw.
FOSSEN_CONTROLLER_PRESETS: dict[str, dict[str, Any]] = {
    'bluerov2_heavy': {
        'Q': [20.0, 8.0, 20.0, 8.0, 20.0, 8.0, 40.0, 1.0, 40.0, 1.0, 2.0, 1.0],
        'R': [0.02, 0.02, 0.02, 0.1, 0.1, 0.5],
        'max_position_error_m': 1.0,
        'max_attitude_error_rad': 0.3,
    },
}

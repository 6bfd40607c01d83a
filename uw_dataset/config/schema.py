# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The scenario file's schema, taken from the parser itself: JSON Schema and Markdown.

The parser (config/scenario.py through config/reader.py) is the only definition of
the file: :func:`keys` runs it under :func:`~uw_dataset.config.reader.recording` on
documents that use every form (the bundled demo, several vehicles, every rotation
form, an IMU noise mapping, a mesh terrain) and collects each key it reads with its
type, default and bounds. :data:`DESCRIPTIONS` says what each key means; a key the
parser reads without a description is an error (test/test_schema.py), so the
reference cannot fall behind the code.

``uw-dataset schema --json`` is a JSON Schema (draft 2020-12) for YAML editors
(yaml-language-server: ``# yaml-language-server: $schema=docs/scenario.schema.json``);
``--markdown`` is docs/scenario.md.
"""
from __future__ import annotations

import copy
import json
import math
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uw_dataset.config.reader import REQUIRED, recording

__all__ = ['Key', 'keys', 'schema_json', 'schema_markdown', 'DESCRIPTIONS']


def _demo() -> Path:
    """Return the bundled demo scenario: in the source tree, or where setup.py put it.

    ``pip install .`` puts setup.py's data_files under ``<prefix>/share/uw_dataset``
    (``sys.prefix``: the venv's); colcon under the package's ament share directory.
    """
    import sys
    tree = Path(__file__).resolve().parents[2] / 'config' / 'demo.yaml'
    for path in (tree, Path(sys.prefix) / 'share' / 'uw_dataset' / 'config' / 'demo.yaml'):
        if path.is_file():
            return path
    try:
        from ament_index_python.packages import get_package_share_directory
        path = Path(get_package_share_directory('uw_dataset')) / 'config' / 'demo.yaml'
        if path.is_file():
            return path
    except (ImportError, LookupError, ValueError, OSError):  # no ament index: not a colcon
        pass
    return tree                               # the error then names the source-tree path


DESCRIPTIONS: dict[str, str] = {
    'seed': 'Seeds every noise stream (independently per vehicle and sensor) and, by '
            'default, the world layout.',
    'sequence': 'The sequence: id, length and when it ends.',
    'sequence.id': 'Two characters of [0-9a-zA-Z] (quote it: 01 is a number in YAML); the '
                   '`seq<id>` of the thesis file names.',
    'sequence.duration_s': 'Longest sequence length, seconds.',
    'sequence.end_at_last_waypoint': 'End `hold_s` after the last waypoint is reached (else '
                                     'run the full `duration_s`).',
    'sequence.hold_s': 'Seconds held at the last waypoint before the end.',
    'sequence.start_time': 'When the sequence starts: an ISO date with its time zone '
                           '(`2025-01-01T00:00:00Z`) or nanoseconds since the epoch. Every '
                           'stamp written (EuRoC, TUM, bags, image names, the live nodes and '
                           '`/clock`) is sim time + this; `0` gives stamps from 0 (docs/ros.md).',
    'rates': 'Rates of the simulation and the default sensor rates (thesis table 3.1).',
    'rates.sim_hz': 'Simulation rate, integer; the rate of trajectory.csv.',
    'rates.imu_hz': 'Default IMU rate; `sim_hz` must be an integer multiple of it.',
    'rates.camera_hz': 'Default camera rate; `sim_hz` must be an integer multiple of it.',
    'vehicle': 'The vehicle model (a preset, then any key overrides it; the defaults below '
               'are the `thesis` preset\'s).',
    'vehicle.model': '`thesis` (the decoupled sphere of thesis 2.3, default) or `fossen` (a '
                     '6-DOF vehicle with added mass, Coriolis, damping, restoring forces and '
                     'thrusters; docs/vehicle.md).',
    'vehicle.volume_m3': 'Fossen: displaced volume; buoyancy rho g V with the environment\'s '
                         'water density.',
    'vehicle.inertia_kg_m2': 'Fossen: inertia about the centre of gravity, body frame '
                             '(3 values: the diagonal).',
    'vehicle.cg_m': 'Fossen: centre of gravity in base_link (x forward, y left, z up).',
    'vehicle.cb_m': 'Fossen: centre of buoyancy in base_link.',
    'vehicle.added_mass': 'Fossen: M_A, 6 positive values (-X_udot, -Y_vdot, ...) or the '
                          'symmetric 6x6 matrix; M_RB + M_A must be positive definite.',
    'vehicle.linear_damping': 'Fossen: D_l diagonal (N s/m, N m s), force -D_l nu_r.',
    'vehicle.quadratic_damping': 'Fossen: D_q diagonal, force -D_q |nu_r| nu_r.',
    'vehicle.max_thrust_n': 'Fossen: default thrust limit of each thruster (+-), N.',
    'vehicle.time_constant_s': 'Fossen: default first-order thruster lag (0: none).',
    'vehicle.thrusters': 'Fossen: the thrusters, each {position_m, direction, max_thrust_n, '
                         'time_constant_s}; together they must act on all six degrees of '
                         'freedom.',
    'vehicle.thrusters[].position_m': 'Where the thruster pushes, base_link.',
    'vehicle.thrusters[].direction': 'Direction of positive thrust (normalised).',
    'vehicle.thrusters[].max_thrust_n': 'This thruster\'s limit.',
    'vehicle.thrusters[].time_constant_s': 'This thruster\'s lag.',
    'reference': 'What the controller follows: the waypoints (default) or a piloted '
                 'velocity file.',
    'reference.kind': '`waypoints` or `velocity` (body-velocity setpoints from `file`, from '
                      'the first waypoint on, for the full duration).',
    'reference.file': 'A pilot.csv (as the teleop_bridge node records it), relative to the '
                      'scenario file.',
    'reference.sha256': 'The file\'s SHA-256 (written into the resolved scenario; a changed '
                        'file is refused).',
    'vehicle.preset': '`thesis` (the thesis model exactly) or `seawater` (a neutrally '
                      'buoyant sphere in sea water).',
    'vehicle.mass_kg': 'Mass.',
    'vehicle.radius_m': 'Sphere radius.',
    'vehicle.added_mass_kg': 'Added to the translational inertia only.',
    'vehicle.fluid_density_kg_m3': 'Density of the fluid in the drag model.',
    'vehicle.drag_coefficient': 'C_d of the sphere.',
    'vehicle.drag_reference_speed_m_s': 'Linear drag d = 1/2 rho C_d A v_ref (the secant at '
                                        'v_ref).',
    'vehicle.dynamic_viscosity_pa_s': 'Rotational drag c = 6 pi zeta r, torque c r^2 dtheta.',
    'controller': 'The LQR controller (a preset, then any key overrides it; the defaults '
                  'below are the `thesis` preset\'s).',
    'controller.preset': '`thesis` (thesis 2.4.4-2.4.5) or `seawater`; Fossen vehicles: '
                         '`bluerov2_heavy`.',
    'controller.Q': 'Diagonal of Q, (s, ds) per degree of freedom.',
    'controller.R': 'Diagonal of R: (u_x, u_y, u_z, tau_x, tau_y, tau_z).',
    'controller.max_position_error_m': 'Fossen: the body-frame position error is clamped to '
                                       'this length (sets the cruise speed to far '
                                       'waypoints).',
    'controller.max_attitude_error_rad': 'Fossen: the attitude error (rotation vector) is '
                                         'clamped to this angle.',
    'controller.input_poles': 'Diagonal of V in eq. (2.16), 1/s, all < 0.',
    'controller.v1_max': '|v1| limits; |u| <= v1_max / |pole|.',
    'waypoints': 'The path: poses to visit and how the controller hands over between them.',
    'waypoints.handover': '`hard` (eq. 2.18-2.19) or `soft` (eq. 2.20-2.22).',
    'waypoints.degree': 'n of p_n(x) = x^n (soft handover only).',
    'waypoints.threshold': 'Default e_threshold (6-DOF L2 norm, m and rad mixed as in the '
                           'thesis).',
    'waypoints.distance_condition': 'Second handover condition, eq. (2.23); default true for '
                                    'soft, false for hard.',
    'waypoints.poses': '[x, y, z, roll, pitch, yaw] in m and rad, or {pose: [...], threshold: '
                       '...}; the first is the start pose.',
    'waypoints.poses[].pose': 'The pose [x, y, z, roll, pitch, yaw].',
    'waypoints.poses[].threshold': 'This waypoint\'s e_threshold.',
    'sensors.magnetometer': 'Magnetometers (none by default): mag<k>/ folders and '
                            'sensor_msgs/MagneticField topics.',
    'sensors.magnetometer[].name': 'Folder and topic name (default mag<k>).',
    'sensors.magnetometer[].rate_hz': 'Sample rate; sim_hz must be an integer multiple of it '
                                      '(default rates.imu_hz).',
    'sensors.magnetometer[].noise_density_t': 'White noise, T/sqrt(Hz) (Kalibr style; sigma = '
                                              'density sqrt(rate)).',
    'sensors.magnetometer[].random_walk_t': 'Bias random walk, T/s/sqrt(Hz).',
    'sensors.magnetometer[].hard_iron_t': 'Constant offset of the vehicle\'s magnetism, sensor '
                                          'frame, T (the bias at t = 0).',
    'sensors.magnetometer[].resolution_t': 'Quantisation step, T (0: none).',
    'sensors.dvl': 'Doppler velocity logs (none by default): 4 Janus beams cast against '
                   'OUT/scene/scene.ply; dvl<k>/ folders, marine_acoustic_msgs/Dvl and '
                   'TwistWithCovarianceStamped topics. Needs the scene (Blender) and trimesh + '
                   'embreex.',
    'sensors.dvl[].name': 'Folder and topic name (default dvl<k>).',
    'sensors.dvl[].rate_hz': 'Ping rate (default 5 Hz; a divisor of sim_hz).',
    'sensors.dvl[].beam_angle_deg': 'Angle of each beam off the DVL\'s z axis, inside '
                                    '(0, 90).',
    'sensors.dvl[].beam_azimuths_deg': 'Azimuths of the 4 beams about z (Nortek\'s by '
                                       'default).',
    'sensors.dvl[].min_altitude_m': 'A beam locks where its vertical range r cos(angle) is at '
                                    'least this.',
    'sensors.dvl[].max_altitude_m': '... and at most this; fewer than 3 locked beams: no '
                                    'bottom fix.',
    'sensors.dvl[].velocity_noise_fraction': 'Beam velocity noise sigma, proportional part.',
    'sensors.dvl[].velocity_noise_m_s': 'Beam velocity noise sigma, constant part (m/s).',
    'sensors.dvl[].range_noise_m': 'Beam range noise sigma (m).',
    'sensors.dvl[].water_track': 'Without a bottom fix report the velocity through the water '
                                 '(environment.current_m_s).',
    'sensors.altimeter': 'Single-beam altimeters (none by default) along their frame\'s z: '
                         'alt<k>/ folders, sensor_msgs/Range topics.',
    'sensors.altimeter[].name': 'Folder and topic name (default alt<k>).',
    'sensors.altimeter[].rate_hz': 'Sample rate (default 10 Hz).',
    'sensors.altimeter[].min_range_m': 'Shortest range it reports.',
    'sensors.altimeter[].max_range_m': 'Longest range it reports (beyond: no return, +inf).',
    'sensors.altimeter[].noise_m': 'Range noise sigma (m).',
    'sensors.altimeter[].field_of_view_rad': 'Beam width written into sensor_msgs/Range.',
    'sensors.sonar': 'Forward-looking imaging sonars (none by default), computed by '
                     '`uw-dataset sonar OUT` from ray casts of the world (docs/vehicle.md).',
    'sensors.sonar[].name': 'Folder name (default sonar<k>).',
    'sensors.sonar[].rate_hz': 'Ping rate (default 5 Hz).',
    'sensors.sonar[].beams': 'Beams across the horizontal aperture (default 512).',
    'sensors.sonar[].bins': 'Range bins (default 1000).',
    'sensors.sonar[].horizontal_fov_deg': 'Horizontal aperture (default 130).',
    'sensors.sonar[].vertical_fov_deg': 'Vertical aperture (default 20).',
    'sensors.sonar[].min_range_m': 'Nearest range of the image.',
    'sensors.sonar[].max_range_m': 'Farthest range of the image.',
    'sensors.sonar[].elevation_rays': 'Rays per beam across the vertical aperture.',
    'sensors.sonar[].attenuation_db_per_m': 'One-way absorption (two-way in the image).',
    'sensors.sonar[].speckle': 'Seeded Rayleigh speckle on every pixel.',
    'sensors.sonar[].noise_floor': 'Seeded additive noise (normalised intensity).',
    'sensors.sonar[].gain': 'Scale of the intensity before clipping to [0, 1].',
    'sensors.sonar[].reflectivity': 'Backscatter per object kind (objects.csv), e.g. {pipe: '
                                    '0.9}; other kinds 0.5.',
    'vehicles': 'Several vehicles: a list of {id, vehicle, controller, waypoints, sensors} '
                'instead of the top-level keys.',
    'vehicles[].id': 'One character of [0-9a-zA-Z], unique; the folder `mav<id>`.',
    'environment': 'Gravity and water.',
    'environment.gravity_m_s2': 'Gravity, along world -z.',
    'environment.water_density_kg_m3': 'Water density of the pressure model.',
    'environment.atmosphere_pa': 'Pressure at the surface.',
    'environment.depth_offset_m': 'depth = depth_offset_m - z_world (positive down).',
    'environment.magnetic_field': 'Earth\'s field for the magnetometers (world x east, y north, '
                                  'z up); default WMM2025 at the Trondheim fjord.',
    'environment.magnetic_field.strength_nt': 'Total intensity, nT (default 52222.3).',
    'environment.magnetic_field.inclination_deg': 'Dip below the horizontal, degrees '
                                                  '(default 74.929).',
    'environment.magnetic_field.declination_deg': 'Horizontal field east of north, degrees '
                                                  '(default 4.928).',
    'environment.current_field': 'A seeded current on top of current_m_s: horizontal '
                                 'travelling waves, divergence free (Fossen vehicles only).',
    'environment.current_field.amplitude_m_s': 'Total amplitude of the modes (each '
                                               'amplitude / sqrt(modes)).',
    'environment.current_field.period_s': 'Typical period of a mode (each x U(0.5, 1.5)).',
    'environment.current_field.wavelength_m': 'Typical wavelength of a mode (each x '
                                              'U(0.5, 1.5)).',
    'environment.current_field.modes': 'Number of travelling waves.',
    'environment.current_field.seed': 'Seed of the modes (default: the scenario seed).',
    'environment.current_m_s': 'Constant water current [x, y, z] in the world frame, m/s '
                               '(Fossen vehicles only; the thesis model has none).',
    'sensors': 'The vehicle\'s sensors (default: one IMU, one pressure sensor, one front '
               'camera, two lamps).',
    'sensors.imu': 'One or more IMUs; the first is the body frame B of the ground truth.',
    'sensors.imu[].name': 'Folder and frame name (default imu<k>).',
    'sensors.imu[].rate_hz': 'Rate (default `rates.imu_hz`); must divide `sim_hz`.',
    'sensors.imu[].noise': 'A noise profile (`none`, `adis16448`) or {profile, '
                           'gyroscope_noise_density, ...}.',
    'sensors.imu[].noise.profile': 'The profile the other values override.',
    'sensors.imu[].noise.gyroscope_noise_density': 'rad / s / sqrt(Hz) (Kalibr).',
    'sensors.imu[].noise.gyroscope_random_walk': 'rad / s^2 / sqrt(Hz) (Kalibr).',
    'sensors.imu[].noise.accelerometer_noise_density': 'm / s^2 / sqrt(Hz) (Kalibr).',
    'sensors.imu[].noise.accelerometer_random_walk': 'm / s^3 / sqrt(Hz) (Kalibr).',
    'sensors.imu[].resolution': 'Quantisation steps; 0 = none.',
    'sensors.imu[].resolution.gyroscope_rad_s': 'Gyroscope quantisation step.',
    'sensors.imu[].resolution.accelerometer_m_s2': 'Accelerometer quantisation step.',
    'sensors.imu[].initial_bias': 'Biases at t = 0.',
    'sensors.imu[].initial_bias.gyroscope_rad_s': 'Initial gyroscope bias.',
    'sensors.imu[].initial_bias.accelerometer_m_s2': 'Initial accelerometer bias.',
    'sensors.pressure': 'Pressure (depth) sensors.',
    'sensors.pressure[].name': 'Folder and frame name (default pressure<k>).',
    'sensors.pressure[].rate_hz': 'Rate (default `rates.imu_hz`); must divide `sim_hz`.',
    'sensors.pressure[].noise_pa': 'White noise standard deviation.',
    'sensors.pressure[].resolution_pa': 'Quantisation step; 0 = none.',
    'sensors.cameras': 'Cameras.',
    'sensors.cameras[].name': 'Folder and frame name (default cam<k>).',
    'sensors.cameras[].type': 'Thesis 4.4.4: M mono, L/R stereo left/right, D down, A/B '
                              'multi-camera.',
    'sensors.cameras[].number': 'One character of [0-9a-zA-Z]; (type, number) unique per '
                                'vehicle.',
    'sensors.cameras[].preset': 'Camera preset (`eely500`); the optics below override it.',
    'sensors.cameras[].rate_hz': 'Rate (default `rates.camera_hz`).',
    'sensors.cameras[].lens_mm': 'Focal length of the lens.',
    'sensors.cameras[].sensor_width_mm': 'Width of the sensor.',
    'sensors.cameras[].resolution': '[width, height] in pixels.',
    'sensors.cameras[].f_stop': 'Aperture (depth of field).',
    'sensors.cameras[].focus_distance_m': 'Focus distance.',
    'sensors.cameras[].exposure_s': 'How long each row collects light (0: an instant); the '
                                    'render blurs with the true motion of camera and lamps. '
                                    'Shorter than the frame period.',
    'sensors.cameras[].exposure_stamp': 'Which instant of the (middle row\'s) exposure a '
                                        'stamp marks: start, middle or end.',
    'sensors.cameras[].readout_s': 'Rolling shutter: time from the first row\'s exposure to '
                                   'the last row\'s (rows top to bottom; 0: global shutter).',
    'sensors.cameras[].time_offset_s': 'Camera clock against the IMU clock: a frame stamped '
                                       't was exposed at t + offset (Kalibr '
                                       'timeshift_cam_imu).',
    'sensors.cameras[].jitter_s': 'Trigger jitter: a seeded normal of this standard '
                                  'deviation on each frame\'s exposure instant.',
    'sensors.cameras[].clock_drift_ppm': 'The camera clock runs slow by this many ppm '
                                         'against the IMU clock (frame k at t_k (1 + ppm '
                                         '1e-6)).',
    'sensors.cameras[].noise': 'Image sensor model (absent: none): an RGGB Bayer RAW with '
                               'photon, dark and read noise, fixed pattern, gain and ADC '
                               '(folders camK_bayer, camK_sensor). Needs exposure_s > 0.',
    'sensors.cameras[].noise.sensitivity_e_per_s': 'Electrons per second of exposure at the '
                                                   'scene-linear value 1.',
    'sensors.cameras[].noise.full_well_e': 'Full-well capacity; the ADC spans it at gain 1.',
    'sensors.cameras[].noise.bit_depth': 'ADC bits (8..16).',
    'sensors.cameras[].noise.gain': 'Analog gain (>= 1): conversion gain = gain '
                                    '(2^bit_depth - 1) / full_well_e DN per electron.',
    'sensors.cameras[].noise.read_noise_e': 'Read noise, standard deviation in electrons.',
    'sensors.cameras[].noise.dark_current_e_s': 'Mean dark current.',
    'sensors.cameras[].noise.prnu': 'Photo-response non-uniformity: per-pixel gain standard '
                                    'deviation, relative (fixed pattern).',
    'sensors.cameras[].noise.dsnu_e_s': 'Dark-signal non-uniformity: per-pixel dark-current '
                                        'standard deviation (fixed pattern).',
    'sensors.cameras[].noise.black_level_dn': 'Offset of every pixel (below half the range).',
    'sensors.cameras[].noise.auto_exposure': 'Closed-loop auto-exposure from the previous '
                                             'frame (time first, then gain; '
                                             'camK_sensor/exposure_gain.csv).',
    'sensors.cameras[].noise.target_level': 'Auto-exposure target: mean RAW level as a '
                                            'fraction of the range.',
    'sensors.cameras[].noise.max_gain': 'Auto-exposure: the highest analog gain.',
    'sensors.cameras[].noise.min_exposure_s': 'Auto-exposure: the shortest exposure (the '
                                              'longest is the camera\'s exposure_s).',
    'sensors.cameras[].distortion': 'Lens distortion (absent: a pinhole). The image is '
                                    'rendered wider and distorted exactly with the model; '
                                    'ground truth remapped nearest (docs/camera.md).',
    'sensors.cameras[].distortion.model': 'radtan (OpenCV default / Kalibr radtan: k1, k2, '
                                          'p1, p2) or equidistant (OpenCV fisheye / Kalibr '
                                          'equidistant: k1..k4).',
    'sensors.cameras[].distortion.coefficients': 'The model\'s four coefficients; refused '
                                                 'where they fold the image.',
    'sensors.cameras[].vignetting': 'Light fall-off (absent: none): the light of a pixel '
                                    'whose ray is r = tan(off-axis angle) is scaled by '
                                    '(cos^4, with cos4) (1 + a1 r^2 + a2 r^4 + a3 r^6).',
    'sensors.cameras[].vignetting.cos4': 'Include the natural cos^4 fall-off.',
    'sensors.cameras[].vignetting.coefficients': '[a1, a2, a3]; the factor must stay in '
                                                 '(0, 1] over the image.',
    'sensors.cameras[].shutter_curve': 'Shutter opening over the exposure: 2 to 33 '
                                       'weights in [0, 1] equally spaced from its start to '
                                       'its end, linear in between (default [1, 1]: a box). '
                                       'Needs exposure_s, a global shutter.',
    'sensors.cameras[].port': 'Housing port (absent: the camera is in the water): glass '
                              'in front of the lens, air inside (docs/camera.md).',
    'sensors.cameras[].port.type': 'flat (a glass plate) or dome (a hemispherical shell).',
    'sensors.cameras[].port.thickness_m': 'Glass thickness, > 0.',
    'sensors.cameras[].port.glass_ior': 'Refractive index of the glass (1.49: acrylic).',
    'sensors.cameras[].port.water_ior': 'Refractive index of the water.',
    'sensors.cameras[].port.air_gap_m': 'Flat: entrance pupil to the glass\'s inner face '
                                        'along its normal.',
    'sensors.cameras[].port.tilt_rad': 'Flat: the port normal turned from the optical axis '
                                       '[about x, about y].',
    'sensors.cameras[].port.radius_m': 'Dome: inner radius, > 0.',
    'sensors.cameras[].port.decentring_m': 'Dome: its centre from the entrance pupil '
                                           '[x, y, z] (0: centred).',
    'sensors.lights': 'Vehicle spotlights (default: a pair); [] for none.',
    'sensors.lights[].name': 'Lamp name (default light<k>).',
    'sensors.lights[].power_w': 'Blender watts, >= 0.',
    'sensors.lights[].spot_angle_rad': 'Full cone angle.',
    'sensors.lights[].blend': 'Soft cone edge, 0..1.',
    'sensors.lights[].beam_angle_deg': 'A data sheet\'s beam angle: full angle at half the '
                                       'on-axis intensity; the lamp then has a smooth '
                                       'cos^m profile instead of the cone (not with '
                                       'spot_angle_rad or blend).',
    'sensors.lights[].radius_m': 'Lamp size (soft shadows).',
    'sensors.lights[].color': 'Linear RGB.',
    'mount': 'Pose of the sensor frame in base_link: p_B = R p_S + t.',
    'mount.translation_m': 't, metres.',
    'mount.rotation': 'R as exactly one of matrix, rpy_rad, quaternion_wxyz.',
    'mount.rotation.matrix': '3 rows of 3 numbers; checked to be a rotation to 1e-9.',
    'mount.rotation.rpy_rad': 'R = Rz Ry Rx of [roll, pitch, yaw].',
    'mount.rotation.quaternion_wxyz': 'A unit quaternion [w, x, y, z].',
    'scene': 'The underwater world (optional; the defaults are the thesis-like world).',
    'scene.seed': 'Layout seed; default: the top-level seed.',
    'scene.terrain': 'The seafloor.',
    'scene.terrain.kind': '`procedural`, `mesh` (your photogrammetry mesh) or `none`.',
    'scene.terrain.size_m': 'Extent [x, y]; whole multiples of `resolution_m` (thesis 5.4.1 '
                            'scale by default).',
    'scene.terrain.height_m': 'Relief height.',
    'scene.terrain.center_m': 'Centre [x, y].',
    'scene.terrain.resolution_m': 'Triangle grid far from the vehicles.',
    'scene.terrain.detail_resolution_m': 'Triangle grid within `detail_radius_m` of any '
                                         'waypoint path.',
    'scene.terrain.detail_radius_m': 'Radius of the fine grid around the paths.',
    'scene.terrain.tile_m': 'Tile size of the terrain mesh.',
    'scene.terrain.boulders': 'Boulders (west third).',
    'scene.terrain.pillars': 'Rock pillars (east third).',
    'scene.terrain.arches': 'Rock arches (west third).',
    'scene.terrain.mesh': 'A mesh instead of the procedural terrain (kind mesh).',
    'scene.terrain.mesh.path': 'OBJ, PLY, glTF/GLB or FBX; relative to the scenario file.',
    'scene.terrain.mesh.scale': 'Scale per axis.',
    'scene.terrain.mesh.rotation_rpy_rad': 'Rotation R = Rz Ry Rx.',
    'scene.terrain.mesh.translation_m': 'Translation.',
    'scene.terrain.mesh.merge_distance_m': 'Merge vertices closer than this (0: off).',
    'scene.sand_rock_threshold': 'Sand where the surface normal\'s z exceeds it (thesis '
                                 '5.4.5).',
    'scene.pipeline': 'The pipeline on the seafloor.',
    'scene.pipeline.enabled': 'Whether there is one.',
    'scene.pipeline.start': 'x, y, heading (rad) of the first pipe\'s start.',
    'scene.pipeline.runs': '3 m pipes per straight run.',
    'scene.pipeline.turns': '`right` or `left`: a 90 degree bend between runs.',
    'scene.pipeline.support_height_m': 'Pillar height (thesis table 5.1); the pipe rests on '
                                       'them.',
    'scene.markers': 'ArUco platforms and calibration checkerboards (default: none).',
    'scene.markers[].pattern': '`aruco` (four markers) or `checkerboard` (a calibration '
                               'board centred on the plate; scene/checkerboard_<name>.csv).',
    'scene.markers[].inner_corners': 'Checkerboard: [columns, rows] of inner corners '
                                     '(OpenCV\'s pattern size, Kalibr\'s targetCols/Rows).',
    'scene.markers[].square_m': 'Checkerboard: square size.',
    'scene.markers[].name': 'Platform name.',
    'scene.markers[].dictionary': 'An OpenCV ArUco dictionary (e.g. DICT_4X4_50).',
    'scene.markers[].ids': 'Marker ids: top-left, top-right, bottom-left, bottom-right.',
    'scene.markers[].pose': 'World pose of the plate [x, y, z, roll, pitch, yaw] (x-y plane, '
                            'normal +z).',
    'scene.markers[].size_m': 'Plate size.',
    'scene.markers[].marker_size_m': 'Marker size.',
    'scene.water': 'The water volume (a preset, then overrides; the defaults below are the '
                   '`thesis` preset\'s).',
    'scene.water.preset': '`thesis` (table 5.2), `clear`, `coastal` or `turbid`.',
    'scene.water.color': 'Scattering colour (linear RGB).',
    'scene.water.density': 'Volume density.',
    'scene.water.anisotropy': 'Henyey-Greenstein anisotropy of the scattering.',
    'scene.water.absorption_color': 'Absorption colour (linear RGB).',
    'scene.water.field': 'A turbidity field: where the water is not uniform (absent: uniform; '
                         'docs/realism.md; exported exactly to `OUT/scene/water.json`).',
    'scene.water.field.plumes': 'Density plumes: density x max(0, 1 + amplitude x a sum of '
                                'seeded plane waves of unit variance).',
    'scene.water.field.plumes.amplitude': 'Relative density variation (1 sigma).',
    'scene.water.field.plumes.scale_m': 'Size of the plumes (wavelengths 2/3 to 2 times it).',
    'scene.water.field.plumes.waves': 'Number of plane waves summed.',
    'scene.water.field.plumes.seed': 'Seed of the waves (default: the layout seed).',
    'scene.water.field.layer': 'A nepheloid layer: extra density decaying with the height '
                               'above `floor_z_m`.',
    'scene.water.field.layer.density': 'Its density at and below the floor level.',
    'scene.water.field.layer.height_m': 'E-folding height of the layer.',
    'scene.water.field.layer.floor_z_m': 'World z where the layer is densest.',
    'scene.water.field.layer.color': 'Scattering colour of the layer\'s sediment.',
    'scene.water.field.clouds': 'Sediment clouds: Gaussian blobs of density.',
    'scene.water.field.clouds[].center_m': 'Centre of the cloud (world).',
    'scene.water.field.clouds[].radius_m': 'Its standard deviation (the Gaussian\'s sigma).',
    'scene.water.field.clouds[].density': 'Peak density added at the centre.',
    'scene.water.field.clouds[].color': 'Scattering colour of the cloud.',
    'scene.growth': 'Marine growth on the structures: barnacles as real geometry (in '
                    '`scene.ply`) and an algae film (docs/realism.md).',
    'scene.growth.on': 'Object kinds it grows on: `pipe`, `bend`, `flange`, `support`, '
                       '`bolt`, `pillar`, `arch`, `boulder`, `marker_platform`.',
    'scene.growth.barnacles_per_m2': 'Mean barnacles per square metre of surface.',
    'scene.growth.barnacle_radius_m': 'Smallest and largest barnacle base radius.',
    'scene.growth.algae_cover': 'Share of those kinds\' material covered by an algae film '
                                '(not the rock kinds: their material is the seafloor\'s).',
    'scene.growth.seed': 'Seed of the growth (default: the layout seed).',
    'scene.uniform_light': 'The white world light of the uniformly lit B images.',
    'scene.uniform_light.strength': 'Its strength.',
    'scene.conditions': '`clear`, `thesis`, `murky`, `snowfall` or `blizzard`: a water preset '
                        'and marine snow together (docs/realism.md); keys under `water` and '
                        '`marine_snow` override it.',
    'scene.marine_snow': 'Lit 3D particles in the water of the A images (absent or density 0: '
                         'none; docs/realism.md).',
    'scene.marine_snow.density_per_m3': 'Mean number of particles per cubic metre.',
    'scene.marine_snow.radius_m': 'Smallest and largest particle radius [r_min, r_max].',
    'scene.marine_snow.size_exponent': 'k of the size distribution n(r) ~ r^-k.',
    'scene.marine_snow.flake_fraction': 'Share of oblate flakes (the others are aggregates).',
    'scene.marine_snow.sinking_m_s': 'Sinking speed.',
    'scene.marine_snow.current_m_s': 'Water current carrying the particles (world).',
    'scene.marine_snow.turbulence_m': 'Amplitude of each particle\'s turbulent wobble.',
    'scene.marine_snow.turbulence_period_s': 'Mean period of the wobble.',
    'scene.marine_snow.range_m': 'Particles are placed up to this distance from a camera.',
    'scene.marine_snow.color': 'Particle colour (linear RGB).',
    'scene.marine_snow.translucency': 'Translucent share of the particle material (0 = '
                                      'diffuse only).',
    'scene.marine_snow.first_hit_depth': 'Also export the depth including the particles '
                                         '(type I, `cam0_snow_depth`).',
    'scene.marine_snow.seed': 'Seed of the particles (default: the layout seed).',
    'scene.vegetation': 'Seagrass and kelp patches on the sand, swaying with the stamp '
                        '(docs/realism.md; every blade in `OUT/scene/vegetation.csv`).',
    'scene.vegetation[].kind': '`seagrass` or `kelp` (each kind\'s defaults below are '
                               'seagrass\'s; world/vegetation.py has kelp\'s).',
    'scene.vegetation[].patches': 'Number of round patches.',
    'scene.vegetation[].centers_m': 'Patch centres [x, y] (instead of random ones near the '
                                    'path).',
    'scene.vegetation[].spread_m': 'Random patch centres lie within this of a waypoint path.',
    'scene.vegetation[].patch_radius_m': 'Smallest and largest patch radius.',
    'scene.vegetation[].blades_per_m2': 'Mean blades per square metre of a patch.',
    'scene.vegetation[].height_m': 'Smallest and largest blade length.',
    'scene.vegetation[].width_m': 'Smallest and largest blade width.',
    'scene.vegetation[].lean_deg': 'Largest rest lean (uniform in +-).',
    'scene.vegetation[].sway_deg': 'Sway amplitude.',
    'scene.vegetation[].period_s': 'Sway period.',
    'scene.vegetation[].wavelength_m': 'Wavelength of the sway wave running over the meadow.',
    'scene.vegetation[].heading_deg': 'Direction the blades sway and the wave runs (world, '
                                      'from +x towards +y).',
    'scene.vegetation[].seed': 'Seed of the blades (default: the layout seed).',
}

# documents that, parsed, visit every key and form of the file (beside the demo)
_MOUNT_FORMS = ({'matrix': [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, {'rpy_rad': [0, 0, 0]},
                {'quaternion_wxyz': [1, 0, 0, 0]})


def _coverage_documents(mesh: Path) -> list[dict[str, Any]]:
    base = {'sequence': {'id': '01', 'duration_s': 5},
            'waypoints': {'poses': [[0, 0, 0, 0, 0, 0], {'pose': [1, 0, 0, 0, 0, 0]}]}}
    docs = []
    for form in _MOUNT_FORMS:
        sensors = {'imu': [{'noise': {'profile': 'adis16448'}, 'mount': {'rotation': form}}],
                   'pressure': [{'mount': {'rotation': form}}],
                   'cameras': [{'mount': {'rotation': form}, 'exposure_s': 0.01,
                                'noise': {}, 'distortion': {}, 'vignetting': {},
                                'port': {'type': 'flat'}},
                               {'name': 'cam1', 'number': 1, 'port': {'type': 'dome'}}],
                   'lights': [{'mount': {'rotation': form}},
                              {'name': 'beam', 'beam_angle_deg': 60}]}
        docs.append({'sequence': base['sequence'],
                     'vehicles': [{'id': '0', 'waypoints': base['waypoints'],
                                   'sensors': sensors}]})
        docs.append({**base, 'sensors': sensors})
    pilot = mesh.with_name('pilot.csv')
    pilot.write_text('#t_ns,surge_m_s,sway_m_s,heave_m_s,roll_rate_rad_s,pitch_rate_rad_s,'
                     'yaw_rate_rad_s\n')
    docs.append({**base, 'vehicle': {'model': 'fossen', 'thrusters': [
        {'position_m': [0, 0, 0], 'direction': [1, 0, 0]}]},
        'reference': {'kind': 'velocity', 'file': str(pilot)},
        'environment': {'current_m_s': [0.1, 0, 0], 'magnetic_field': {'strength_nt': 5e4},
                        'current_field': {'seed': 3}},
        'sensors': {'magnetometer': [{'mount': {'translation_m': [0, 0, 0.1]}}],
                    'dvl': [{}], 'altimeter': [{}], 'sonar': [{'reflectivity': {'pipe': 1}}]}})
    docs.append({**base, 'scene': {'terrain': {'kind': 'mesh', 'mesh': {'path': str(mesh)}},
                                   'markers': [{'name': 'aruco0', 'pose': [4, 0, 0, 0, 0, 0]},
                                               {'name': 'board', 'pattern': 'checkerboard',
                                                'pose': [4, 2, 0, 0, 0, 0]}]}})
    docs.append({**base, 'scene': {'conditions': 'snowfall', 'marine_snow': {'seed': 1},
                                   'growth': {'on': ['pipe'], 'seed': 3},
                                   'vegetation': [{'kind': 'seagrass', 'seed': 4},
                                                  {'kind': 'kelp', 'centers_m': [[0, 1]]}],
                                   'water': {'field': {
                                       'plumes': {'amplitude': 0.5, 'seed': 2},
                                       'layer': {'density': 0.2},
                                       'clouds': [{'center_m': [0, 0, 1], 'radius_m': 1,
                                                   'density': 0.5}]}}}})
    return docs


@dataclass
class Key:
    """One key of the scenario file as the parser reads it."""

    path: str                       # dotted, list items as [] (sensors.imu[].name)
    kinds: set[str] = field(default_factory=set)      # number integer string ... any
    default: Any = None
    required: bool = False
    constraints: dict[str, Any] = field(default_factory=dict)

    @property
    def description(self) -> str:
        """What the key means (DESCRIPTIONS, vehicle keys also under ``vehicles[]``)."""
        return DESCRIPTIONS.get(_generic(self.path), '')


def _generic(path: str) -> str:
    """Return the description key: vehicle keys without ``vehicles[].``, mounts as ``mount``."""
    path = path[len('vehicles[].'):] if path.startswith('vehicles[].') and \
        path != 'vehicles[].id' else path
    return re.sub(r'^sensors\.\w+\[\]\.mount', 'mount', path)


def keys() -> dict[str, Key]:
    """Every key the parser reads, by path, in the order it reads them."""
    from uw_dataset.config.scenario import load_scenario, parse_scenario
    found: dict[str, Key] = {}
    with tempfile.TemporaryDirectory() as tmp:
        mesh = Path(tmp) / 'mesh.ply'
        mesh.write_bytes(b'ply\nformat ascii 1.0\nelement vertex 0\nend_header\n')
        with recording() as record:        # defaults: those of the first (preset-free) read
            for doc in _coverage_documents(mesh):
                parse_scenario(copy.deepcopy(doc), '<schema>')
            load_scenario(_demo())
    for where, kind, default, constraints in record:
        path = re.sub(r'\[\d+\]', '[]', where)
        key = found.setdefault(path, Key(path))
        if kind != 'any' and 'any' in key.kinds:
            key.kinds.discard('any')
        if kind == 'any' and key.kinds - {'any'}:
            continue
        key.kinds.add(kind)
        if 'choices' in constraints and 'choices' in key.constraints:
            # a key read under two models (vehicle.preset): either model's choices
            merged = key.constraints['choices'] + [c for c in constraints['choices']
                                                   if c not in key.constraints['choices']]
            constraints = {**constraints, 'choices': merged}
        key.constraints.update(constraints)
        if default is REQUIRED:
            # conditional: a rotation is one of three forms; vehicles replaces the top level
            key.required = '.rotation.' not in path and path != 'vehicles' and \
                not path.endswith('reference.file')      # only for kind: velocity
        elif default is not None and key.default is None and not path.endswith('.path'):
            key.default = _plain(default)
    return found


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and math.isinf(value):
        return None
    return value


# -- JSON Schema ----------------------------------------------------------------------------
def _value_schema(key: Key) -> dict[str, Any]:
    c = key.constraints
    bounds = {name: c[ours] for ours, name in (('minimum', 'minimum'),
                                               ('exclusive_minimum', 'exclusiveMinimum'),
                                               ('maximum', 'maximum'),
                                               ('exclusive_maximum', 'exclusiveMaximum'))
              if ours in c}
    kinds = key.kinds - {'mapping', 'any'}
    row = {'type': 'array', 'items': {'type': 'number'}, 'minItems': 3, 'maxItems': 3}
    fixed: dict[str, dict[str, Any]] = {
        'identifier': {'type': ['string', 'integer']},
        'instant': {'type': ['string', 'integer'], 'minimum': 0},
        'integers': {'type': 'array', 'items': {'type': 'integer'}},
        'strings': {'type': 'array', 'items': {'type': 'string'}},
        'matrix': {**row, 'items': row}}
    for kind, schema in fixed.items():
        if kind in kinds:
            return dict(schema)
    if 'square' in kinds:
        n = c['length']
        line = {'type': 'array', 'items': {'type': 'number'}, 'minItems': n, 'maxItems': n}
        return {'anyOf': [line, {**line, 'items': line}]}
    if 'vector' in kinds:
        return {'type': 'array', 'items': {'type': 'number', **bounds},
                'minItems': c['length'], 'maxItems': c['length']}
    if 'number' in kinds:
        return {'type': 'number', **bounds}
    if 'integer' in kinds:
        return {'type': 'integer', **bounds}
    if 'boolean' in kinds:
        return {'type': 'boolean'}
    if 'string' in kinds:
        return {'type': 'string', **({'enum': c['choices']} if 'choices' in c else {})}
    return {}


def _node(found: dict[str, Key], path: str) -> dict[str, Any]:
    """Return the schema of ``path``: its value, its mapping of children, its list items."""
    key = found.get(path, Key(path))
    prefix = f'{path}.' if path else ''
    children = [k for k in found if k.startswith(prefix) and '.' not in k[len(prefix):]
                and '[]' not in k[len(prefix):] and k != path]
    items = f'{path}[]'
    forms = []
    value = _value_schema(key)
    if value:
        forms.append(value)
    if children:
        forms.append({'type': 'object', 'additionalProperties': False,
                      'properties': {k[len(prefix):]: _node(found, k) for k in children},
                      'required': [k[len(prefix):] for k in children if found[k].required]})
        if not forms[-1]['required']:
            del forms[-1]['required']
    if any(k.startswith(items) for k in found):
        forms.append({'type': 'array', 'items': _node(found, items)})
    elif 'list' in key.kinds:
        forms.append({'type': 'array'})
    if path.endswith('poses') and forms:            # a pose list or {pose, threshold}
        forms[-1]['items'] = {'anyOf': [{'type': 'array', 'items': {'type': 'number'},
                                         'minItems': 6, 'maxItems': 6}, forms[-1]['items']]}
    schema: dict[str, Any] = forms[0] if len(forms) == 1 else ({'anyOf': forms} if forms
                                                               else {})
    if key.description:
        schema['description'] = key.description
    if key.default is not None and not children:
        schema['default'] = key.default
    return schema


def schema_json() -> str:
    """Return the JSON Schema of the scenario file (text, with a final newline)."""
    doc = {'$schema': 'https://json-schema.org/draft/2020-12/schema',
           '$id': 'https://github.com/uw-dataset/uw_dataset/docs/scenario.schema.json',
           'title': 'uw_dataset scenario', **_node(keys(), '')}
    return json.dumps(doc, indent=1) + '\n'


# -- Markdown ------------------------------------------------------------------------------
def _type_text(key: Key) -> str:
    c, kinds = key.constraints, key.kinds - {'any'}
    text = {'vector': f'{c.get("length")} numbers', 'number': 'number', 'integer': 'integer',
            'boolean': 'true/false', 'string': 'string', 'identifier': 'string',
            'instant': 'ISO date or integer ns, >= 0',
            'integers': 'list of integers', 'strings': 'list of strings',
            'matrix': '3 x 3 numbers', 'square': f'{c.get("length")} numbers (diagonal) or '
            f'{c.get("length")} x {c.get("length")}', 'list': 'list', 'mapping': 'mapping'}
    words = [' or '.join(text[k] for k in text if k in kinds)] or ['any']
    for ours, sign in (('minimum', '>='), ('exclusive_minimum', '>'), ('maximum', '<='),
                       ('exclusive_maximum', '<')):
        if ours in c:
            words.append(f'{sign} {c[ours]:g}')
    if 'choices' in c:
        words.append('one of ' + ', '.join(f'`{v}`' for v in c['choices']))
    return ', '.join(words)


def schema_markdown() -> str:
    """docs/scenario.md: every key with type, default and meaning."""
    found = keys()
    lines = ['# Scenario file reference', '',
             '<!-- generated by `uw-dataset schema --markdown`; edit '
             'uw_dataset/config/schema.py, not this file -->', '',
             'YAML. Unknown and duplicate keys are errors (usually typos); every key but the '
             'required ones has a default, and `uw-dataset check SCENARIO` prints a scenario '
             'with all of them filled in. `uw-dataset schema --json` '
             '([scenario.schema.json](scenario.schema.json)) is the same as a JSON Schema: '
             'with the YAML extension of VS Code (yaml-language-server), put '
             '`# yaml-language-server: $schema=<path or URL of scenario.schema.json>` on the '
             'first line of a scenario to get completion and checking as you type.', '',
             'Several vehicles: `vehicles: [{id: "0", vehicle: ..., controller: ..., '
             'waypoints: ..., sensors: ...}, ...]` instead of the top-level `vehicle`, '
             '`controller`, `waypoints` and `sensors` (the same keys under `vehicles[]`). '
             'Every sensor and lamp has a `mount` (see the last table).', '']
    sections: dict[str, list[Key]] = {}
    for key in found.values():
        generic = _generic(key.path)
        if key.path.startswith('vehicles[].') and key.path != 'vehicles[].id':
            continue
        if generic.startswith('mount') and not key.path.startswith('sensors.imu[]'):
            continue
        top = 'mount' if generic.startswith('mount') else generic.split('.')[0].split('[')[0]
        sections.setdefault(top, []).append(key)
    for top, members in sections.items():
        lines += [f'## `{top}`', '', '| key | type | default | meaning |', '|---|---|---|---|']
        for key in members:
            default = ('**required**' if key.required else
                       f'`{json.dumps(key.default)}`' if key.default is not None else '')
            name = _generic(key.path)
            lines.append(f'| `{name}` | {_type_text(key)} | {default} | '
                         f'{key.description} |')
        lines.append('')
    return '\n'.join(lines)

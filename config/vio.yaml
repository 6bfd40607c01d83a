# A sequence made for visual-inertial odometry (OpenVINS, docs/benchmarking.md): from rest
# the vehicle flies a loop beside a pipeline about 3 m above the seafloor, rolling,
# pitching, yawing and changing depth between waypoints, so that every axis of the IMU is
# excited; 64 s, a forward camera at 640x360 and 10 Hz, an ADIS16448-class IMU at 200 Hz.
sequence: {id: "vi", duration_s: 64, end_at_last_waypoint: false}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: seawater}
controller: {preset: seawater}
waypoints:
  handover: soft
  degree: 4
  threshold: 0.6
  poses:
    - {pose: [1.0, -6.0, 3.0, 0, 0.45, 0], threshold: 0.02}
    - [1.5, -4.0, 2.6, 0.15, 0.55, 0.25]
    - [1.0, -2.0, 3.2, -0.15, 0.35, -0.25]
    - [1.6, 0.0, 2.7, 0.12, 0.6, 0.3]
    - [1.0, 2.0, 3.3, -0.12, 0.4, -0.2]
    - [1.5, 4.0, 2.8, 0.15, 0.5, 0.2]
    - [0.0, 6.0, 3.0, 0.0, 0.45, -0.9]
    - [-1.5, 4.0, 3.2, -0.15, 0.35, -1.9]
    - [-1.0, 0.0, 2.7, 0.12, 0.55, -1.3]
    - {pose: [0.0, -5.0, 3.0, 0.0, 0.45, -0.4], threshold: 0.1}
sensors:
  imu: [{name: imu0, noise: adis16448}]
  cameras:
    - {name: cam0, resolution: [640, 360], rate_hz: 10, focus_distance_m: 3.0}
  lights:
    - {power_w: 400, spot_angle_rad: 1.2, mount: {translation_m: [0.3, 0.25, 0.3]}}
    - {power_w: 400, spot_angle_rad: 1.2, mount: {translation_m: [0.3, -0.25, 0.3]}}
scene:
  terrain: {size_m: [24, 20], resolution_m: 0.5, detail_resolution_m: 0.25,
            detail_radius_m: 2.0, tile_m: 4, boulders: 10, pillars: 1, arches: 1}
  pipeline: {start: [5, -9, 1.5707963267948966], runs: [18], turns: []}
  markers:
    - {name: aruco0, ids: [3, 7, 11, 19], pose: [3.2, 0.0, 0.02, 0, 0, 0.3]}
seed: 7

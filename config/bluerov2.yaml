# The demo lap flown by a BlueROV2 Heavy: the Fossen 6-DOF model (added mass, Coriolis,
# quadratic damping, restoring moments from CG/CB, eight thrusters with allocation,
# +-40 N saturation and a 50 ms lag) in a 0.1 m/s current, under the LQR of its
# linearisation (docs/vehicle.md). Parameters: von Benzon et al. 2022 (config/presets.py).
# Same world, camera and waypoints as demo.yaml; the thesis sphere stays the default model.
sequence: {id: "02", duration_s: 90, end_at_last_waypoint: true, hold_s: 2}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {model: fossen, preset: bluerov2_heavy}
controller: {preset: bluerov2_heavy}
waypoints:
  handover: soft
  degree: 4
  threshold: 0.5
  poses:
    - [0, 0, 2, 0, 0, 0]
    - [6, 0, 2, 0, 0, 0]
    - [8, 2, 2, 0, 0, 1.5708]
    - [6, 4, 2, 0, 0, 3.1416]
    - {pose: [2, 4, 1.5, 0, 0.3, 3.1416], threshold: 0.3}
    - [0, 4, 2, 0, 0, 3.1416]
    - [-1, 2, 2, 0, 0, 4.7124]
    - {pose: [0, 0, 2, 0, 0, 6.2832], threshold: 0.1}
environment:
  depth_offset_m: 90
  current_m_s: [0.1, 0.05, 0.0]
sensors:
  cameras:
    - {name: cam0, resolution: [320, 180], rate_hz: 0.5, focus_distance_m: 4.0}
scene:
  markers:
    - {name: aruco0, dictionary: DICT_4X4_50, ids: [0, 1, 2, 3], pose: [4.0, 2.0, 0.02, 0, 0, 0.3]}
seed: 1

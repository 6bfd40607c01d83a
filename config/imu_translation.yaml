# Thesis fig. 3.5: the vehicle moves 1 m along the thesis vehicle frame's Z, Y
# and X axes, in that order. The thesis vehicle frame v (z forward, x right,
# y down) is base_link (x forward, y left, z up) rotated: v_Z = +x, v_Y = -z,
# v_X = -y of base_link. The IMU sits at t_sv = [0, 0, -0.5] m in v, i.e.
# [-0.5, 0, 0] m in base_link, and points up (its axes are base_link's).
sequence: {id: "i1", duration_s: 100, end_at_last_waypoint: true, hold_s: 3}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: hard
  threshold: 0.01
  poses:
    - [0, 0, 0, 0, 0, 0]
    - [1, 0, 0, 0, 0, 0]      # 1 m along vehicle Z (forward)
    - [1, 0, -1, 0, 0, 0]     # 1 m along vehicle Y (down)
    - [1, -1, -1, 0, 0, 0]    # 1 m along vehicle X (right)
sensors:
  imu:
    - {name: imu0, noise: none, mount: {translation_m: [-0.5, 0, 0]}}
seed: 1

# Thesis fig. 2.3: unit step on all six degrees of freedom at once.
# Hard handover with threshold 0 never hands over, so the vehicle tracks the
# step for the whole duration (150 s, well past the 120 s the tests check).
sequence: {id: "us", duration_s: 150, end_at_last_waypoint: false}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: hard
  threshold: 0.0
  poses:
    - [0, 0, 0, 0, 0, 0]
    - [1, 1, 1, 1, 1, 1]
seed: 1

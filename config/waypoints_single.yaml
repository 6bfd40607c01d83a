# Thesis eq. (2.24) / fig. 2.11 (top): five waypoints, soft handover (n = 4),
# e_threshold = 0.3, single waypoints.
#
# The printed vectors of eq. (2.24) are garbled in the thesis (entries missing,
# one vector with seven entries). This reconstruction keeps what is legible
# (eta_0 = 0, eta_1 = [1, 0, 0, 0, 0, 0], eta_2 starting [1, 1, 0, ...] with a
# unit yaw) and adds a waypoint with s_z = 1 -- the state the thesis discusses --
# so that every one of the six DOF moves at least once.
sequence: {id: "ws", duration_s: 90, end_at_last_waypoint: true, hold_s: 5}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: soft
  degree: 4
  threshold: 0.3
  poses:
    - [0, 0, 0, 0, 0, 0]   # eta_0
    - [1, 0, 0, 0, 0, 0]   # eta_1
    - [1, 1, 0, 0, 0, 1]   # eta_2
    - [0, 1, 1, 1, 0, 1]   # eta_3
    - [0, 0, 1, 1, 1, 0]   # eta_4
seed: 1

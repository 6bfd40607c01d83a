# Thesis eq. (2.24) / fig. 2.11 (bottom): the waypoints of waypoints_single.yaml
# with eta_1 ... eta_4 doubled (thesis 2.5.4): each is followed by a second
# waypoint 0.05 m further along the next leg (0.05 m / 0.05 rad for eta_4, which
# has no next leg), so the vehicle is pulled close to the first of each pair.
# Identical consecutive waypoints are not allowed (eq. 2.21 divides by their
# distance), hence the small offset.
sequence: {id: "wd", duration_s: 90, end_at_last_waypoint: true, hold_s: 5}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: soft
  degree: 4
  threshold: 0.3
  poses:
    - [0, 0, 0, 0, 0, 0]            # eta_0
    - [1, 0, 0, 0, 0, 0]            # eta_1
    - [1, 0.05, 0, 0, 0, 0.05]      # eta_1, doubled
    - [1, 1, 0, 0, 0, 1]            # eta_2
    - [0.95, 1, 0.05, 0.05, 0, 1]   # eta_2, doubled
    - [0, 1, 1, 1, 0, 1]            # eta_3
    - [0, 0.95, 1, 1, 0.05, 0.95]   # eta_3, doubled
    - [0, 0, 1, 1, 1, 0]            # eta_4
    - [0, 0, 1.05, 1, 1, 0]         # eta_4, doubled
seed: 1

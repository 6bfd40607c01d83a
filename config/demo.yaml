# Demo survey (~1 minute): a neutrally buoyant 0.6 m vehicle in sea water flies a
# closed lap 2 m above the future seafloor (world z up, metres, radians), turning
# to face along each leg, with a short nose-down inspection pass, and returns
# home after a full 2 pi turn (angles are total counter-clockwise rotations,
# never wrapped). Soft handover (n = 4); loose guide-rail waypoints use the
# default 0.5 threshold, the final pose a tight one.
sequence: {id: "01", duration_s: 90, end_at_last_waypoint: true, hold_s: 2}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: seawater}
controller: {preset: seawater}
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
    - {pose: [0, 0, 2, 0, 0, 6.2832], threshold: 0.05}
environment:
  depth_offset_m: 90    # seafloor (z = 0) at 90 m depth, as the thesis's Trondheim fjord footage
# The front camera at a demo size: 320 x 180 at 0.5 Hz keeps `uw-dataset generate` to a
# few minutes on two CPU cores. Full quality: drop resolution/rate_hz (EELY500: 1280 x 720,
# thesis camera rate) and render with --preset thesis (README, "Rendering").
sensors:
  cameras:
    - {name: cam0, resolution: [320, 180], rate_hz: 0.5, focus_distance_m: 4.0}
# The default world (procedural terrain, pipeline, thesis water, two vehicle lamps)
# plus an ArUco platform on the floor inside the lap.
scene:
  markers:
    - {name: aruco0, dictionary: DICT_4X4_50, ids: [0, 1, 2, 3], pose: [4.0, 2.0, 0.02, 0, 0, 0.3]}
seed: 1

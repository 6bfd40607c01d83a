# A short survey made for `uw-dataset reconstruct`: the vehicle sways 6 m sideways
# beside a pipeline (2.5 m from it, 3 m up, nose 0.45 rad down) in a 24 x 16 m world.
# 31 frames of 320x180 at 5 Hz; renders in about 8 minutes on 2 cores with `--preset
# fast` (20 samples; `--samples 4`, 2 minutes, is a preview for the A images).
# docs/benchmarking.md has what COLMAP makes of it.
sequence: {id: "sv", duration_s: 6, end_at_last_waypoint: false}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 5}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: hard
  threshold: 0.0
  poses:
    - [2.5, -3.0, 3.0, 0, 0.45, 0]
    - [2.5, 3.0, 3.0, 0, 0.45, 0]
sensors:
  imu: [{name: imu0, noise: none}]
  cameras:
    - {name: cam0, resolution: [320, 180], focus_distance_m: 3.0}
  # two wide lamps with soft edges 0.25 m beside the camera: their beams fill the view
  # (narrow cones light a disc on the pipe and leave the wall that tells its joints apart
  # dark; docs/benchmarking.md, "The A images")
  lights:
    - {power_w: 400, spot_angle_rad: 2.4, blend: 1.0, mount: {translation_m: [0.3, 0.25, 0.0]}}
    - {power_w: 400, spot_angle_rad: 2.4, blend: 1.0, mount: {translation_m: [0.3, -0.25, 0.0]}}
scene:
  terrain: {size_m: [24, 16], resolution_m: 0.5, detail_resolution_m: 0.25,
            detail_radius_m: 2.0, tile_m: 4, boulders: 6, pillars: 1, arches: 1}
  pipeline: {start: [5, -9, 1.5707963267948966], runs: [6], turns: []}
  markers:
    - {name: aruco0, ids: [3, 7, 11, 19], pose: [3.2, 0.0, 0.02, 0, 0, 0.3]}
seed: 3

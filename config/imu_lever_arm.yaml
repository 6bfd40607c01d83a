# Thesis fig. 3.6: a -180 degree (clockwise) turn about the thesis vehicle
# frame's Y axis with no translation, IMU at t_sv = [0, 0, -0.5] m in v. Vehicle
# Y points down (base_link -z), so the turn is +pi of yaw about base_link z; the
# IMU, 0.5 m behind the centre in base_link, sees only centripetal (along x) and
# tangential (along y) acceleration, plus gravity on z.
sequence: {id: "i2", duration_s: 40, end_at_last_waypoint: true, hold_s: 3}
rates: {sim_hz: 1000, imu_hz: 200, camera_hz: 10}
vehicle: {preset: thesis}
controller: {preset: thesis}
waypoints:
  handover: hard
  threshold: 0.001
  poses:
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 3.141592653589793]
sensors:
  imu:
    - {name: imu0, noise: none, mount: {translation_m: [-0.5, 0, 0]}}
seed: 1

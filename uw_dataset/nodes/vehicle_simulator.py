# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``vehicle_simulator``: the LQR vehicle at sim rate (same kernel as the CLI).

Publishes /clock, /ground_truth/pose, /ground_truth/odom (twist in base_link),
/ground_truth/accel (AccelStamped in base_link: linear acceleration without
gravity, angular acceleration), /tf (world -> base_link) and /tf_static (the
sensor mounts). ``real_time_factor`` paces it (0 = as fast as possible); with
``lockstep_peers`` it never runs more than ``lockstep_window`` steps ahead of
the slowest sensor node's acknowledgement on /uw_dataset/ack, so no sample is
lost however fast it runs. Exits when the sequence ends.
"""
from __future__ import annotations

import time

import numpy as np
import rclpy

from uw_dataset.core.live import LockstepGate, Pacer
from uw_dataset.core.rotations import body_rates, euler_xyz_matrix
from uw_dataset.core.simulate import VehicleStepper
from uw_dataset.core.timebase import stamps_ns
from uw_dataset.io import ros_messages as rm
from uw_dataset.nodes._common import (ACK_TOPIC, LATCHED_QOS, SENSOR_QOS, UwNode, run_node,
                                      stamp_ns_of)

__all__ = ['VehicleSimulator', 'main']

_CHUNK = 200


class VehicleSimulator(UwNode):
    """Step the vehicle and publish its exact state."""

    def __init__(self, overrides: dict | None = None) -> None:
        super().__init__('vehicle_simulator', overrides)
        f = self.factory
        self.stepper = VehicleStepper(self.scenario, self.params.vehicle)
        self.pacer = Pacer(self.scenario.rates.sim_hz, self.params.real_time_factor)
        self.gate = LockstepGate(list(self.params.lockstep_peers), self.params.lockstep_window)
        p = self.prefix
        self.pub_clock = self.create_publisher(f.cls('rosgraph_msgs/msg/Clock'), '/clock',
                                               SENSOR_QOS)
        self.pub_pose = self.create_publisher(f.cls('geometry_msgs/msg/PoseStamped'),
                                              f'{p}/ground_truth/pose', SENSOR_QOS)
        self.pub_odom = self.create_publisher(f.cls('nav_msgs/msg/Odometry'),
                                              f'{p}/ground_truth/odom', SENSOR_QOS)
        self.pub_accel = self.create_publisher(f.cls('geometry_msgs/msg/AccelStamped'),
                                               f'{p}/ground_truth/accel', SENSOR_QOS)
        self.pub_tf = self.create_publisher(f.cls('tf2_msgs/msg/TFMessage'), '/tf', SENSOR_QOS)
        self.pub_static = self.create_publisher(f.cls('tf2_msgs/msg/TFMessage'), '/tf_static',
                                                LATCHED_QOS)
        self.create_subscription(f.cls('std_msgs/msg/Header'), ACK_TOPIC, self._on_ack,
                                 SENSOR_QOS)
        sensors = self.spec.sensors
        mounts = ([(self.frame(s.name), False, s.mount.matrix) for s in sensors.imus]
                  + [(self.frame(s.name), False, s.mount.matrix) for s in sensors.pressures]
                  + [(self.frame(s.name), True, s.mount.matrix) for s in sensors.cameras])
        self.pub_static.publish(rm.tf_msg(f, rm.static_transforms(f, 0, self.frame('base_link'),
                                                                  mounts)))
        self.buffer = np.zeros((_CHUNK, 24))
        self.start: float | None = None      # wall clock of step 0, once the peers are up
        self.timer = self.create_timer(0.005, self._tick)

    def _on_ack(self, msg) -> None:
        step = int(round(stamp_ns_of(msg.stamp) * self.scenario.rates.sim_hz / 1e9))
        self.gate.ack(msg.frame_id, step)

    def _tick(self) -> None:
        peers = len(self.params.lockstep_peers)
        if self.start is None:
            listeners = min(self.pub_odom.get_subscription_count(),
                            self.pub_accel.get_subscription_count())
            if self.gate.allowed_until() < 0 or listeners < peers:
                return                      # wait until every lockstep peer listens
            self.start = time.monotonic()
        due = self.pacer.due(time.monotonic() - self.start,
                             min(self.gate.allowed_until(), self.stepper.n_max))
        while self.stepper.k <= due and not self.stepper.done:
            first = self.stepper.k
            n = self.stepper.advance(self.buffer[:min(_CHUNK, due - first + 1)])
            self._publish(first, self.buffer[:n])
        if self.stepper.done:
            self.get_logger().info(f'sequence finished at step {self.stepper.k - 1}')
            self.timer.cancel()
            rclpy.try_shutdown()

    def _publish(self, first: int, rows: np.ndarray) -> None:
        f = self.factory
        stamps = stamps_ns(first + rows.shape[0], self.scenario.rates.sim_hz)[first:]
        rot = euler_xyz_matrix(rows[:, 3:6])
        omega, domega = body_rates(rows[:, 3:6], rows[:, 9:12], rows[:, 15:18])
        world, base = 'world', self.frame('base_link')
        for i, stamp in enumerate(stamps):
            r, p = rot[i], rows[i, 0:3]
            self.pub_clock.publish(f.make('rosgraph_msgs/msg/Clock', clock=rm.stamp(f, stamp)))
            self.pub_pose.publish(rm.pose_stamped_msg(f, stamp, world, r, p))
            self.pub_odom.publish(rm.odometry_msg(f, stamp, world, base, r, p,
                                                  r.T @ rows[i, 6:9], omega[i]))
            accel = f.make('geometry_msgs/msg/Accel',
                           linear=rm.vector(f, r.T @ rows[i, 12:15]),
                           angular=rm.vector(f, domega[i]))
            self.pub_accel.publish(f.make('geometry_msgs/msg/AccelStamped',
                                          header=rm.header(f, stamp, base), accel=accel))
            self.pub_tf.publish(rm.tf_msg(f, [rm.transform_msg(f, stamp, world, base, r, p)]))


def main() -> None:
    """Entry point."""
    run_node(VehicleSimulator)

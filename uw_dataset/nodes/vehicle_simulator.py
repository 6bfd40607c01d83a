# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``vehicle_simulator``: the LQR vehicle at sim rate (same kernel as the CLI).

Steps at sim rate and publishes, at the ground-truth rate (core.live.ground_truth_step:
imu0's rate with the usual rates, the offline ground truth's), ``ground_truth/pose``,
``ground_truth/odom`` (twist in base_link), ``ground_truth/accel`` (AccelStamped in
base_link: linear acceleration without gravity, angular acceleration) -- relative names,
placed by the namespace -- ``/clock`` (``publish_clock``: one vehicle per graph),
``/tf`` (world -> the ground-truth frame) and ``/tf_static`` (the sensor mounts) -- the
last two only where tf2_msgs is installed (it has no PyPI wheel; the recorder then
writes them into the bag itself). The per-sample topics go out only while something
subscribes to them (checked per chunk): the recorder takes the ground truth from
``~/state``. ``real_time_factor`` paces it (0 = as fast as possible); with
``lockstep_peers`` (node names, fully qualified or relative to this node's namespace) it
never runs more than ``lockstep_window`` steps ahead of the slowest peer's
acknowledgement on ``~/ack``, so no sample is lost however fast it runs; it fails naming
the peers not up after ``startup_timeout_s``. The sensor nodes follow ``~/state``
instead: the same samples in batches (one message per simulated chunk), which spares
them a callback per sample. When the sequence ends it publishes the last step on
``~/end`` and exits once every peer has acknowledged it (exit 1 naming the peers that
did not within ``final_ack_timeout_s``).
"""
from __future__ import annotations

import time

import numpy as np
import rclpy
from geometry_msgs.msg import AccelStamped, PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory

from uw_dataset.core.live import GateWaits, LockstepGate, Pacer, ground_truth_step, join_name
from uw_dataset.base.rotations import matrix_quaternion_wxyz
from uw_dataset.core.sensors import body_kinematics
from uw_dataset.core.simulate import make_stepper
from uw_dataset.base.timebase import stamp_ns, stamps_ns, step_of_stamp
from uw_dataset.io.bag import messages as rm
from uw_dataset.io.bag.cdr_state import encode_state
from uw_dataset.nodes._common import (ACK_TOPIC, END_TOPIC, LATCHED_QOS, PILOT_TOPIC,
                                      RECORD_QOS, SETPOINT_TOPIC, STATE_TOPIC,
                                      RclpyFactory, UwNode, has_tf2_msgs, set_quaternion,
                                      set_stamp, set_vector, stamp_ns_of)

__all__ = ['VehicleSimulator', 'GroundTruthMessages']

_CHUNK = 200
FINAL_ACK_TIMEOUT_S = 60.0
_SETTLE_S = 0.1         # the peers check both sides of their matches; this is a margin
_PEER_CHECK_S = 0.05    # the tick while the peers start (a 1-5 ms tick took half a core)
_TICK_S = 0.005
_PACED_TICK_S = 0.001


class VehicleSimulator(UwNode):
    """Step the vehicle and publish its exact state."""

    PARAMETERS = ('real_time_factor', 'lockstep_peers', 'ground_truth_tf', 'publish_clock',
                  'startup_timeout_s')

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('vehicle_simulator', overrides, **where)
        self.velocity = self.spec.reference is not None
        self.stepper = make_stepper(self.scenario, self.params.vehicle, live=self.velocity)
        self._warm = False           # the kernels are loaded in the first wait (_wait_tick)
        self._pending: np.ndarray | None = None
        if self.velocity:
            # velocity reference: setpoints from the teleop bridge, each applied from the
            # next sim step and announced (with that step's stamp) on the pilot topic
            self.create_subscription(Twist, f'~/{SETPOINT_TOPIC}', self._on_setpoint,
                                     RECORD_QOS)
            self.pub_pilot = self.create_publisher(TwistStamped, f'~/{PILOT_TOPIC}', RECORD_QOS)
        self.pacer = Pacer(self.scenario.rates.sim_hz, self.params.real_time_factor)
        # peers by fully qualified name: a relative name is in this node's namespace
        self.peers = [join_name(self.get_namespace(), p) for p in self.params.lockstep_peers]
        self.gate = LockstepGate(self.peers, self.params.lockstep_window)
        self.gate_waits = GateWaits()
        self._strangers: set[str] = set()
        self.pub_clock = self.create_publisher(Clock, '/clock', self.sensor_qos) \
            if self.params.publish_clock else None
        self.pub_pose = self.create_publisher(PoseStamped, 'ground_truth/pose', self.sensor_qos)
        self.pub_odom = self.create_publisher(Odometry, 'ground_truth/odom', self.sensor_qos)
        self.pub_accel = self.create_publisher(AccelStamped, 'ground_truth/accel',
                                               self.sensor_qos)
        self.pub_end = self.create_publisher(Header, f'~/{END_TOPIC}', LATCHED_QOS)
        self.pub_state = self.create_publisher(MultiDOFJointTrajectory, f'~/{STATE_TOPIC}',
                                               self.sensor_qos)
        self.create_subscription(Header, f'~/{ACK_TOPIC}', self._on_ack, self.sensor_qos)
        self.gt_step = ground_truth_step(self.scenario, self.params.vehicle)
        self.final_step: int | None = None
        self._end_wall: float | None = None
        self._open_tf()
        self.buffer = np.zeros((_CHUNK, 24))
        self.start: float | None = None      # wall clock of step 0, once the peers are up
        self.lateness_s: list[float] = []    # paced runs: wall time behind schedule
        self._ready_since: float | None = None
        self._created = time.monotonic()
        # paced: a tick per millisecond, so a sample goes out within ~1 ms of its time (a
        # 5 ms tick made it up to 5 ms late: p99 9 ms); as fast as possible: 5 ms suffices
        self._tick_s = _PACED_TICK_S if self.pacer.rtf > 0 else _TICK_S
        self.timer = self.create_timer(_PEER_CHECK_S, self._wait_tick)   # until the peers are up

    def _open_tf(self) -> None:
        """Publish /tf_static and make /tf's publisher (where tf2_msgs exists); the messages."""
        f = self.factory
        self.pub_tf: Publisher | None = None
        self.pub_static: Publisher | None = None
        if has_tf2_msgs():      # (optional, no PyPI wheel: its class by name)
            self.pub_tf = self.create_publisher(f.cls('tf2_msgs/msg/TFMessage'), '/tf',
                                                self.sensor_qos)
            self.pub_static = self.create_publisher(f.cls('tf2_msgs/msg/TFMessage'),
                                                    '/tf_static', LATCHED_QOS)
            self.pub_static.publish(rm.tf_msg(f, self.static_transforms(f)))
        else:
            self.get_logger().info('tf2_msgs is not installed: /tf and /tf_static are not '
                                   'published live (the recorder writes them into the bag)')
        gt_tf = self.params.ground_truth_tf
        self.messages = GroundTruthMessages(f, 'world', self.frame('base_link'),
                                            None if self.pub_tf is None or gt_tf == 'none'
                                            else self.frame(gt_tf))

    def _on_setpoint(self, msg: Twist) -> None:
        self._pending = np.array([msg.linear.x, msg.linear.y, msg.linear.z,
                                  msg.angular.x, msg.angular.y, msg.angular.z])

    def _apply_setpoint(self) -> None:
        """Hold the latest setpoint from the next step on; announce it if it changed."""
        pending, self._pending = self._pending, None
        if pending is None or np.array_equal(pending, self.stepper.setpoint):
            return
        self.stepper.setpoint = pending
        f = self.factory
        twist = f.make('geometry_msgs/msg/Twist', linear=rm.vector(f, pending[:3]),
                       angular=rm.vector(f, pending[3:]))
        self.pub_pilot.publish(f.make('geometry_msgs/msg/TwistStamped',
                                      header=rm.header(f, self._sim_stamp(self.stepper.k),
                                                       self.frame('base_link')),
                                      twist=twist))

    def _on_ack(self, msg: Header) -> None:
        step = step_of_stamp(stamp_ns_of(msg.stamp), self.scenario.rates.sim_hz)
        if msg.frame_id not in self.gate.acked and msg.frame_id not in self._strangers:
            self._strangers.add(msg.frame_id)
            self.get_logger().warning(
                f'{msg.frame_id} acknowledges steps but is not a lockstep peer (lockstep_peers: '
                f'{", ".join(self.peers) or "none"}); the vehicle does not wait for it')
        self.gate.ack(msg.frame_id, step)

    def _not_listening(self) -> list[str]:
        """Return the lockstep peers not up yet: silent, or not matched on the state or odom.

        A peer is up once it has announced itself on ``~/ack`` and its subscription
        to ``~/state`` (sensor nodes) or ``ground_truth/odom`` (the recorder) is
        matched; peers are told apart by fully qualified name, so a renamed or
        namespaced peer counts as itself.
        """
        listening: set[str] = set()
        for pub in (self.pub_state, self.pub_odom):
            on_topic = {join_name(i.node_namespace, i.node_name)
                        for i in self.get_subscriptions_info_by_topic(pub.topic_name)}
            on_topic &= set(self.peers)
            if pub.get_subscription_count() >= len(on_topic):    # all of them matched
                listening |= on_topic
        return [p for p in self.peers if p not in self.gate.ready or p not in listening]

    def _wait_for_peers(self) -> bool:
        """Whether the peers are up and settled; fail past ``startup_timeout_s``.

        Checked every ``_PEER_CHECK_S``: ticking at the run's 1-5 ms while waiting took
        half a core from the peers starting beside it.
        """
        now = time.monotonic()
        missing = self._not_listening()
        if missing:
            self._ready_since = None
            timeout = self.params.startup_timeout_s
            if timeout and now - self._created > timeout:
                self.get_logger().error(
                    f'lockstep peers not up within startup_timeout_s {timeout:g} s: '
                    f'{", ".join(missing)}')
                self.exit_code = 1
                self.timer.cancel()
                rclpy.try_shutdown()
            return False
        self._ready_since = self._ready_since or now
        return now - self._ready_since >= _SETTLE_S   # the peers' own streams settle

    def _wait_tick(self) -> None:
        """Until the peers are up; then step 0 at once and the run's own timer from now.

        A new timer, not the waiting one's period changed: that keeps its next call 50 ms
        ahead, and a paced run's first samples went out up to 45 ms late.
        """
        if not self._warm:
            # load the kernels now (numba's cache; seconds when cold), while DDS discovers the
            # peers: a paced run whose first chunk compiled after its clock had started ran
            # the first setpoint seconds too long
            make_stepper(self.scenario, self.params.vehicle, live=self.velocity).advance(
                np.zeros((2, 24)))
            self._warm = True
            self._created = time.monotonic()     # startup_timeout_s: for the peers, from now
        if not self._wait_for_peers():
            return
        self.timer.cancel()
        self.destroy_timer(self.timer)
        self.start = time.monotonic()
        self.timer = self.create_timer(self._tick_s, self._tick)
        self._tick()

    def _tick(self) -> None:
        if self.start is None:
            return
        now = time.monotonic()
        on_time = self.pacer.due(now - self.start, self.stepper.n_max)
        allowed = self.gate.allowed_until()
        due = min(on_time, allowed)
        while self.stepper.k <= due and not self.stepper.done:
            if self.velocity:
                self._apply_setpoint()
            first = self.stepper.k
            n = self.stepper.advance(self.buffer[:min(_CHUNK, due - first + 1)])
            self._publish(first, self.buffer[:n])
        if self.stepper.done:
            self._finish()
        else:       # (a wait starts when a step is due on time but past the window)
            self.gate_waits.update(now, self.gate.slowest()
                                   if allowed < on_time and self.stepper.k > allowed else None)

    def _finish(self) -> None:
        """Announce the last published step; end once every peer has acknowledged it."""
        if self.final_step is None:
            last = self.stepper.k - 1
            self.final_step = last - last % self.gt_step
            self.pub_end.publish(rm.header(self.factory, self._sim_stamp(self.final_step),
                                           self.get_fully_qualified_name()))
            self._end_wall = time.monotonic()
            ran_s = self._end_wall - (self.start or self._end_wall)
            sim_s = last / self.scenario.rates.sim_hz
            self.get_logger().info(f'sequence finished at step {last}: {sim_s:.3f} s simulated '
                                   f'in {ran_s:.3f} s ({sim_s / max(ran_s, 1e-9):.2f}x real '
                                   f'time); waiting for the peers to acknowledge step '
                                   f'{self.final_step}')
            self.gate_waits.update(self._end_wall, None)
            if self.gate_waits.summary():
                self.get_logger().info(self.gate_waits.summary())
            if self.lateness_s:
                late = np.array(self.lateness_s) * 1e3
                self.get_logger().info(
                    f'lateness of the published ground truth (and /clock) behind the wall '
                    f'clock at real_time_factor {self.pacer.rtf:g}: median '
                    f'{np.median(late):.2f} ms, p99 {np.percentile(late, 99):.2f} ms, max '
                    f'{late.max():.2f} ms over {late.size} samples')
        final = self.final_step if self.final_step is not None else 0
        silent = sorted(p for p, step in self.gate.acked.items() if step < final)
        end_wall = self._end_wall if self._end_wall is not None else time.monotonic()
        if silent and time.monotonic() - end_wall < FINAL_ACK_TIMEOUT_S:
            return
        self.timer.cancel()
        if silent:
            self.get_logger().error(f'{", ".join(silent)} did not acknowledge the final step '
                                    f'{self.final_step} within {FINAL_ACK_TIMEOUT_S:g} s')
            self.exit_code = 1
        rclpy.try_shutdown()

    def _sim_stamp(self, step: int) -> int:
        return stamp_ns(step, self.scenario.rates.sim_hz)

    def _publish(self, first: int, rows: np.ndarray) -> None:
        # (the chunk's stamps only: stamps from step 0 cost a paced run more every tick)
        stamps = stamps_ns(rows.shape[0], self.scenario.rates.sim_hz, first)
        keep = (first + np.arange(rows.shape[0])) % self.gt_step == 0
        stamps, rows = stamps[keep], rows[keep]
        kin = body_kinematics(stamps, rows, 1)
        rot, omega, domega = kin.rotation, kin.omega_b, kin.domega_b
        if self.pacer.rtf > 0 and self.start is not None:
            wall = time.monotonic() - self.start
            self.lateness_s += [wall - s / 1e9 / self.pacer.rtf for s in stamps]
        quats = matrix_quaternion_wxyz(rot)
        v_body = np.einsum('nji,nj->ni', rot, kin.velocity_m_s)
        a_body = np.einsum('nji,nj->ni', rot, kin.accel_m_s2)
        m = self.messages
        if stamps.size:     # as bytes built in numpy (rclpy's nine objects per point: slow)
            self.pub_state.publish(encode_state(
                stamps, np.concatenate([quats, kin.position_m, v_body, omega, a_body, domega],
                                       axis=1), 'world', (self.messages.base,)))
        # per sample only what someone listens to (the recorder takes the ground truth
        # from the state): /clock, pose, odom, accel, /tf
        listened = [(pub, msg) for pub, msg in ((self.pub_clock, m.clock), (self.pub_pose, m.pose),
                                                (self.pub_odom, m.odom), (self.pub_accel, m.accel),
                                                (self.pub_tf, m.tf))
                    if pub is not None and msg is not None and pub.get_subscription_count() > 0]
        if not listened:
            return
        for i, stamp in enumerate(self.out_stamps(stamps)):     # what ROS sees
            m.fill(stamp, quats[i], kin.position_m[i], v_body[i], omega[i], a_body[i],
                   domega[i])
            for pub, msg in listened:       # (the kept messages, filled in place above)
                pub.publish(msg)


class GroundTruthMessages:
    """The vehicle's messages, kept and filled in place per sample (rclpy copies on publish).

    Building an Odometry through the message factory costs about 100 us in
    rclpy's field checks; setting the scalars of a kept one about 2 us.
    """

    def __init__(self, f: RclpyFactory, world: str, base: str, tf_child: str | None) -> None:
        """``tf_child``: the frame the ground truth moves on /tf (None: no /tf)."""
        zero, eye = np.zeros(3), np.eye(3)
        self.clock: Clock = f.make('rosgraph_msgs/msg/Clock', clock=rm.stamp(f, 0))
        self.pose: PoseStamped = rm.pose_stamped_msg(f, 0, world, eye, zero)
        self.odom: Odometry = rm.odometry_msg(f, 0, world, base, eye, zero, zero, zero)
        self.accel: AccelStamped = f.make(
            'geometry_msgs/msg/AccelStamped', header=rm.header(f, 0, base),
            accel=f.make('geometry_msgs/msg/Accel', linear=rm.vector(f, zero),
                         angular=rm.vector(f, zero)))
        self.tf = rm.tf_msg(f, [rm.transform_msg(f, 0, world, tf_child, eye, zero)]) \
            if tf_child is not None else None
        self.base = base

    def fill(self, stamp_ns: int, q_wxyz: np.ndarray, p_m: np.ndarray, v_body: np.ndarray,
             omega_body: np.ndarray, a_body: np.ndarray, domega_body: np.ndarray) -> None:
        """Set every message to one sample (pose in world, rates in base_link)."""
        self.clock.clock.sec = stamp_ns // 1_000_000_000
        self.clock.clock.nanosec = stamp_ns % 1_000_000_000
        for header in (self.pose.header, self.odom.header, self.accel.header):
            set_stamp(header, stamp_ns)
        for pose in (self.pose.pose, self.odom.pose.pose):
            set_vector(pose.position, p_m)
            set_quaternion(pose.orientation, q_wxyz)
        set_vector(self.odom.twist.twist.linear, v_body)
        set_vector(self.odom.twist.twist.angular, omega_body)
        set_vector(self.accel.accel.linear, a_body)
        set_vector(self.accel.accel.angular, domega_body)
        if self.tf is not None:
            transform = self.tf.transforms[0]
            set_stamp(transform.header, stamp_ns)
            set_vector(transform.transform.translation, p_m)
            set_quaternion(transform.transform.rotation, q_wxyz)

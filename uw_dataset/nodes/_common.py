# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Shared pieces of the uw_dataset nodes: parameters, QoS, message factory, main()."""
from __future__ import annotations

import array
import functools
import importlib
import resource
import sys
from typing import Any, Callable, Iterable, Protocol

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import Point, Quaternion, Vector3
from rcl_interfaces.msg import SetParametersResult
from rclpy.timer import Timer
from std_msgs.msg import Header

from uw_dataset.base.naming import mav_name
from uw_dataset.base.timebase import stamp_ns, step_of_stamp
from uw_dataset.config.scenario import Scenario, VehicleSpec, load_scenario
from uw_dataset.core.live import parse_node_parameters
from uw_dataset.errors import UwDatasetError
from uw_dataset.io.bag.cdr_state import fixed_messages, pack_records, unpack_records
from uw_dataset.io.bag.messages import MessageFactory
from uw_dataset.nodes.entry import has_package
from uw_dataset.nodes.parameters import declare_parameters

__all__ = ['RclpyFactory', 'UwNode', 'LockstepChannel', 'start_lockstep', 'frame_of',
           'sensor_qos', 'LATCHED_QOS', 'RECORD_QOS',
           'run_node', 'stamp_ns_of', 'ACK_TOPIC', 'END_TOPIC', 'STATE_TOPIC',
           'SETPOINT_TOPIC', 'PILOT_TOPIC',
           'STATE_TYPE',
           'has_tf2_msgs', 'set_stamp', 'set_vector', 'set_quaternion', 'row_messages',
           'imu_row', 'pack_records', 'unpack_records', 'SampleStream', 'RECORDS']


def sensor_qos(window_steps: int) -> QoSProfile:
    """Sensor streams: reliable, keep-last deep enough for a lockstep window.

    A stream has at most one sample per sim step and the vehicle runs at most
    ``window_steps`` ahead of the slowest acknowledgement, so nothing is dropped.
    """
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE,
                      history=HistoryPolicy.KEEP_LAST, depth=max(1000, window_steps + 64))


LATCHED_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST, depth=1)
RECORD_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE,
                        history=HistoryPolicy.KEEP_ALL)
# The suite's own topics, private to the vehicle (``~/<name>``); a peer reaches them as
# ``<vehicle_node>/<name>``. ACK: each peer's Header (frame_id = its fully qualified name,
# stamp = the last sim step it handled). END: the last step (latched). STATE: the vehicle
# state for the sensor nodes, batched: header = first sample's stamp, per point (one per
# ground-truth sample) transforms[0] = pose of base_link in world, velocities[0] = body
# velocity and rate, accelerations[0] = body acceleration (no gravity) and angular
# acceleration, time_from_start = stamp - header stamp. Velocity reference (teleop): the
# bridge forwards cmd_vel as a Twist on SETPOINT; the vehicle announces each setpoint it
# applies, stamped with the sim step it holds from, on PILOT (TwistStamped), which the
# bridge records as pilot.csv.
ACK_TOPIC = 'ack'
END_TOPIC = 'end'
STATE_TOPIC = 'state'
SETPOINT_TOPIC = 'velocity_reference'
PILOT_TOPIC = 'pilot'
RECORDS = '_records'    # <topic>/_records: a stream's samples in batches (SampleStream)
# how often a node looks whether its vehicle has left (0.5 s kept the suite up to 0.5 s
# after the recorder had finished)
_VEHICLE_WATCH_S = 0.1
STATE_TYPE = 'trajectory_msgs/msg/MultiDOFJointTrajectory'


def has_tf2_msgs() -> bool:
    """Whether tf2_msgs exists (it has no PyPI wheel): /tf is then published live."""
    return has_package('tf2_msgs')


class RclpyFactory:
    """io.bag.messages factory building rclpy message classes."""

    def __init__(self) -> None:
        self._classes: dict[str, type] = {}

    def cls(self, type_name: str) -> type:
        """Return the rclpy class of ``pkg/msg/Name``."""
        if type_name not in self._classes:
            pkg, _, name = type_name.split('/')
            self._classes[type_name] = getattr(importlib.import_module(f'{pkg}.msg'), name)
        return self._classes[type_name]

    def make(self, type_name: str, **fields: Any) -> Any:
        """Return a message; numpy arrays become the Python types rclpy setters accept."""
        for key, value in fields.items():
            if isinstance(value, np.ndarray):
                fields[key] = value.astype(float).tolist()
        return self.cls(type_name)(**fields)

    def uint8(self, values: np.ndarray) -> Any:
        """Return a uint8[] field value."""
        return array.array('B', np.ascontiguousarray(values, dtype=np.uint8).tobytes())


def set_stamp(header: Header, stamp_ns: int) -> None:
    """Set a kept std_msgs/Header's stamp in place (integer nanoseconds)."""
    header.stamp.sec = stamp_ns // 1_000_000_000
    header.stamp.nanosec = stamp_ns % 1_000_000_000


def set_vector(msg: Vector3 | Point, v: np.ndarray) -> None:
    """Set x, y, z of a kept Vector3/Point in place (numpy float64 is a float)."""
    msg.x, msg.y, msg.z = float(v[0]), float(v[1]), float(v[2])


def row_messages(stamps_ns: Iterable[int] | np.ndarray, frame_id: str, template: np.ndarray,
                 columns: list[tuple[slice, np.ndarray]]) -> list[bytes]:
    """Return the CDR bytes of one fixed-layout message per stamp, built for all at once.

    ``template``: the message's float64 fields after its header (e.g. :func:`imu_row`),
    each message that with ``columns`` (slice of the fields, (N, k) values) set. rclpy
    converts and serialises a message object per publish (~12 us for an Imu); the bytes
    of io.bag.cdr_state.fixed_messages cost ~2 us each to build and ~3 us to publish.
    """
    stamps = np.asarray(list(stamps_ns), dtype=np.int64)
    values = np.repeat(np.asarray(template, dtype=float)[None, :], stamps.size, axis=0)
    for where, data in columns:
        values[:, where] = data
    return fixed_messages(stamps, (frame_id,), values)


class SampleStream:
    """A per-sample topic and its batches for the recorder on ``<topic>/_records``.

    The recorder takes a node's samples a chunk at a time (one callback, not one per
    sample: rclpy's executor cost more than recording them); the topic itself carries
    each sample while anything subscribes to it (checked per chunk).
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, qos: QoSProfile) -> None:
        from std_msgs.msg import UInt8MultiArray
        self.pub = node.create_publisher(msg_type, topic, qos)
        self.records = node.create_publisher(UInt8MultiArray, f'{topic}/{RECORDS}', qos)

    def publish(self, raws: list[bytes]) -> None:
        """Publish a chunk's messages (CDR bytes, in stamp order)."""
        if not raws:
            return
        self.records.publish(pack_records(raws))
        if self.pub.get_subscription_count() > 0:
            for raw in raws:
                self.pub.publish(raw)


def imu_row(msg: Any) -> np.ndarray:
    """Return the 37 float64 fields of a sensor_msgs/Imu in CDR order (gyro 13:16, accel 25:28)."""
    o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    return np.array([o.x, o.y, o.z, o.w, *msg.orientation_covariance, w.x, w.y, w.z,
                     *msg.angular_velocity_covariance, a.x, a.y, a.z,
                     *msg.linear_acceleration_covariance], dtype=float)


def set_quaternion(msg: Quaternion, wxyz: np.ndarray) -> None:
    """Set a kept Quaternion in place from [w, x, y, z]."""
    msg.w, msg.x, msg.y, msg.z = float(wxyz[0]), float(wxyz[1]), float(wxyz[2]), float(wxyz[3])


class Stamp(Protocol):
    """A builtin_interfaces Time or Duration (rclpy's, or rosbags' read from a bag)."""

    sec: int
    nanosec: int


def stamp_ns_of(stamp: Stamp) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (or Duration)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def frame_of(scenario: Scenario, vehicle_id: str, name: str) -> str:
    """Frame id of a vehicle's frame: ``mav<id>/<name>`` when the scenario has several."""
    return f'{mav_name(vehicle_id)}/{name}' if len(scenario.vehicles) > 1 else name


class UwNode(Node):
    """A node configured by the scenario file (ROS parameter ``scenario``).

    Its topics are relative (``imu0``, ``ground_truth/pose``): the namespace places
    them. ``/clock``, ``/tf`` and ``/tf_static`` are global. A node serving vehicle k
    of a scenario with several vehicles runs in a namespace ending in ``mav<id>``, as
    ``uw-dataset live`` and the launch file start it.
    """

    # the parameters this node reads beyond nodes.parameters.COMMON
    PARAMETERS: tuple[str, ...] = ()
    SERVES_VEHICLE = True                   # reads ``vehicle`` (the recorder: every vehicle)

    def __init__(self, name: str, overrides: dict[str, Any] | None = None, *,
                 namespace: str | None = None, cli_args: list[str] | None = None) -> None:
        from rclpy.parameter import Parameter
        super().__init__(name, namespace=namespace, cli_args=cli_args,
                         parameter_overrides=[Parameter(k, value=v) for k, v in
                                              (overrides or {}).items()])
        names = ('vehicle',) * self.SERVES_VEHICLE + self.PARAMETERS
        self.params = parse_node_parameters(declare_parameters(self, names))
        self.scenario = load_scenario(self.params.scenario)
        if self.params.vehicle >= len(self.scenario.vehicles):
            raise UwDatasetError(f'parameter vehicle: scenario has '
                                 f'{len(self.scenario.vehicles)} vehicle(s)')
        self.spec = self.scenario.vehicles[self.params.vehicle]
        if self.SERVES_VEHICLE:
            self._check_namespace()
        # the suite's own topics (state, ack, end, pilot) carry sim time; every message a
        # ROS user sees carries sim time + sequence.start_time (``out_stamps``)
        self.start_ns = self.scenario.sequence.start_time_ns
        self.factory = RclpyFactory()
        self.sensor_qos = sensor_qos(self.params.lockstep_window)
        self.exit_code = 0
        self.add_on_set_parameters_callback(self._refuse_changes)

    def create_timer(self, timer_period_sec: float, callback: Callable, callback_group=None,
                     clock=None, autostart: bool = True) -> Timer:
        """Create a timer on the steady clock (unless given another).

        The suite makes /clock itself: with ``use_sim_time`` a timer on the node's
        clock would wait for a /clock that only starts once the timers have run.
        """
        from rclpy.clock import Clock, ClockType
        return super().create_timer(timer_period_sec, callback, callback_group,
                                    clock or Clock(clock_type=ClockType.STEADY_TIME), autostart)

    def _check_namespace(self) -> None:
        if len(self.scenario.vehicles) == 1:
            return
        want = mav_name(self.spec.id)
        if self.get_namespace().rstrip('/').rsplit('/', 1)[-1] != want:
            raise UwDatasetError(
                f'namespace {self.get_namespace()}: vehicle {self.params.vehicle} of a '
                f'scenario with {len(self.scenario.vehicles)} vehicles runs in a namespace '
                f'ending in {want} (--ros-args -r __ns:=/{want}; uw-dataset live and the '
                f'launch file do this)')

    def out_stamps(self, stamps_ns: Iterable[int] | np.ndarray) -> list[int]:
        """Return the stamps ROS sees of sim-time stamps: + ``sequence.start_time``."""
        return [self.start_ns + int(s) for s in stamps_ns]

    def exit_when_vehicle_gone(self, vehicles: list[str] | None = None) -> None:
        """Shut down once every vehicle followed (default: ``vehicle_node``) has left.

        A vehicle counts as gone once its ``~/end`` publisher, seen before, is no
        longer in the graph; its latched end message (passed to :meth:`on_end`)
        proves it existed even if the graph never showed it.
        """
        self._watched: dict[str, list] = {}         # vehicle -> [end topic, seen, gone]
        for vehicle in vehicles or [self.params.vehicle_node]:
            sub = self.create_subscription(Header,
                                           f'{vehicle}/{END_TOPIC}',
                                           functools.partial(self._saw_vehicle, vehicle),
                                           LATCHED_QOS)
            self._watched[vehicle] = [sub.topic_name, False, False]
        self._vehicle_watch = self.create_timer(_VEHICLE_WATCH_S, self._watch_vehicle)

    def _saw_vehicle(self, vehicle: str, msg: Header) -> None:
        self._watched[vehicle][1] = True
        self.on_end(vehicle, msg)

    def on_end(self, vehicle: str, msg: Header) -> None:
        """Handle a vehicle's end message (its last step); default: nothing."""

    def _watch_vehicle(self) -> None:
        if not rclpy.ok():
            return
        for watch in self._watched.values():
            if self.count_publishers(watch[0]):
                watch[1] = True
            elif watch[1]:
                watch[2] = True
        if all(gone for _, _, gone in self._watched.values()):
            self._vehicle_watch.cancel()
            self.on_vehicle_gone()

    def on_vehicle_gone(self) -> None:
        """End this node's spin: the vehicles have left."""
        rclpy.try_shutdown()

    def sensor_mounts(self, spec: VehicleSpec | None = None) -> list:
        """(frame, is_camera, pose in base_link) of every sensor, for /tf_static."""
        spec = spec or self.spec
        sensors = spec.sensors
        return ([(self.frame(s.name, spec), False, s.mount.matrix) for s in sensors.non_camera]
                + [(self.frame(s.name, spec), True, s.mount.matrix) for s in sensors.cameras])

    def static_transforms(self, f: MessageFactory, spec: VehicleSpec | None = None) -> list:
        """/tf_static of a vehicle (default: this node's): every mount, each sonar's frame."""
        from uw_dataset.io.bag import messages as rm
        from uw_dataset.io.bag.acoustic import sonar_frame_transform
        spec = spec or self.spec
        start = self.start_ns                    # the first stamp, as in a converted bag
        return rm.static_transforms(f, start, self.frame('base_link', spec),
                                    self.sensor_mounts(spec)) + [
            sonar_frame_transform(f, start, self.frame(s.name, spec))
            for s in spec.sensors.sonars]

    def frame(self, name: str, spec: VehicleSpec | None = None) -> str:
        """Frame id of this node's vehicle (or ``spec``'s), prefixed when there are several."""
        return frame_of(self.scenario, (spec or self.spec).id, name)

    def _refuse_changes(self, params: list) -> SetParametersResult:
        return SetParametersResult(successful=False,
                                   reason='uw_dataset nodes read their parameters at start; '
                                          'restart the node to change them')


class LockstepChannel:
    """A lockstep peer's side of one vehicle: readiness, acknowledgements, the final step.

    The peer node calls :meth:`progress` whenever it has handled more, and
    :meth:`end` with the vehicle's end message. ``handled_until()`` is the last sim
    step fully handled, ``ready()`` whether the vehicle may start, and
    ``on_final()`` runs once the final step is acknowledged. Acknowledgements go to
    ``<vehicle>/ack`` with this node's fully qualified name as frame_id.
    """

    def __init__(self, node: UwNode, vehicle: str, handled_until: Callable[[], int],
                 ready: Callable[[], bool] = lambda: True,
                 on_final: Callable[[], None] = lambda: None) -> None:
        self.node = node
        self.vehicle = vehicle
        self.pub_ack = node.create_publisher(Header,
                                             f'{vehicle}/{ACK_TOPIC}', node.sensor_qos)
        self.every_steps = max(1, node.params.lockstep_window // 4)
        self.started = False
        self.last_ack = -1
        self.final_step: int | None = None
        self.final_acked = False
        self._handled_until, self._ready, self._on_final = handled_until, ready, on_final

    def say_ready(self) -> None:
        """Announce readiness (step 0) until data flows, once the peer is ready."""
        if not self.started and self._ready():
            self._publish_ack(0)

    def _publish_ack(self, step: int) -> None:
        from uw_dataset.io.bag.messages import header
        stamp = stamp_ns(step, self.node.scenario.rates.sim_hz)
        self.pub_ack.publish(header(self.node.factory, stamp,
                                    self.node.get_fully_qualified_name()))

    def progress(self) -> None:
        """Acknowledge what is handled now if it moved on by a window quarter (or is final)."""
        self.started = True
        done = self._handled_until()
        if done - self.last_ack >= self.every_steps:
            self.last_ack = done
            self._publish_ack(done)
        self._try_final()

    def end(self, msg: Header) -> None:
        """Note the final step the vehicle announced; acknowledge it once handled."""
        self.final_step = step_of_stamp(stamp_ns_of(msg.stamp),
                                        self.node.scenario.rates.sim_hz)
        self._try_final()

    def _try_final(self) -> None:
        if self.final_step is None or self.final_acked:
            return
        if self._handled_until() >= self.final_step:
            self.final_acked = True
            self._publish_ack(self.final_step)
            self._on_final()


def start_lockstep(node: UwNode, channels: list[LockstepChannel]) -> None:
    """Announce readiness on every channel until it runs; watch the vehicles' end."""
    def hello() -> None:
        for channel in channels:
            channel.say_ready()
        if all(c.started for c in channels):
            timer.cancel()
    timer = node.create_timer(0.2, hello)
    node.exit_when_vehicle_gone([c.vehicle for c in channels])


_DRAIN = 256


class DrainingExecutor(SingleThreadedExecutor):
    """A single-threaded executor that takes every waiting message of a ready subscription.

    rclpy's executor rebuilds its wait set for each message it takes; at the
    message rates of a lockstep run that, not our callbacks, is most of a
    node's time (py-spy: ~70 % in the recorder). Taking up to 256 queued messages
    per wake-up keeps the callbacks and their order per topic unchanged. Relies
    on ``Executor._take_subscription`` of rclpy 7.1 (Jazzy); elsewhere it falls
    back to the stock behaviour.
    """

    def _take_subscription(self, sub):  # noqa: D102 - rclpy's hook
        take = getattr(super(), '_take_subscription')
        first = take(sub)
        if first is None:
            return None
        more: list[Any] = []
        try:
            with sub.handle:
                while len(more) < _DRAIN:
                    info = sub.handle.take_message(sub.msg_type, sub.raw)
                    if info is None:
                        break
                    more.append(info[0])
        except Exception:  # noqa: BLE001 - a destroyed subscription: deliver what we have
            pass

        async def _execute():
            await first()
            for msg in more:
                sub.callback(msg)

        return _execute


def _executor() -> SingleThreadedExecutor:
    if hasattr(SingleThreadedExecutor, '_take_subscription'):
        return DrainingExecutor()
    return SingleThreadedExecutor()


def cpu_time_line() -> str:
    """Return this process's CPU time so far, for the node's log (a measure load cannot skew).

    ``uw-dataset live`` keeps each node's log; tools/bench_live.py adds these up.
    """
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return f'cpu time: {usage.ru_utime:.3f} s user, {usage.ru_stime:.3f} s system'


def run_node(factory: Callable[[], Node]) -> None:
    """Spin a node until shutdown (every main()); one-line errors for bad configuration.

    At the end the node's ``close(failed)`` runs, if it has one: ``failed`` is the
    exception a callback raised (its traceback follows), else None.
    """
    rclpy.init(args=sys.argv)
    node = None
    code = 0
    failed: BaseException | None = None
    try:
        node = factory()
        executor = _executor()
        executor.add_node(node)
        executor.spin()
    except UwDatasetError as exc:
        sys.stderr.write(f'uw_dataset: error: {exc}\n')
        code = 2 if node is None else 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as exc:     # a bug: its traceback, and no output passed off as complete
        failed = exc
        raise
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close(failed)
            code = code or getattr(node, 'exit_code', 0)
            node.get_logger().info(cpu_time_line())
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    if code:
        sys.exit(code)

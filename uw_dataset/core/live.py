# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Live-run logic of the ROS nodes, kept free of ROS so it is tested everywhere.

* :class:`Decimator`: which sim-rate samples a sensor at ``rate_hz`` takes.
* :class:`Pacer`: how many sim steps are due at a wall-clock instant for a real
  time factor (0 = as fast as possible).
* :class:`LockstepGate`: the vehicle may run at most ``window`` steps ahead of
  the slowest acknowledging sensor node, so nothing is lost when running as
  fast as possible.
* :func:`ground_truth_step`: the sim-step decimation of the live ground truth.
* :class:`StreamCompleteness`: up to which sim step a recorder holds every stream.
* :func:`parse_node_parameters`: validated node parameters.
* :func:`suite_nodes`: the processes of a live run of every vehicle, each in its namespace.

Shutdown without loss: the vehicle publishes the last step it published on its
private ``~/end``; every lockstep peer acknowledges that step once it has
handled it (the recorder: once every stream it records is complete up to it),
and the vehicle ends only when all have, or fails naming those that did not.
"""
from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

from uw_dataset.base.naming import GROUND_TRUTH_TF, GROUND_TRUTH_TF_CHOICES, mav_name
from uw_dataset.base.timebase import common_decimation, decimation, divides, step_of_stamp
from uw_dataset.config.scenario import Scenario
from uw_dataset.errors import ConfigError

__all__ = ['suite_nodes', 'SuiteNode', 'RUN_PARAMETERS', 'run_parameters',
           'vehicle_namespace', 'join_name', 'VEHICLE_NODE',
           'Decimator', 'Pacer', 'LockstepGate', 'GateWaits', 'NodeParameters',
           'parse_node_parameters',
           'ground_truth_step', 'StreamCompleteness', 'DEFAULT_WINDOW_STEPS',
           'DEFAULT_STARTUP_TIMEOUT_S']

DEFAULT_WINDOW_STEPS = 4000
DEFAULT_STARTUP_TIMEOUT_S = 120.0


class Decimator:
    """Select the samples of a ``rate_hz`` stream out of a ``sim_hz`` stream by stamp."""

    def __init__(self, sim_hz: int, rate_hz: float) -> None:
        if not divides(rate_hz, sim_hz):
            raise ConfigError(f'rate {rate_hz:g} Hz does not divide sim_hz {sim_hz}')
        self.sim_hz = sim_hz
        self.step = decimation(sim_hz, rate_hz)

    def step_of(self, stamp_ns: int) -> int:
        """Sim step index of a stamp (stamps are round(k 1e9 / sim_hz))."""
        return step_of_stamp(stamp_ns, self.sim_hz)

    def takes(self, stamp_ns: int) -> bool:
        """Whether the stream samples at this sim stamp."""
        return self.step_of(stamp_ns) % self.step == 0


class Pacer:
    """Sim steps due after ``elapsed_s`` of wall time at a real-time factor."""

    def __init__(self, sim_hz: int, real_time_factor: float) -> None:
        if real_time_factor < 0 or not math.isfinite(real_time_factor):
            raise ConfigError(f'real_time_factor must be >= 0 (0 = as fast as possible), '
                              f'got {real_time_factor}')
        self.sim_hz = sim_hz
        self.rtf = real_time_factor

    def due(self, elapsed_s: float, limit: int) -> int:
        """Return the index of the last step due, capped at ``limit``."""
        if self.rtf == 0.0:
            return limit
        return min(limit, int(math.floor(elapsed_s * self.rtf * self.sim_hz + 1e-9)))


class LockstepGate:
    """Bound how far the publisher runs ahead of acknowledging subscribers.

    Args:
        peers: Names of the nodes that must acknowledge each step.
        window: Steps the publisher may run ahead of the slowest peer.
    """

    def __init__(self, peers: list[str], window: int) -> None:
        if window < 1:
            raise ConfigError(f'lockstep window must be >= 1, got {window}')
        self.window = window
        self.acked = {p: -1 for p in peers}
        self.ready: set[str] = set()

    def ack(self, peer: str, step: int) -> None:
        """Record that ``peer`` is up and has processed every step up to ``step``."""
        if peer in self.acked:
            self.ready.add(peer)
            self.acked[peer] = max(self.acked[peer], step)

    def allowed_until(self) -> int:
        """Last step the publisher may publish now (-1 until every peer has reported)."""
        if not self.acked:
            return 2 ** 62
        if len(self.ready) < len(self.acked):
            return -1
        return min(self.acked.values()) + self.window

    def slowest(self) -> str | None:
        """Return the peer whose acknowledgement holds the publisher back (None: no peers)."""
        return min(self.acked, key=lambda p: self.acked[p]) if self.acked else None


class GateWaits:
    """Wall time the publisher spent held back by a lockstep gate, per slowest peer.

    ``update(now, peer)`` after each tick: ``peer`` is the peer it waits for, or None
    when it is not waiting; a wait is charged to the peer that was slowest as it began.
    """

    def __init__(self) -> None:
        self.total_s: dict[str, float] = {}
        self._since: float | None = None
        self._peer: str | None = None

    def update(self, now: float, peer: str | None) -> None:
        """Start, go on with or end a wait at wall time ``now`` (seconds)."""
        if self._since is not None and self._peer is not None and peer != self._peer:
            self.total_s[self._peer] = self.total_s.get(self._peer, 0.0) + now - self._since
            self._since = None
        if peer is not None and self._since is None:
            self._since, self._peer = now, peer

    def summary(self) -> str:
        """Return the waits as text, longest first ('' when it never waited)."""
        waits = sorted(self.total_s.items(), key=lambda kv: -kv[1])
        if not waits:
            return ''
        return (f'{sum(self.total_s.values()):.3f} s held back by the lockstep window ('
                + ', '.join(f'{p} {s:.3f} s' for p, s in waits) + ')')


def ground_truth_step(scenario: Scenario, vehicle: int = 0) -> int:
    """Sim steps between live ground-truth samples: the gcd of the sensors' decimations.

    With the usual rates this is imu0's decimation, so the live ground truth has
    the samples of the offline ``state_groundtruth_estimate0`` (imu0's stamps);
    every sensor's sample instant is one of them.
    """
    sim_hz = scenario.rates.sim_hz
    sensors = scenario.vehicles[vehicle].sensors
    return common_decimation(sim_hz, [s.rate_hz for s in sensors.non_camera + sensors.cameras])


VEHICLE_NODE = 'vehicle_simulator'


def join_name(namespace: str, name: str) -> str:
    """Return ``name`` resolved in ``namespace`` (an absolute name stays as it is)."""
    if name.startswith('/'):
        return name
    return f'{namespace.rstrip("/")}/{name}'


def vehicle_namespace(scenario: Scenario, index: int, namespace: str = '') -> str:
    """Return the namespace of vehicle ``index``'s nodes in a run under ``namespace``.

    One vehicle: the run's namespace itself (``/`` by default: today's topic names).
    Several: ``<namespace>/mav<id>``, so that every vehicle has the same relative names.
    """
    root = '/' + namespace.strip('/')
    if len(scenario.vehicles) == 1:
        return root
    return join_name(root, mav_name(scenario.vehicles[index].id))


@dataclasses.dataclass(frozen=True)
class SuiteNode:
    """One process of a live run: the node, its namespace and the parameters it gets."""

    executable: str
    namespace: str                          # absolute
    parameters: tuple[tuple[str, Any], ...] = ()

    @property
    def fqn(self) -> str:
        """The node's fully qualified name."""
        return join_name(self.namespace, self.executable)

    @property
    def label(self) -> str:
        """A file-name-safe name: ``mav1.imu_simulator`` (``imu_simulator`` at the root)."""
        return self.fqn.strip('/').replace('/', '.')


# a run's own settings -> the nodes that take each as a parameter (`uw-dataset live` and
# launch/simulate.launch.py both read this table)
RUN_PARAMETERS: dict[str, tuple[str, ...]] = {
    'ground_truth_tf': ('vehicle_simulator', 'recorder'),
    'real_time_factor': ('vehicle_simulator',),
    'out': ('dvl_simulator', 'sonar_simulator', 'recorder', 'teleop_bridge'),
    'record_clock': ('recorder',),
    'render_folder': ('recorder',),
}


def run_parameters(executable: str, values: dict[str, Any]) -> dict[str, Any]:
    """Return the run settings of ``values`` node ``executable`` takes (:data:`RUN_PARAMETERS`)."""
    return {key: values[key] for key, takers in RUN_PARAMETERS.items()
            if executable in takers and key in values}


def suite_nodes(scenario: Scenario, namespace: str = '') -> list[SuiteNode]:
    """Return the nodes of a live run of every vehicle (the recorder first, each vehicle last).

    Per vehicle, in its namespace (:func:`vehicle_namespace`): the waypoints, IMU,
    pressure and camera nodes; ``dvl_simulator`` when the vehicle has a DVL or an
    altimeter, ``sonar_simulator`` with a sonar, ``teleop_bridge`` when it is piloted;
    then ``vehicle_simulator``, whose lockstep peers (by fully qualified name) are its
    sensor nodes and the one recorder, in ``namespace``, which records every vehicle.
    The first vehicle alone publishes ``/clock``.
    """
    root = '/' + namespace.strip('/')
    recorder = SuiteNode('recorder', root)
    nodes = [recorder]
    for index, spec in enumerate(scenario.vehicles):
        ns = vehicle_namespace(scenario, index, namespace)
        sensors = spec.sensors
        acoustic = ('dvl_simulator',) * bool(sensors.dvls or sensors.altimeters) \
            + ('sonar_simulator',) * bool(sensors.sonars)
        peers = tuple(join_name(ns, n) for n in ('imu_simulator', 'pressure_simulator',
                                                 'camera_publisher') + acoustic)
        piloted = ('teleop_bridge',) * (spec.reference is not None)
        for name in ('waypoint_publisher', 'imu_simulator', 'pressure_simulator',
                     'camera_publisher') + acoustic + piloted:
            nodes.append(SuiteNode(name, ns, (('vehicle', index),)))
        nodes.append(SuiteNode(VEHICLE_NODE, ns, (
            ('vehicle', index), ('lockstep_peers', ','.join(peers + (recorder.fqn,))),
            ('publish_clock', index == 0))))
    return nodes


class StreamCompleteness:
    """Track, per recorded stream of a known decimation, the last sim step received.

    ``complete_until()`` is the last sim step up to which every stream has
    delivered all its samples: a stream whose last sample is step L and which
    samples every d steps holds everything up to L + d - 1. A sparse stream (a
    DVL's twist, sent only with a fix) has the samples another stream announces
    (``expect``): it is complete up to just before its earliest announced sample
    not yet received (either may arrive first).
    """

    def __init__(self, steps: dict[str, int | None], sparse: tuple[str, ...] = ()) -> None:
        self.steps = dict(steps)            # topic -> decimation (None: once, latched)
        self.last: dict[str, int] = {}
        self.pending: dict[str, set[int]] = {t: set() for t in sparse}
        self._early: dict[str, set[int]] = {t: set() for t in sparse}
        # the dense streams' bound and a stream that sets it: asked after every message, it
        # changes only when that stream moves on (the others end later already)
        self._dense: int | None = None
        self._holder: str | None = None

    def expect(self, topic: str, step: int) -> None:
        """Announce that sparse stream ``topic`` has a sample at ``step``."""
        if step in self._early[topic]:
            self._early[topic].discard(step)
        else:
            self.pending[topic].add(step)

    def received(self, topic: str, step: int) -> None:
        """Record a sample of ``topic`` at sim step ``step``."""
        if topic in self.pending:
            if step in self.pending[topic]:
                self.pending[topic].discard(step)
            else:
                self._early[topic].add(step)
        elif topic in self.steps and step > self.last.get(topic, -1):
            self.last[topic] = step
            if self._holder is None or topic == self._holder:
                self._dense = None

    def complete_until(self) -> int:
        """Last sim step for which every stream is complete (-1 before any)."""
        if self._dense is None:
            ends = [(2 ** 62, '')]
            for topic, step in self.steps.items():
                if topic not in self.last:
                    return -1
                ends.append((2 ** 62 if step is None else self.last[topic] + step - 1, topic))
            self._dense, holder = min(ends)
            self._holder = holder or None
        sparse = [min(p) - 1 for p in self.pending.values() if p]
        return min([self._dense, *sparse]) if sparse else self._dense

    def missing(self, final_step: int) -> list[str]:
        """Streams not yet complete up to ``final_step``."""
        return sorted([t for t, step in self.steps.items()
                       if t not in self.last or (step is not None
                                                 and self.last[t] + step - 1 < final_step)]
                      + [t for t, p in self.pending.items() if p and min(p) <= final_step])


@dataclasses.dataclass(frozen=True)
class NodeParameters:
    """Parameters every uw_dataset node accepts (ROS parameters of the same names)."""

    scenario: str
    vehicle: int
    real_time_factor: float
    lockstep_peers: tuple[str, ...]
    lockstep_window: int
    out: str
    render_folder: str
    ground_truth_tf: str = GROUND_TRUTH_TF
    vehicle_node: str = VEHICLE_NODE
    publish_clock: bool = True
    startup_timeout_s: float = DEFAULT_STARTUP_TIMEOUT_S
    record_clock: bool = False


def _number(values: dict[str, Any], name: str, default: float, meaning: str) -> float:
    value = values.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0 \
            or not math.isfinite(value):
        raise ConfigError(f'parameter {name}: expected a number >= 0 ({meaning}), got {value!r}')
    return float(value)


def _flag(values: dict[str, Any], name: str, default: bool) -> bool:
    value = values.get(name, default)
    if not isinstance(value, bool):
        raise ConfigError(f'parameter {name}: expected true or false, got {value!r}')
    return value


def _node_name(values: dict[str, Any]) -> str:
    name = values.get('vehicle_node', VEHICLE_NODE)
    if not isinstance(name, str) or not re.fullmatch(r'(/?[A-Za-z_][A-Za-z0-9_]*)+', name):
        raise ConfigError(f'parameter vehicle_node: expected a node name (relative or fully '
                          f'qualified), got {name!r}')
    return name


def parse_node_parameters(values: dict[str, Any]) -> NodeParameters:
    """Validate raw parameter values (from rclpy or a test) into :class:`NodeParameters`."""
    known = {f.name for f in dataclasses.fields(NodeParameters)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ConfigError(f'parameter {unknown[0]}: unknown (known: {", ".join(sorted(known))})')
    scenario = values.get('scenario', '')
    if not isinstance(scenario, str) or not scenario:
        raise ConfigError('parameter scenario: path of the scenario YAML file is required')
    vehicle = values.get('vehicle', 0)
    if isinstance(vehicle, bool) or not isinstance(vehicle, int) or vehicle < 0:
        raise ConfigError(f'parameter vehicle: expected a vehicle index >= 0, got {vehicle!r}')
    rtf = _number(values, 'real_time_factor', 1.0, '0 = as fast as possible')
    peers = values.get('lockstep_peers', [])
    if isinstance(peers, str):
        peers = [p for p in peers.split(',') if p]
    if not all(isinstance(p, str) and p for p in peers):
        raise ConfigError(f'parameter lockstep_peers: expected node names, got {peers!r}')
    window = values.get('lockstep_window', DEFAULT_WINDOW_STEPS)
    if isinstance(window, bool) or not isinstance(window, int) or window < 1:
        raise ConfigError(f'parameter lockstep_window: expected an integer >= 1, got {window!r}')
    gt_tf = values.get('ground_truth_tf', GROUND_TRUTH_TF)
    if gt_tf not in GROUND_TRUTH_TF_CHOICES:
        raise ConfigError(f'parameter ground_truth_tf: expected one of '
                          f'{", ".join(GROUND_TRUTH_TF_CHOICES)}, got {gt_tf!r}')
    return NodeParameters(scenario=scenario, vehicle=vehicle, real_time_factor=float(rtf),
                          lockstep_peers=tuple(peers), lockstep_window=window,
                          out=str(values.get('out', '')),
                          render_folder=str(values.get('render_folder', '')),
                          ground_truth_tf=gt_tf, vehicle_node=_node_name(values),
                          publish_clock=_flag(values, 'publish_clock', True),
                          startup_timeout_s=_number(values, 'startup_timeout_s',
                                                    DEFAULT_STARTUP_TIMEOUT_S,
                                                    '0 = wait for ever'),
                          record_clock=_flag(values, 'record_clock', False))

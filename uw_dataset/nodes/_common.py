# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Shared pieces of the uw_dataset nodes: parameters, QoS, message factory, main()."""
from __future__ import annotations

import array
import importlib
import sys
from typing import Any, Callable

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from uw_dataset.config.scenario import load_scenario
from uw_dataset.core.live import parse_node_parameters
from uw_dataset.errors import UwDatasetError

__all__ = ['RclpyFactory', 'UwNode', 'LockstepPeer', 'SENSOR_QOS', 'LATCHED_QOS', 'RECORD_QOS',
           'run_node', 'stamp_ns_of', 'ACK_TOPIC']

# Sensor streams: reliable so that nothing is lost (lockstep), bounded depth.
SENSOR_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE,
                        history=HistoryPolicy.KEEP_LAST, depth=1000)
LATCHED_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST, depth=1)
RECORD_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE,
                        history=HistoryPolicy.KEEP_ALL)
ACK_TOPIC = '/uw_dataset/ack'


class RclpyFactory:
    """ros_messages factory building rclpy message classes."""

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


def stamp_ns_of(stamp: Any) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


class UwNode(Node):
    """A node configured by the scenario file (ROS parameter ``scenario``)."""

    def __init__(self, name: str, overrides: dict[str, Any] | None = None) -> None:
        from rclpy.parameter import Parameter
        super().__init__(name, parameter_overrides=[Parameter(k, value=v) for k, v in
                                                    (overrides or {}).items()])
        defaults = {'scenario': '', 'vehicle': 0, 'real_time_factor': 1.0,
                    'lockstep_peers': '', 'lockstep_window': 50, 'out': '', 'render_folder': ''}
        values = {key: self.declare_parameter(key, value).value
                  for key, value in defaults.items()}
        self.params = parse_node_parameters(values)
        self.scenario = load_scenario(self.params.scenario)
        if self.params.vehicle >= len(self.scenario.vehicles):
            raise UwDatasetError(f'parameter vehicle: scenario has '
                                 f'{len(self.scenario.vehicles)} vehicle(s)')
        self.spec = self.scenario.vehicles[self.params.vehicle]
        self.prefix = f'/mav{self.spec.id}' if len(self.scenario.vehicles) > 1 else ''
        self.factory = RclpyFactory()
        self.add_on_set_parameters_callback(self._refuse_changes)

    def frame(self, name: str) -> str:
        """Frame id, prefixed with the vehicle when the scenario has several."""
        return f'mav{self.spec.id}/{name}' if self.prefix else name

    def _refuse_changes(self, params: list) -> Any:
        from rcl_interfaces.msg import SetParametersResult
        return SetParametersResult(successful=False,
                                   reason='uw_dataset nodes read their parameters at start; '
                                          'restart the node to change them')


class LockstepPeer:
    """Mixin for nodes the vehicle waits for: announce readiness, then acknowledge stamps."""

    def init_lockstep(self) -> None:
        """Create the ack publisher and the ready timer (call from __init__)."""
        self.pub_ack = self.create_publisher(self.factory.cls('std_msgs/msg/Header'), ACK_TOPIC,
                                             SENSOR_QOS)
        self._lockstep_started = False
        self._hello = self.create_timer(0.2, self._say_ready)

    def _say_ready(self) -> None:
        if self._lockstep_started:
            self._hello.cancel()
            return
        self.ack(0)

    def ack(self, stamp_ns: int) -> None:
        """Tell the vehicle every step up to ``stamp_ns`` has been handled."""
        from uw_dataset.io.ros_messages import header
        self.pub_ack.publish(header(self.factory, stamp_ns, self.get_name()))

    def data_started(self) -> None:
        """Stop announcing readiness: acknowledgements now carry real stamps."""
        self._lockstep_started = True


def run_node(factory: Callable[[], Node]) -> None:
    """Spin a node until shutdown (every main()); one-line errors for bad configuration."""
    rclpy.init(args=sys.argv)
    node = None
    try:
        node = factory()
        rclpy.spin(node)
    except UwDatasetError as exc:
        sys.stderr.write(f'uw_dataset: error: {exc}\n')
        sys.exit(2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A minimal in-process stand-in for rclpy, to exercise the node code without ROS.

It is not ROS: one process, synchronous delivery, message classes from rosbags'
Jazzy type store. It checks *our* node logic (wiring, lockstep, data flow,
recorder output); tests against real rclpy live in test_nodes.py.
"""
from __future__ import annotations

import sys
import types
from collections import defaultdict
from typing import Any, Callable

from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


class Bus:
    """Topic -> subscriber callbacks, delivered synchronously, in order."""

    def __init__(self) -> None:
        self.subs: dict[str, list] = defaultdict(list)
        self.latched: dict[str, list] = defaultdict(list)
        self.queue: list = []
        self.delivering = False
        self.timers: list = []
        self.shutdown = False

    def publish(self, topic: str, msg: Any, latched: bool) -> None:
        if latched:
            self.latched[topic].append(msg)
        self.queue.append((topic, msg))
        if self.delivering:
            return
        self.delivering = True
        try:
            while self.queue:
                t, m = self.queue.pop(0)
                for cb, raw in list(self.subs[t]):
                    cb(serialize(m) if raw else m)
        finally:
            self.delivering = False


BUS = Bus()


def _numpyfy(msg: Any) -> Any:
    """rclpy-style field values (lists, array.array) -> what rosbags serialises (numpy)."""
    import array
    import dataclasses

    import numpy as np
    for field in dataclasses.fields(msg):
        value = getattr(msg, field.name)
        if isinstance(value, array.array):
            setattr(msg, field.name, np.frombuffer(value.tobytes(), dtype=np.uint8))
        elif isinstance(value, list) and value and all(isinstance(v, (int, float))
                                                       for v in value):
            setattr(msg, field.name, np.array(value, dtype=float))
        elif isinstance(value, list) and not value and field.name in ('d',):
            setattr(msg, field.name, np.zeros(0))
        elif isinstance(value, list):
            for item in value:
                _numpyfy(item)
        elif dataclasses.is_dataclass(value):
            _numpyfy(value)
    return msg


def serialize(msg: Any) -> bytes:
    """CDR bytes of a message built by RclpyFactory on the fake classes."""
    return bytes(TYPESTORE.serialize_cdr(_numpyfy(msg), msg.__msgtype__))


class _Publisher:
    def __init__(self, topic: str, qos: Any) -> None:
        self.topic = topic
        self.latched = getattr(qos, 'durability', None) == 'transient_local'

    def publish(self, msg: Any) -> None:
        BUS.publish(self.topic, msg, self.latched)

    def get_subscription_count(self) -> int:
        return len(BUS.subs[self.topic])


class _Timer:
    def __init__(self, period: float, cb: Callable) -> None:
        self.period, self.cb, self.cancelled = period, cb, False
        BUS.timers.append(self)

    def cancel(self) -> None:
        self.cancelled = True

    def is_canceled(self) -> bool:
        return self.cancelled


class _Param:
    def __init__(self, value: Any) -> None:
        self.value = value


class Parameter:
    def __init__(self, name: str, value: Any = None) -> None:
        self.name, self.value = name, value


class _Logger:
    def info(self, text: str) -> None:
        pass

    warning = info


class Node:
    def __init__(self, name: str, parameter_overrides: list | None = None) -> None:
        self._name = name
        self._overrides = {p.name: p.value for p in parameter_overrides or []}

    def declare_parameter(self, name: str, default: Any) -> _Param:
        value = self._overrides.get(name, default)
        if type(value) is not type(default):     # rclpy refuses a retyped override too
            raise TypeError(f'parameter {name}: {type(value).__name__} for a '
                            f'{type(default).__name__} parameter')
        return _Param(value)

    def get_name(self) -> str:
        return self._name

    def get_logger(self) -> _Logger:
        return _Logger()

    def add_on_set_parameters_callback(self, cb: Callable) -> None:
        self.param_cb = cb

    def create_publisher(self, cls: type, topic: str, qos: Any) -> _Publisher:
        assert cls.__msgtype__, cls
        return _Publisher(topic, qos)

    def create_subscription(self, cls: type, topic: str, cb: Callable, qos: Any,
                            raw: bool = False) -> None:
        BUS.subs[topic].append((cb, raw))
        for msg in BUS.latched.get(topic, []):
            cb(serialize(msg) if raw else msg)

    def create_timer(self, period: float, cb: Callable) -> _Timer:
        return _Timer(period, cb)

    def destroy_node(self) -> None:
        pass


class QoSProfile:
    def __init__(self, reliability: Any = None, durability: Any = None, history: Any = None,
                 depth: int = 0) -> None:
        self.reliability = reliability
        self.durability = durability
        self.history = history
        self.depth = depth


def _enum(name: str, **values: str) -> type:
    return type(name, (), values)


def _message_module(pkg: str) -> types.ModuleType:
    mod = types.ModuleType(f'{pkg}.msg')
    for full, cls in TYPESTORE.types.items():
        p, kind, name = full.split('/')
        if p == pkg and kind == 'msg':
            setattr(mod, name, cls)
    return mod


def install() -> None:
    """Put the fake rclpy and message packages into sys.modules."""
    rclpy = types.ModuleType('rclpy')
    rclpy.ok = lambda: not BUS.shutdown
    rclpy.try_shutdown = lambda: setattr(BUS, 'shutdown', True)
    rclpy.shutdown = rclpy.try_shutdown
    rclpy.init = lambda args=None: None
    node = types.ModuleType('rclpy.node')
    node.Node = Node
    qos = types.ModuleType('rclpy.qos')
    qos.QoSProfile = QoSProfile
    qos.ReliabilityPolicy = _enum('ReliabilityPolicy', RELIABLE='reliable')
    qos.DurabilityPolicy = _enum('DurabilityPolicy', VOLATILE='volatile',
                                 TRANSIENT_LOCAL='transient_local')
    qos.HistoryPolicy = _enum('HistoryPolicy', KEEP_LAST='keep_last', KEEP_ALL='keep_all')
    executors = types.ModuleType('rclpy.executors')
    executors.ExternalShutdownException = type('ExternalShutdownException', (Exception,), {})
    parameter = types.ModuleType('rclpy.parameter')
    parameter.Parameter = Parameter
    rcl = types.ModuleType('rcl_interfaces.msg')
    rcl.SetParametersResult = lambda successful, reason: (successful, reason)
    sys.modules.update({'rclpy': rclpy, 'rclpy.node': node, 'rclpy.qos': qos,
                        'rclpy.executors': executors, 'rclpy.parameter': parameter,
                        'rcl_interfaces': types.ModuleType('rcl_interfaces'),
                        'rcl_interfaces.msg': rcl})
    for pkg in ('std_msgs', 'geometry_msgs', 'sensor_msgs', 'nav_msgs', 'tf2_msgs',
                'rosgraph_msgs', 'builtin_interfaces'):
        sys.modules[pkg] = types.ModuleType(pkg)
        sys.modules[f'{pkg}.msg'] = _message_module(pkg)


def spin_timers(limit: int = 10 ** 7) -> None:
    """Fire every live timer round-robin until shutdown or nothing is left to do."""
    for _ in range(limit):
        live = [t for t in BUS.timers if not t.cancelled]
        if BUS.shutdown or not live:
            return
        for timer in live:
            timer.cb()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The nodes' ROS parameters: one table, declared with descriptors where they are used.

Every parameter is read once at start, so each is ``read_only`` (``ros2 param describe``
says so, and rclpy refuses a set). A number is declared with dynamic typing so that
``real_time_factor:=0`` (an integer on the command line) is accepted as well as ``0.0``;
core.live.parse_node_parameters checks every value's type and range and says what is
wrong in one line (the nodes exit 2).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Union

from uw_dataset.base.naming import GROUND_TRUTH_TF
from uw_dataset.core.live import DEFAULT_STARTUP_TIMEOUT_S, DEFAULT_WINDOW_STEPS, VEHICLE_NODE
from uw_dataset.errors import ConfigError

if TYPE_CHECKING:                     # rclpy is imported where a node declares them
    from rcl_interfaces.msg import ParameterDescriptor
    from rclpy.node import Node

__all__ = ['ParameterSpec', 'ParameterValue', 'PARAMETERS', 'COMMON', 'declare_parameters']

ParameterValue = Union[str, bool, int, float]


@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter: default, kind and what it means."""

    name: str
    default: ParameterValue
    kind: str                 # 'string', 'bool', 'integer' (a range from minimum) or 'number'
    description: str
    minimum: int = 0


PARAMETERS = {p.name: p for p in (
    ParameterSpec('scenario', '', 'string', 'Path of the scenario YAML file (required).'),
    ParameterSpec('vehicle', 0, 'integer', 'Index of the vehicle of the scenario this node '
                  'serves (0: the first).'),
    ParameterSpec('lockstep_window', DEFAULT_WINDOW_STEPS, 'integer', 'Sim steps the vehicle '
                  'may run ahead of the slowest lockstep peer (also the sensor QoS depth).',
                  minimum=1),
    ParameterSpec('real_time_factor', 1.0, 'number', 'Pace of the vehicle: 1 real time, 2 twice '
                  'as fast, 0 as fast as the lockstep peers allow (>= 0; integer or double).'),
    ParameterSpec('lockstep_peers', '', 'string', 'Comma-separated names of the nodes the '
                  'vehicle waits for (empty: it waits for nobody).'),
    ParameterSpec('out', '', 'string', 'Output folder (recorder: the bag and EuRoC folder; '
                  'teleop_bridge: pilot.csv; DVL and sonar: the scene under OUT/scene).'),
    ParameterSpec('render_folder', '', 'string', 'A rendered dataset whose images the '
                  'recorder merges into the bag (empty: none).'),
    ParameterSpec('ground_truth_tf', GROUND_TRUTH_TF, 'string', 'The frame the ground truth '
                  'moves on /tf (world -> it): base_link_gt (default, REP-105: an estimator '
                  'owns odom -> base_link), base_link, or none (no /tf).'),
    ParameterSpec('vehicle_node', VEHICLE_NODE, 'string', 'The vehicle_simulator this node '
                  'follows, by name: relative to this node\'s namespace (the recorder: to each '
                  'vehicle\'s) or fully qualified. Its private topics ~/state, ~/ack, ~/end, '
                  '~/velocity_reference and ~/pilot are the suite\'s own.'),
    ParameterSpec('publish_clock', True, 'bool', 'Publish /clock (the ground-truth stamps). '
                  'One publisher per graph: with several vehicles only the first does.'),
    ParameterSpec('startup_timeout_s', DEFAULT_STARTUP_TIMEOUT_S, 'number', 'How long the '
                  'vehicle waits for its lockstep peers to come up before it fails naming '
                  'those missing (>= 0; 0 waits for ever).'),
    ParameterSpec('record_clock', False, 'bool', 'Record /clock (from the first vehicle) in '
                  'the bag, for players that replay it as it was published.'),
)}
COMMON = ('scenario', 'lockstep_window')      # every node reads these


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    from rcl_interfaces.msg import IntegerRange, ParameterDescriptor, ParameterType
    kinds = {'string': ParameterType.PARAMETER_STRING,
             'bool': ParameterType.PARAMETER_BOOL,
             'integer': ParameterType.PARAMETER_INTEGER,
             'number': ParameterType.PARAMETER_NOT_SET}       # dynamic: int or double
    descriptor = ParameterDescriptor(name=spec.name, type=kinds[spec.kind],
                                     description=spec.description, read_only=True,
                                     dynamic_typing=spec.kind == 'number')
    if spec.kind == 'integer':
        descriptor.integer_range = [IntegerRange(from_value=spec.minimum,
                                                 to_value=2 ** 31 - 1, step=1)]
    return descriptor


def declare_parameters(node: Node, names: tuple[str, ...]) -> dict[str, ParameterValue]:
    """Declare ``COMMON + names`` on ``node``; their values (ConfigError on a bad one)."""
    from rclpy.exceptions import ParameterException
    values: dict[str, ParameterValue] = {}
    for name in dict.fromkeys(COMMON + names):
        spec = PARAMETERS[name]
        try:
            values[name] = node.declare_parameter(name, spec.default, _descriptor(spec)).value
        except ParameterException as exc:
            text = ' '.join(str(exc).split())
            raise ConfigError(f'parameter {name}: {text[:300]}') from None
    return values

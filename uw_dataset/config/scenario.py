# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The scenario file: YAML in, validated and typed :class:`Scenario` out.

Every default is filled in at load time, so :func:`scenario_to_dict` of a loaded
scenario is the *resolved* scenario: loading that dict again gives an equal
:class:`Scenario`.
"""
from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import Any

import yaml

from uw_dataset.config.fossen import (FossenConfig, FossenControllerConfig, fossen_to_dict,
                                      parse_fossen, parse_fossen_controller)
from uw_dataset.config.presets import CONTROLLER_PRESETS, VEHICLE_PRESETS
from uw_dataset.config.reader import Section
from uw_dataset.config.reference import ReferenceConfig, parse_reference, reference_to_dict
from uw_dataset.config.scene import SceneConfig, parse_scene, scene_to_dict
from uw_dataset.config.sensors import (ALPHABET, EnvironmentConfig, SensorsConfig,
                                       environment_to_dict, parse_environment, parse_sensors,
                                       sensors_to_dict)
from uw_dataset.config.yaml_loader import load_yaml_file
from uw_dataset.base.timebase import (DEFAULT_START_TIME, DEFAULT_START_TIME_NS, divides,
                                      start_time_ns)
from uw_dataset.errors import ConfigError

__all__ = [
    'Scenario', 'SequenceConfig', 'RatesConfig', 'ThesisVehicleConfig', 'ControllerConfig',
    'load_resolved_scenario', 'resolved_start_ns', 'Waypoint', 'WaypointsConfig',
    'VehicleSpec', 'load_scenario', 'parse_scenario', 'scenario_to_dict', 'dump_scenario_yaml',
    'dump_flow_yaml', 'load_yaml_file',
]

SEQUENCE_ID_PATTERN = re.compile(r'^[0-9a-zA-Z]{2}$')
HANDOVER_MODES = ('hard', 'soft')
VEHICLE_MODELS = ('thesis', 'fossen')


@dataclasses.dataclass(frozen=True)
class SequenceConfig:
    """Sequence identity and length.

    Attributes:
        id: Two characters of [0-9a-zA-Z] (thesis 4.4.1).
        duration_s: Longest sequence length in seconds.
        end_at_last_waypoint: End ``hold_s`` after the last waypoint is reached.
        hold_s: Seconds simulated after the last waypoint is reached.
        start_time_ns: Nanoseconds since the epoch of the first sample: every stamp the
            dataset is written with is sim time + this (base/timebase.py).
    """

    id: str
    duration_s: float
    end_at_last_waypoint: bool
    hold_s: float
    start_time_ns: int = DEFAULT_START_TIME_NS


@dataclasses.dataclass(frozen=True)
class RatesConfig:
    """Simulation and sensor rates in Hz (thesis table 3.1)."""

    sim_hz: int
    imu_hz: float
    camera_hz: float


@dataclasses.dataclass(frozen=True)
class ThesisVehicleConfig:
    """Physical parameters of the spherical vehicle model (thesis 2.3)."""

    preset: str
    mass_kg: float
    radius_m: float
    added_mass_kg: float
    fluid_density_kg_m3: float
    drag_coefficient: float
    drag_reference_speed_m_s: float
    dynamic_viscosity_pa_s: float


@dataclasses.dataclass(frozen=True)
class ControllerConfig:
    """LQR weights and the input dynamics of eq. (2.16).

    Attributes:
        preset: Name of the preset the values started from.
        Q: Diagonal of the 12x12 state weight, order s_x, ds_x, ..., theta_z, dtheta_z.
        R: Diagonal of the 6x6 input weight (u_x, u_y, u_z, tau_x, tau_y, tau_z).
        input_poles: Diagonal of V (1/s), all negative.
        v1_max: Symmetric limits on the internal input state v1.
    """

    preset: str
    Q: tuple[float, ...]
    R: tuple[float, ...]
    input_poles: tuple[float, ...]
    v1_max: tuple[float, ...]


@dataclasses.dataclass(frozen=True)
class Waypoint:
    """One pose reference [x, y, z, roll, pitch, yaw] (m, rad) and its e_threshold."""

    pose: tuple[float, ...]
    threshold: float


@dataclasses.dataclass(frozen=True)
class WaypointsConfig:
    """Waypoint list and handover scheme (thesis 2.5).

    The first pose is the vehicle's initial pose; the vehicle then heads for
    the second.
    """

    handover: str
    degree: int
    threshold: float
    distance_condition: bool
    poses: tuple[Waypoint, ...]


@dataclasses.dataclass(frozen=True)
class VehicleSpec:
    """One vehicle of the scenario: model, controller, waypoints and sensors.

    Attributes:
        id: One character of [0-9a-zA-Z] (thesis 4.4.2); its EuRoC folder is mav<id>.
    """

    id: str
    vehicle: ThesisVehicleConfig | FossenConfig
    controller: ControllerConfig | FossenControllerConfig
    waypoints: WaypointsConfig
    sensors: SensorsConfig
    reference: ReferenceConfig | None = None


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A fully resolved scenario."""

    sequence: SequenceConfig
    rates: RatesConfig
    environment: EnvironmentConfig
    vehicles: tuple[VehicleSpec, ...]
    seed: int
    scene: SceneConfig = SceneConfig(markers=())

    @property
    def vehicle(self) -> ThesisVehicleConfig | FossenConfig:
        """The first vehicle's model."""
        return self.vehicles[0].vehicle

    @property
    def controller(self) -> ControllerConfig | FossenControllerConfig:
        """The first vehicle's controller."""
        return self.vehicles[0].controller

    @property
    def waypoints(self) -> WaypointsConfig:
        """The first vehicle's waypoints."""
        return self.vehicles[0].waypoints


# hard bounds (docs/reliability.md): a week of sequence, a 100 kHz simulation; what a run of
# this size needs is weighed against the machine by pipeline/preflight.py
MAX_DURATION_S = 7 * 24 * 3600.0
MAX_SIM_HZ = 100_000


def _parse_sequence(sec: Section) -> SequenceConfig:
    seq_id = sec.raw('id', kind='identifier')
    if isinstance(seq_id, int) and not isinstance(seq_id, bool):
        raise sec.error(f'write the id as a quoted string (YAML read {seq_id!r} as a number)',
                        'id')
    if not isinstance(seq_id, str) or not SEQUENCE_ID_PATTERN.match(seq_id):
        raise sec.error(f'must be two characters of [0-9a-zA-Z], got {seq_id!r}', 'id')
    result = SequenceConfig(
        id=seq_id,
        duration_s=sec.number('duration_s', exclusive_minimum=0.0, maximum=MAX_DURATION_S),
        end_at_last_waypoint=sec.boolean('end_at_last_waypoint', True),
        hold_s=sec.number('hold_s', 2.0, minimum=0.0),
        start_time_ns=_start_time(sec),
    )
    sec.finish()
    return result


def _start_time(sec: Section) -> int:
    try:
        return start_time_ns(sec.raw('start_time', DEFAULT_START_TIME, kind='instant'))
    except ValueError as exc:
        raise sec.error(str(exc), 'start_time') from None


def _parse_rates(sec: Section) -> RatesConfig:
    sim_hz = sec.integer('sim_hz', 1000, minimum=1, maximum=MAX_SIM_HZ)
    imu_hz = sec.number('imu_hz', 200.0, exclusive_minimum=0.0)
    camera_hz = sec.number('camera_hz', 10.0, exclusive_minimum=0.0)
    for key, rate in (('imu_hz', imu_hz), ('camera_hz', camera_hz)):
        if not divides(rate, sim_hz):
            raise sec.error(f'sim_hz ({sim_hz}) must be an integer multiple of {key} ({rate:g})',
                            key)
    sec.finish()
    return RatesConfig(sim_hz=sim_hz, imu_hz=imu_hz, camera_hz=camera_hz)


def _preset(sec: Section, presets: dict[str, dict[str, Any]], default: str) -> tuple[str, dict]:
    name = sec.string('preset', default, choices=tuple(presets))
    return name, presets[name]


def _parse_vehicle(sec: Section) -> ThesisVehicleConfig | FossenConfig:
    if sec.string('model', 'thesis', choices=VEHICLE_MODELS) == 'fossen':
        return parse_fossen(sec)
    name, base = _preset(sec, VEHICLE_PRESETS, 'thesis')
    positive = ('mass_kg', 'radius_m', 'fluid_density_kg_m3', 'drag_coefficient',
                'drag_reference_speed_m_s', 'dynamic_viscosity_pa_s')
    values: dict[str, Any] = {}
    for key in positive:
        values[key] = sec.number(key, base[key], exclusive_minimum=0.0)
    values['added_mass_kg'] = sec.number('added_mass_kg', base['added_mass_kg'], minimum=0.0)
    sec.finish()
    return ThesisVehicleConfig(preset=name, **values)


def _parse_controller(sec: Section, model: str) -> ControllerConfig | FossenControllerConfig:
    if model == 'fossen':
        return parse_fossen_controller(sec)
    name, base = _preset(sec, CONTROLLER_PRESETS, 'thesis')
    q_diag = sec.vector('Q', 12, base['Q'], minimum=0.0)
    r_diag = sec.vector('R', 6, base['R'], exclusive_minimum=0.0)
    poles = sec.vector('input_poles', 6, base['input_poles'], exclusive_maximum=0.0)
    v1_max = sec.vector('v1_max', 6, base['v1_max'], exclusive_minimum=0.0)
    sec.finish()
    return ControllerConfig(preset=name, Q=q_diag, R=r_diag, input_poles=poles, v1_max=v1_max)


def _parse_waypoints(sec: Section, least: int = 2) -> WaypointsConfig:
    handover = sec.string('handover', 'soft', choices=HANDOVER_MODES)
    degree = sec.integer('degree', 4, minimum=1)
    threshold = sec.number('threshold', 0.3, minimum=0.0)
    distance_condition = sec.boolean('distance_condition', handover == 'soft')
    raw_poses = sec.raw('poses', kind='list')
    where = sec.field('poses')
    if not isinstance(raw_poses, list):
        raise sec.error(f'expected a list of waypoints, got {raw_poses!r}', 'poses')
    if len(raw_poses) < least:
        wanted = 'start pose and a goal' if least > 1 else 'the start pose'
        raise sec.error(f'needs at least {least} waypoint{"s" if least > 1 else ""} ({wanted}), '
                        f'got {len(raw_poses)}', 'poses')
    poses: list[Waypoint] = []
    for i, item in enumerate(raw_poses):
        item_where = f'{where}[{i}]'
        if isinstance(item, dict):
            sub = Section(item, item_where, sec.source)
            pose = sub.vector('pose', 6)
            item_threshold = sub.number('threshold', threshold, minimum=0.0)
            sub.finish()
        else:
            pose = sec.check_vector(item, item_where, 6)
            item_threshold = threshold
        if poses and pose == poses[-1].pose:
            raise ConfigError(
                f'{sec.source}: {item_where}: identical to poses[{i - 1}]; consecutive '
                'waypoints must differ (eq. 2.21 divides by their distance)')
        poses.append(Waypoint(pose=pose, threshold=item_threshold))
    sec.finish()
    return WaypointsConfig(handover=handover, degree=degree, threshold=threshold,
                           distance_condition=distance_condition, poses=tuple(poses))


_VEHICLE_KEYS = ('vehicle', 'controller', 'reference', 'waypoints', 'sensors')


def _parse_vehicle_spec(sec: Section, vehicle_id: str, rates: RatesConfig) -> VehicleSpec:
    vehicle = _parse_vehicle(sec.section('vehicle'))
    model = 'fossen' if isinstance(vehicle, FossenConfig) else 'thesis'
    reference = parse_reference(sec.section('reference'))
    return VehicleSpec(
        id=vehicle_id,
        vehicle=vehicle,
        controller=_parse_controller(sec.section('controller'), model),
        waypoints=_parse_waypoints(sec.section('waypoints'), 1 if reference else 2),
        sensors=parse_sensors(sec.section('sensors'), rates),
        reference=reference,
    )


def _parse_vehicles(root: Section, rates: RatesConfig) -> tuple[VehicleSpec, ...]:
    if not root.has('vehicles'):
        return (_parse_vehicle_spec(root, '0', rates),)
    for key in _VEHICLE_KEYS:
        if root.has(key):
            raise root.error('give vehicle settings inside vehicles: when vehicles: is used',
                             key)
    raw = root.raw('vehicles', kind='list')
    if not isinstance(raw, list) or not raw:
        raise root.error(f'expected a non-empty list of vehicles, got {raw!r}', 'vehicles')
    specs: list[VehicleSpec] = []
    for i, item in enumerate(raw):
        sec = Section(item, f'vehicles[{i}]', root.source)
        vid = sec.raw('id', str(i), kind='identifier')
        vid = str(vid) if isinstance(vid, int) and not isinstance(vid, bool) else vid
        if not isinstance(vid, str) or len(vid) != 1 or vid not in ALPHABET:
            raise sec.error(f'must be one character of [0-9a-zA-Z], got {vid!r}', 'id')
        if any(spec.id == vid for spec in specs):
            raise sec.error(f'duplicate vehicle id {vid!r}', 'id')
        specs.append(_parse_vehicle_spec(sec, vid, rates))
        sec.finish()
    return tuple(specs)


def parse_scenario(data: object, source: str = '<scenario>') -> Scenario:
    """Validate a loaded YAML document into a :class:`Scenario`.

    Args:
        data: The document (a mapping).
        source: Name used in error messages (usually the file path).

    Raises:
        ConfigError: On the first invalid, missing or unknown field.
    """
    root = Section(data, '', source)
    seed = root.integer('seed', 0, minimum=0, maximum=2 ** 63 - 1)
    sequence = _parse_sequence(root.section('sequence'))
    rates = _parse_rates(root.section('rates'))
    scenario = Scenario(
        sequence=sequence,
        rates=rates,
        environment=parse_environment(root.section('environment'), seed),
        vehicles=_parse_vehicles(root, rates),
        seed=seed,
        scene=parse_scene(root.section('scene')),
    )
    root.finish()
    env = scenario.environment
    for key, given in (('current_m_s', any(env.current_m_s)),
                       ('current_field', env.current_field is not None)):
        if given and not all(isinstance(v.vehicle, FossenConfig) for v in scenario.vehicles):
            raise ConfigError(f'{source}: environment.{key}: the thesis vehicle model has no '
                              'current; use vehicle: {model: fossen} (or no current)')
    steps = scenario.sequence.duration_s * scenario.rates.sim_hz
    if steps < 1.0 or not math.isfinite(steps):
        raise ConfigError(f'{source}: sequence.duration_s: shorter than one simulation step')
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario file."""
    return parse_scenario(load_yaml_file(path), str(path))


def load_resolved_scenario(path: str | Path) -> Scenario:
    """Load a dataset's ``scenario.resolved.yaml``: no ``sequence.start_time`` means 0.

    A dataset written before the time base has its stamps from 0 and no start time in
    its resolved scenario; a scenario file of the user's without one gets the default.
    """
    doc = load_yaml_file(path)
    if isinstance(doc, dict) and isinstance(doc.get('sequence'), dict) and \
            'start_time' not in doc['sequence']:
        doc = {**doc, 'sequence': {**doc['sequence'], 'start_time': 0}}
    return parse_scenario(doc, str(path))


def resolved_start_ns(path: str | Path) -> int:
    """``sequence.start_time`` of a dataset's resolved scenario (0: absent, or no file).

    A dataset written before the time base (or converted from a bag) has its stamps from 0,
    and no ``start_time``: 0 is its start.
    """
    path = Path(path)
    return load_resolved_scenario(path).sequence.start_time_ns if path.is_file() else 0


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def _vehicle_spec_to_dict(spec: VehicleSpec) -> dict[str, Any]:
    wps = spec.waypoints
    vehicle = fossen_to_dict(spec.vehicle) if isinstance(spec.vehicle, FossenConfig) \
        else dataclasses.asdict(spec.vehicle)
    reference = {} if spec.reference is None else \
        {'reference': reference_to_dict(spec.reference)}
    return {
        'id': spec.id,
        'vehicle': vehicle,
        'controller': {k: _plain(v) for k, v in dataclasses.asdict(spec.controller).items()},
        **reference,
        'waypoints': {
            'handover': wps.handover,
            'degree': wps.degree,
            'threshold': wps.threshold,
            'distance_condition': wps.distance_condition,
            'poses': [{'pose': list(w.pose), 'threshold': w.threshold} for w in wps.poses],
        },
        'sensors': sensors_to_dict(spec.sensors),
    }


def _sequence_to_dict(sequence: SequenceConfig) -> dict[str, Any]:
    doc = {k: _plain(v) for k, v in dataclasses.asdict(sequence).items()}
    doc['start_time'] = doc.pop('start_time_ns')         # integer ns: exact on re-reading
    return doc


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """Return the resolved scenario as plain YAML-ready data (``vehicles:`` form)."""
    return {
        'sequence': _sequence_to_dict(scenario.sequence),
        'rates': dataclasses.asdict(scenario.rates),
        'environment': environment_to_dict(scenario.environment),
        'vehicles': [_vehicle_spec_to_dict(spec) for spec in scenario.vehicles],
        'scene': scene_to_dict(scenario.scene),
        'seed': scenario.seed,
    }


class _FlowListDumper(yaml.SafeDumper):
    """Dumper writing lists of scalars inline, mappings in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(not isinstance(v, (list, dict)) for v in data)
    return dumper.represent_sequence('tag:yaml.org,2002:seq', data, flow_style=flow)


_FlowListDumper.add_representer(list, _represent_list)


def dump_flow_yaml(data: Any) -> str:
    """Serialise plain data as YAML with flow-style lists of scalars, keys in order."""
    return yaml.dump(data, Dumper=_FlowListDumper, sort_keys=False, default_flow_style=False)


def dump_scenario_yaml(scenario: Scenario) -> str:
    """Serialise the resolved scenario as YAML text (keys in schema order)."""
    return dump_flow_yaml(scenario_to_dict(scenario))

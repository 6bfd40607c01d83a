# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``dvl_simulator``: the DVLs and altimeters of the vehicle, cast against OUT/scene.

Per DVL ``/<dvl>`` (marine_acoustic_msgs/Dvl, every ping) and ``/<dvl>/twist``
(TwistWithCovarianceStamped, pings with a fix, for robot_localization), and the
``_clean`` pair; per altimeter ``/<alt>`` and ``/<alt>_clean`` (sensor_msgs/Range). The
same model (core.acoustic), noise sequence (seeded per vehicle and sensor), ray caster
(Embree on ``<out>/scene/scene.ply``, ROS parameter ``out``) and messages
(io.bag.acoustic) as ``simulate`` + ``bag``. marine_acoustic_msgs has no PyPI wheel:
``uw-dataset ros-msgs`` builds it (or apt install ros-jazzy-marine-acoustic-msgs).
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Union

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped
from marine_acoustic_msgs.msg import Dvl
from rclpy.publisher import Publisher
from sensor_msgs.msg import Range

from uw_dataset.config.nav_sensors import AltimeterConfig, DvlConfig
from uw_dataset.core.acoustic import altimeter_readings, dvl_fixes
from uw_dataset.core.fossen import current_field
from uw_dataset.core.noise import sensor_rng
from uw_dataset.core.sensors import BodyKinematics, SensorMotion, sensor_motion
from uw_dataset.errors import ConfigError
from uw_dataset.io.bag.acoustic import dvl_messages, range_msg
from uw_dataset.nodes._follower import StateFollower, common_rate_hz
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.navigation import (SceneMesh, altimeter_fields, altimeter_table,
                                            check_caster, dvl_fields, dvl_table, water_current)

__all__ = ['DvlSimulator', 'open_scene']

AcousticConfig = Union[DvlConfig, AltimeterConfig]


def open_scene(out: str, node: str) -> SceneMesh:
    """Return the scene mesh of the output folder (parameter ``out``), or say why not."""
    if not out:
        raise ConfigError('parameter out: the output folder whose scene/scene.ply the beams '
                          'are cast against is required')
    layout = DatasetLayout(Path(out))
    check_caster(f'{node}: {layout.scene_mesh}', Path(out))
    if not layout.scene_mesh.is_file():
        raise ConfigError(f'{layout.scene_mesh}: missing; build it first with "uw-dataset '
                          'scene SCENARIO -o OUT" (uw-dataset live does)')
    return SceneMesh(layout)


class _Stream:
    """One published stream: its config, noise generator (None: clean) and message maker."""

    def __init__(self, cfg: AcousticConfig, rng: np.random.Generator | None, compute: Callable,
                 table: Callable, publish: Callable[[int, np.ndarray], None]) -> None:
        self.cfg, self.rng = cfg, rng
        self.compute, self.table, self.publish = compute, table, publish


class DvlSimulator(StateFollower):
    """Publish every DVL (Dvl + twist) and altimeter (Range) stream of the vehicle."""

    PARAMETERS = ('vehicle_node', 'out')

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('dvl_simulator', overrides, **where)
        self.cast = open_scene(self.params.out, 'dvl_simulator').distances
        self.field = current_field(self.scenario.environment)
        self._streams: list[_Stream] = []
        for dvl in self.spec.sensors.dvls:
            self._add(dvl, dvl_fields, self._dvl_publisher, Dvl,
                      lambda c, m, rng: dvl_fixes(c, m, self.cast, water_current(self.field, m),
                                                  rng), dvl_table)
        for alt in self.spec.sensors.altimeters:
            self._add(alt, altimeter_fields, self._range_publisher, Range,
                      lambda c, m, rng: altimeter_readings(c, m, self.cast, rng),
                      altimeter_table)

    def _add(self, cfg: AcousticConfig, fields: Callable, publisher: Callable,
             msgtype: type[Dvl] | type[Range], compute: Callable, table: Callable) -> None:
        for suffix, rng in (('', sensor_rng(self.scenario.seed, self.spec.id, cfg.name)),
                            ('_clean', None)):
            topic = f'{cfg.name}{suffix}'
            doc = {key: value for key, value, _ in fields(cfg, rng is not None)}
            pub = self.create_publisher(msgtype, topic, self.sensor_qos)
            self._streams.append(_Stream(cfg, rng, compute, table,
                                         publisher(pub, topic, self.frame(cfg.name), doc)))

    def _dvl_publisher(self, pub: Publisher, topic: str, frame: str, doc: dict
                       ) -> Callable[[int, np.ndarray], None]:
        twist_pub = self.create_publisher(TwistWithCovarianceStamped, f'{topic}/twist',
                                          self.sensor_qos)

        def publish(stamp: int, row: np.ndarray) -> None:
            dvl, twist = dvl_messages(self.factory, stamp, row, frame, doc)
            pub.publish(dvl)
            if twist is not None:
                twist_pub.publish(twist)
        return publish

    def _range_publisher(self, pub: Publisher, topic: str, frame: str, doc: dict
                         ) -> Callable[[int, np.ndarray], None]:
        return lambda stamp, row: pub.publish(range_msg(self.factory, stamp, row, frame, doc))

    def rate_hz(self) -> float:
        """Return the rate that holds every DVL's and altimeter's samples."""
        sensors = self.spec.sensors
        return common_rate_hz(self.scenario.rates.sim_hz,
                              [s.rate_hz for s in list(sensors.dvls) + list(sensors.altimeters)])

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
        """Cast and publish the samples of every stream in this batch."""
        for stream in self._streams:
            taken, _ = self.samples_of(kin, stream.cfg.rate_hz)
            if not taken.stamps_ns.size:
                continue
            motion: SensorMotion = sensor_motion(taken, stream.cfg.mount)
            values = stream.compute(stream.cfg, motion, stream.rng)
            rows = np.column_stack([motion.stamps_ns.astype(float), stream.table(values)])
            for stamp, row in zip(self.out_stamps(motion.stamps_ns), rows):
                stream.publish(stamp, row)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``pressure_simulator``: sensor_msgs/FluidPressure (absolute Pa) of each pressure sensor."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from sensor_msgs.msg import FluidPressure

from uw_dataset.config.sensors import PressureConfig
from uw_dataset.core.noise import quantise, sensor_rng, white_noise
from uw_dataset.core.sensors import BodyKinematics, depth_pressure, sensor_motion
from uw_dataset.io.bag import messages as rm
from uw_dataset.nodes._common import SampleStream, row_messages
from uw_dataset.nodes._follower import StateFollower

__all__ = ['PressureSimulator']


class _Sensor(NamedTuple):
    """A pressure sensor's streams: the configured one and ``_clean``, each message kept."""

    cfg: PressureConfig
    rng: np.random.Generator
    pub: SampleStream
    msg: FluidPressure
    pub_clean: SampleStream
    clean_msg: FluidPressure


class PressureSimulator(StateFollower):
    """Publish /pressure (/pressure<k> for further sensors) and the _clean streams."""

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('pressure_simulator', overrides, **where)
        f = self.factory
        self._sensors: list[_Sensor] = []
        for k, cfg in enumerate(self.spec.sensors.pressures):
            topic = f'pressure{k if k else ""}'
            frame = self.frame(cfg.name)
            self._sensors.append(_Sensor(
                cfg, sensor_rng(self.scenario.seed, self.spec.id, cfg.name),
                SampleStream(self, FluidPressure, topic, self.sensor_qos),
                rm.fluid_pressure_msg(f, 0, frame, 0.0, cfg.noise_pa ** 2),
                SampleStream(self, FluidPressure, f'{topic}_clean', self.sensor_qos),
                rm.fluid_pressure_msg(f, 0, frame, 0.0, 0.0)))

    def rate_hz(self) -> float:
        """Return the first pressure sensor's rate (imu0's when there is none)."""
        sensors = self.spec.sensors
        return sensors.pressures[0].rate_hz if sensors.pressures else sensors.imus[0].rate_hz

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
        """Publish a batch of samples of every pressure sensor."""
        for cfg, rng, pub, msg, pub_clean, clean_msg in self._sensors:
            _, clean = depth_pressure(sensor_motion(kin, cfg.mount), self.scenario.environment)
            noisy = quantise(white_noise(clean, cfg.noise_pa, rng), cfg.resolution_pa)
            stamps = self.out_stamps(stamps_ns)      # (fluid_pressure, variance) as bytes
            for p, m, values in ((pub, msg, noisy), (pub_clean, clean_msg, clean)):
                p.publish(row_messages(stamps, m.header.frame_id, np.array([0.0, m.variance]),
                                       [(slice(0, 1), np.asarray(values).reshape(-1, 1))]))

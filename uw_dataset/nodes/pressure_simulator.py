# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``pressure_simulator``: sensor_msgs/FluidPressure (absolute Pa) of each pressure sensor."""
from __future__ import annotations

from uw_dataset.core.noise import quantise, sensor_rng, white_noise
from uw_dataset.core.sensors import depth_pressure, sensor_motion
from uw_dataset.io.bag import messages as rm
from uw_dataset.nodes._common import run_node, set_stamp
from uw_dataset.nodes._follower import StateFollower

__all__ = ['PressureSimulator', 'main']


class PressureSimulator(StateFollower):
    """Publish /pressure (/pressure<k> for further sensors) and the _clean streams."""

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('pressure_simulator', overrides, **where)
        f = self.factory
        self._sensors = []
        for k, cfg in enumerate(self.spec.sensors.pressures):
            topic = f'pressure{k if k else ""}'
            frame = self.frame(cfg.name)
            self._sensors.append((
                cfg, sensor_rng(self.scenario.seed, self.spec.id, cfg.name),
                self.create_publisher(f.cls('sensor_msgs/msg/FluidPressure'), topic,
                                      self.sensor_qos),
                rm.fluid_pressure_msg(f, 0, frame, 0.0, cfg.noise_pa ** 2),
                self.create_publisher(f.cls('sensor_msgs/msg/FluidPressure'), f'{topic}_clean',
                                      self.sensor_qos),
                rm.fluid_pressure_msg(f, 0, frame, 0.0, 0.0)))

    def rate_hz(self) -> float:
        """Return the first pressure sensor's rate (imu0's when there is none)."""
        sensors = self.spec.sensors
        return sensors.pressures[0].rate_hz if sensors.pressures else sensors.imus[0].rate_hz

    def on_states(self, stamps_ns, kin) -> None:
        """Publish a batch of samples of every pressure sensor."""
        for cfg, rng, pub, msg, pub_clean, clean_msg in self._sensors:
            _, clean = depth_pressure(sensor_motion(kin, cfg.mount), self.scenario.environment)
            noisy = quantise(white_noise(clean, cfg.noise_pa, rng), cfg.resolution_pa)
            for k, stamp in enumerate(self.out_stamps(stamps_ns)):
                set_stamp(msg.header, stamp)
                msg.fluid_pressure = float(noisy[k])
                pub.publish(msg)
                set_stamp(clean_msg.header, stamp)
                clean_msg.fluid_pressure = float(clean[k])
                pub_clean.publish(clean_msg)


def main() -> None:
    """Entry point."""
    run_node(PressureSimulator)


if __name__ == '__main__':
    main()

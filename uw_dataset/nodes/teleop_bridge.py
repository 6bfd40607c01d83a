# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``teleop_bridge``: pilot the simulated vehicle with /cmd_vel and record the run.

For a scenario with ``reference: {kind: velocity}``. Subscribes ``cmd_vel`` (relative:
``/cmd_vel`` for one vehicle, ``/mav<id>/cmd_vel`` for each of several)
(geometry_msgs/msg/Twist, as teleop_twist_keyboard and teleop_twist_joy publish it:
linear x, y, z = surge, sway, heave in m/s, angular x, y, z = roll, pitch, yaw rate
in rad/s, body frame) and forwards each command to the running ``vehicle_simulator``.
The vehicle applies a setpoint from its next sim step and announces it with that
step's stamp; the bridge writes those announcements to ``OUT/pilot.csv`` (one line
each, flushed) and, when the vehicle has gone, ``OUT/pilot.yaml``: the scenario with
``reference.file`` set to the pilot, which ``uw-dataset simulate`` replays bit for bit.
"""
from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path
from typing import IO

import numpy as np
from geometry_msgs.msg import Twist, TwistStamped

from uw_dataset.config.reference import ReferenceConfig
from uw_dataset.config.scenario import dump_scenario_yaml
from uw_dataset.core.pilot import PILOT_HEADER, format_pilot_row
from uw_dataset.errors import UwDatasetError
from uw_dataset.io.output import atomic_write_text
from uw_dataset.nodes._common import PILOT_TOPIC, RECORD_QOS, SETPOINT_TOPIC, UwNode, stamp_ns_of
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['TeleopBridge']


class TeleopBridge(UwNode):
    """Forward ``cmd_vel`` to the vehicle; record the applied setpoints as pilot.csv."""

    PARAMETERS = ('vehicle_node', 'out')

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('teleop_bridge', overrides, **where)
        if self.spec.reference is None:
            raise UwDatasetError('teleop_bridge: the scenario follows waypoints; give the '
                                 'vehicle reference: {kind: velocity} to pilot it')
        if not self.params.out:
            raise UwDatasetError('parameter out: the folder for pilot.csv is required')
        self.layout = DatasetLayout(Path(self.params.out))
        self.path = self.layout.pilot(self.spec.id, self.params.vehicle)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._stream: IO[str] | None = open(self.path, 'w', encoding='utf-8')
        self._stream.write(PILOT_HEADER + '\n')
        self._stream.flush()
        self.rows = 0
        vehicle = self.params.vehicle_node
        self.forward = self.create_publisher(Twist, f'{vehicle}/{SETPOINT_TOPIC}', RECORD_QOS)
        cmd_vel = self.create_subscription(Twist, 'cmd_vel', self.forward.publish, 10)
        self.create_subscription(TwistStamped, f'{vehicle}/{PILOT_TOPIC}', self._record,
                                 RECORD_QOS)
        self.get_logger().info(f'piloting vehicle {self.spec.id} from {cmd_vel.topic_name}; '
                               f'recording {self.path}')
        self.exit_when_vehicle_gone()

    def _record(self, msg: TwistStamped) -> None:
        if self._stream is None:
            return
        t = msg.twist
        setpoint = np.array([t.linear.x, t.linear.y, t.linear.z,
                             t.angular.x, t.angular.y, t.angular.z])
        self._stream.write(format_pilot_row(stamp_ns_of(msg.header.stamp), setpoint) + '\n')
        self._stream.flush()
        self.rows += 1

    def close(self, failed: BaseException | None = None) -> None:
        """Close pilot.csv and write the replay scenario pilot.yaml beside it.

        Its rows are flushed as they come: after a failure (``failed``) the file
        holds every setpoint applied until then, and replays that far.
        """
        if self._stream is None:
            return
        self._stream.close()
        self._stream = None
        scenario = self.scenario
        vehicles = list(scenario.vehicles)
        reference = ReferenceConfig(kind='velocity', file=str(self.path.resolve()),
                                    sha256=hashlib.sha256(self.path.read_bytes()).hexdigest())
        vehicles[self.params.vehicle] = dataclasses.replace(
            vehicles[self.params.vehicle], reference=reference)
        replay = self.layout.pilot_scenario(self.spec.id, self.params.vehicle)
        atomic_write_text(replay, dump_scenario_yaml(
            dataclasses.replace(scenario, vehicles=tuple(vehicles))))
        self.get_logger().info(f'recorded {self.rows} setpoints; replay offline with: '
                               f'uw-dataset simulate {replay} -o OUT')

    def on_vehicle_gone(self) -> None:
        """Finish the files, then end the spin."""
        self.close()
        super().on_vehicle_gone()

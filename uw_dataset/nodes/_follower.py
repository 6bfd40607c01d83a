# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Base of the sensor nodes: follow the vehicle state (batched), acknowledge for lockstep.

They acknowledge every quarter lockstep window and the final step, and exit
when the vehicle simulator has left.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from rclpy.serialization import deserialize_message
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory

from uw_dataset.base.timebase import common_decimation, decimation
from uw_dataset.core.live import Decimator
from uw_dataset.base.rotations import quaternion_wxyz_matrix_rows
from uw_dataset.core.sensors import BodyKinematics
from uw_dataset.io.bag.cdr_state import decode_state
from uw_dataset.nodes._common import (ACK_TOPIC, STATE_TOPIC, LockstepChannel, UwNode,
                                      stamp_ns_of, start_lockstep)

__all__ = ['StateFollower', 'common_rate_hz', 'read_state']


def read_state(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """(stamps in ns, (N, 19) rows of io.bag.cdr_state.STATE_COLUMNS) of a raw state message.

    numpy reads the CDR bytes (rclpy's nine Python objects per point cost more than
    the rest of a sensor node's work); any other layout is deserialised by rclpy.
    """
    decoded = decode_state(data)
    if decoded is not None:
        return decoded
    msg = deserialize_message(data, MultiDOFJointTrajectory)
    first = stamp_ns_of(msg.header.stamp)
    stamps = np.array([first + stamp_ns_of(p.time_from_start) for p in msg.points],
                      dtype=np.int64)
    rows = np.array([[t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z,
                      t.translation.x, t.translation.y, t.translation.z,
                      v.linear.x, v.linear.y, v.linear.z, v.angular.x, v.angular.y, v.angular.z,
                      a.linear.x, a.linear.y, a.linear.z, a.angular.x, a.angular.y, a.angular.z]
                     for t, v, a in ((p.transforms[0], p.velocities[0], p.accelerations[0])
                                     for p in msg.points)]).reshape(-1, 19)
    return stamps, rows


def common_rate_hz(sim_hz: int, rates_hz: list[float]) -> float:
    """Return the rate whose samples include those of every rate given (gcd of the decimations)."""
    return sim_hz / common_decimation(sim_hz, rates_hz)


class StateFollower(UwNode):
    """Follow the vehicle state on ``<vehicle_node>/state``; call :meth:`on_states`.

    Subclasses implement ``rate_hz()`` (called once the scenario is loaded) and
    ``on_states(stamps_ns, kinematics)`` for the samples their rate takes, a
    batch at a time (a BodyKinematics of N >= 1 samples, in stamp order).
    """

    PARAMETERS: tuple[str, ...] = ('vehicle_node',)

    def __init__(self, name: str, overrides: dict | None = None, **where) -> None:
        super().__init__(name, overrides, **where)
        self.decimator = Decimator(self.scenario.rates.sim_hz, self.rate_hz())
        self._handled = -1          # last ground-truth step whose samples are published
        vehicle = self.params.vehicle_node
        self.lockstep = LockstepChannel(self, vehicle, self.handled_until,
                                        ready=self._subscribers_matched)
        start_lockstep(self, [self.lockstep])
        self.create_subscription(MultiDOFJointTrajectory, f'{vehicle}/{STATE_TOPIC}',
                                 self._on_state, self.sensor_qos, raw=True)

    def _subscribers_matched(self) -> bool:
        """Whether each of this node's publishers is matched with every subscription seen.

        The recorder announces itself once its subscriptions have found their
        publishers; this is the other side (a sample published before the writer knows
        the reader is lost to it), so the vehicle's settling wait can be short.
        """
        for pub in self.publishers:
            if pub.topic_name.endswith(('/rosout', '/parameter_events', f'/{ACK_TOPIC}')):
                continue
            if pub.get_subscription_count() < len(
                    self.get_subscriptions_info_by_topic(pub.topic_name)):
                return False
        return True

    def on_end(self, vehicle: str, msg: Header) -> None:
        """Acknowledge the vehicle's final step once handled."""
        self.lockstep.end(msg)

    def _on_state(self, data: bytes) -> None:
        stamps, rows = read_state(data)
        if not stamps.size:
            return
        steps = [self.decimator.step_of(int(s)) for s in stamps]
        take = np.array([step % self.decimator.step == 0 for step in steps], dtype=bool)
        if take.any():
            self.on_states(stamps[take], self._kinematics(stamps[take], rows[take]))
        self._handled = max(self._handled, max(steps))
        self.lockstep.progress()

    def handled_until(self) -> int:
        """Return the last ground-truth step whose samples are published."""
        return self._handled

    @staticmethod
    def _kinematics(stamps: np.ndarray, rows: np.ndarray) -> BodyKinematics:
        r = quaternion_wxyz_matrix_rows(rows[:, 0:4])
        return BodyKinematics(stamps_ns=stamps, rotation=r, position_m=rows[:, 4:7],
                              velocity_m_s=np.einsum('nij,nj->ni', r, rows[:, 7:10]),
                              accel_m_s2=np.einsum('nij,nj->ni', r, rows[:, 13:16]),
                              omega_b=rows[:, 10:13], domega_b=rows[:, 16:19])

    def samples_of(self, kin: BodyKinematics, rate_hz: float
                   ) -> tuple[BodyKinematics, np.ndarray]:
        """Return the samples of a batch a ``rate_hz`` sensor takes, and their sample indices."""
        step = decimation(self.scenario.rates.sim_hz, rate_hz)
        steps = np.array([self.decimator.step_of(int(s)) for s in kin.stamps_ns], dtype=np.int64)
        keep = steps % step == 0
        return (BodyKinematics(**{f.name: getattr(kin, f.name)[keep]
                                  for f in dataclasses.fields(kin)}), steps[keep] // step)

    def rate_hz(self) -> float:
        """Sample rate of this node's sensor (a divisor of sim_hz)."""
        raise NotImplementedError

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
        """Handle a batch of samples of this node's rate."""
        raise NotImplementedError

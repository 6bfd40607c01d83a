# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Base of the sensor nodes: follow the vehicle state, acknowledge for lockstep.

They acknowledge every quarter lockstep window and the final step, and exit
when the vehicle simulator has left.
"""
from __future__ import annotations

import numpy as np

from uw_dataset.core.live import Decimator
from uw_dataset.core.rotations import quaternion_wxyz_matrix
from uw_dataset.core.sensors import BodyKinematics
from uw_dataset.nodes._common import LockstepPeer, SENSOR_QOS, UwNode, stamp_ns_of

__all__ = ['StateFollower']


_BATCH = 32             # samples computed together (numpy per call costs more than per row)
_FLUSH_S = 0.004        # ... or after this long, so a paced run is not held back


class StateFollower(LockstepPeer, UwNode):
    """Pair /ground_truth/odom and /ground_truth/accel by stamp; call :meth:`on_states`.

    Subclasses implement ``rate_hz()`` (called once the scenario is loaded) and
    ``on_states(stamps_ns, kinematics)`` for the samples their rate takes, in
    batches (a BodyKinematics of N samples, N >= 1, in stamp order).
    """

    def __init__(self, name: str, overrides: dict | None = None) -> None:
        super().__init__(name, overrides)
        f = self.factory
        self.decimator = Decimator(self.scenario.rates.sim_hz, self.rate_hz())
        self._odom: dict[int, object] = {}
        self._accel: dict[int, object] = {}
        self._pending: list[tuple[int, int, object, object]] = []
        self._matched = -1          # last ground-truth step received in full
        self._handled = -1          # last ground-truth step whose samples are published
        self.init_lockstep()
        self.exit_when_vehicle_gone()
        self.create_timer(_FLUSH_S, self._flush)
        self.create_subscription(f.cls('nav_msgs/msg/Odometry'),
                                 f'{self.prefix}/ground_truth/odom', self._on_odom, SENSOR_QOS)
        self.create_subscription(f.cls('geometry_msgs/msg/AccelStamped'),
                                 f'{self.prefix}/ground_truth/accel', self._on_accel,
                                 SENSOR_QOS)

    def _on_odom(self, msg) -> None:
        stamp = stamp_ns_of(msg.header.stamp)
        self._odom[stamp] = msg
        self._match(stamp)

    def _on_accel(self, msg) -> None:
        stamp = stamp_ns_of(msg.header.stamp)
        self._accel[stamp] = msg
        self._match(stamp)

    def _match(self, stamp: int) -> None:
        if stamp not in self._odom or stamp not in self._accel:
            return
        odom = self._odom.pop(stamp)
        accel = self._accel.pop(stamp)
        step = self.decimator.step_of(stamp)
        self._matched = max(self._matched, step)
        if self.decimator.takes(stamp):
            self._pending.append((step, stamp, odom, accel))
        final = self.final_step is not None and self._matched >= self.final_step
        if len(self._pending) >= _BATCH or final:
            self._flush()
        elif not self._pending:
            self._handled = self._matched
            self.progress()

    def _flush(self) -> None:
        if self._pending:
            batch = sorted(self._pending, key=lambda item: item[0])
            self._pending = []
            stamps = np.array([b[1] for b in batch], dtype=np.int64)
            self.on_states(stamps, self._kinematics(stamps, [b[2] for b in batch],
                                                    [b[3] for b in batch]))
        if self._matched > self._handled:
            self._handled = self._matched
            self.progress()

    def handled_until(self) -> int:
        """Return the last ground-truth step whose samples are published."""
        return self._handled

    @staticmethod
    def _kinematics(stamps: np.ndarray, odoms: list, accels: list) -> BodyKinematics:
        pose = np.array([[o.pose.pose.orientation.w, o.pose.pose.orientation.x,
                          o.pose.pose.orientation.y, o.pose.pose.orientation.z,
                          o.pose.pose.position.x, o.pose.pose.position.y,
                          o.pose.pose.position.z, o.twist.twist.linear.x,
                          o.twist.twist.linear.y, o.twist.twist.linear.z,
                          o.twist.twist.angular.x, o.twist.twist.angular.y,
                          o.twist.twist.angular.z] for o in odoms])
        acc = np.array([[a.accel.linear.x, a.accel.linear.y, a.accel.linear.z,
                         a.accel.angular.x, a.accel.angular.y, a.accel.angular.z]
                        for a in accels])
        r = np.array([quaternion_wxyz_matrix(q) for q in pose[:, 0:4]])
        return BodyKinematics(stamps_ns=stamps, rotation=r, position_m=pose[:, 4:7],
                              velocity_m_s=np.einsum('nij,nj->ni', r, pose[:, 7:10]),
                              accel_m_s2=np.einsum('nij,nj->ni', r, acc[:, 0:3]),
                              omega_b=pose[:, 10:13], domega_b=acc[:, 3:6])

    def rate_hz(self) -> float:
        """Sample rate of this node's sensor (a divisor of sim_hz)."""
        raise NotImplementedError

    def on_states(self, stamps_ns: np.ndarray, kin: BodyKinematics) -> None:
        """Handle a batch of samples of this node's rate."""
        raise NotImplementedError

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Base of the sensor nodes: follow the vehicle state, acknowledge for lockstep."""
from __future__ import annotations

import numpy as np

from uw_dataset.core.live import Decimator
from uw_dataset.core.rotations import quaternion_wxyz_matrix
from uw_dataset.core.sensors import BodyKinematics
from uw_dataset.nodes._common import LockstepPeer, SENSOR_QOS, UwNode, stamp_ns_of

__all__ = ['StateFollower']

_ACK_EVERY = 10


class StateFollower(LockstepPeer, UwNode):
    """Pair /ground_truth/odom and /ground_truth/accel by stamp; call :meth:`on_state`.

    Subclasses implement ``rate_hz()`` (called once the scenario is loaded) and
    ``on_state(stamp_ns, kinematics)`` for the samples their rate takes (a
    one-sample BodyKinematics).
    """

    def __init__(self, name: str, overrides: dict | None = None) -> None:
        super().__init__(name, overrides)
        f = self.factory
        self.decimator = Decimator(self.scenario.rates.sim_hz, self.rate_hz())
        self._odom: dict[int, object] = {}
        self._accel: dict[int, object] = {}
        self.init_lockstep()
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
        self.data_started()
        odom = self._odom.pop(stamp)
        accel = self._accel.pop(stamp)
        step = self.decimator.step_of(stamp)
        if self.decimator.takes(stamp):
            self.on_state(stamp, self._kinematics(stamp, odom, accel))
        if self.decimator.takes(stamp) or step % _ACK_EVERY == 0:
            self.ack(stamp)

    @staticmethod
    def _kinematics(stamp: int, odom, accel) -> BodyKinematics:
        q = odom.pose.pose.orientation
        r = quaternion_wxyz_matrix(np.array([q.w, q.x, q.y, q.z]))
        p = odom.pose.pose.position
        v = odom.twist.twist.linear
        w = odom.twist.twist.angular
        a = accel.accel.linear
        dw = accel.accel.angular
        return BodyKinematics(stamps_ns=np.array([stamp], dtype=np.int64), rotation=r[None],
                              position_m=np.array([[p.x, p.y, p.z]]),
                              velocity_m_s=(r @ [v.x, v.y, v.z])[None],
                              accel_m_s2=(r @ [a.x, a.y, a.z])[None],
                              omega_b=np.array([[w.x, w.y, w.z]]),
                              domega_b=np.array([[dw.x, dw.y, dw.z]]))

    def rate_hz(self) -> float:
        """Sample rate of this node's sensor (a divisor of sim_hz)."""
        raise NotImplementedError

    def on_state(self, stamp_ns: int, kin: BodyKinematics) -> None:
        """Handle one sample of this node's rate."""
        raise NotImplementedError

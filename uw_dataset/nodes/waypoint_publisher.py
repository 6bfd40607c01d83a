# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``waypoint_publisher``: the scenario's waypoints as nav_msgs/Path on ``waypoints`` (latched).

Orientations are quaternions of the Euler waypoints; the vehicle simulator reads
the total (unwrapped) angles from the same scenario file, which a Path cannot carry.
"""
from __future__ import annotations

import numpy as np
from nav_msgs.msg import Path

from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.io.bag import messages as rm
from uw_dataset.nodes._common import LATCHED_QOS, UwNode

__all__ = ['WaypointPublisher']


class WaypointPublisher(UwNode):
    """Publish ``waypoints`` once, transient_local."""

    PARAMETERS = ('vehicle_node',)

    def __init__(self, overrides: dict | None = None, **where) -> None:
        super().__init__('waypoint_publisher', overrides, **where)
        f = self.factory
        self.publisher = self.create_publisher(Path, 'waypoints', LATCHED_QOS)
        poses = [rm.pose_stamped_msg(f, 0, 'world', euler_xyz_matrix(np.array(w.pose[3:])),
                                     np.array(w.pose[:3]))
                 for w in self.spec.waypoints.poses]
        self.publisher.publish(f.make('nav_msgs/msg/Path', header=rm.header(f, 0, 'world'),
                                      poses=poses))
        self.get_logger().info(f'published {len(poses)} waypoints')
        self.exit_when_vehicle_gone()

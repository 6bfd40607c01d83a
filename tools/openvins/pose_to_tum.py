#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Record OpenVINS's /ov_msckf/poseimu as a TUM trajectory (ROS 1, rospy).

    pose_to_tum.py OUT.tum [TOPIC]

The pose is the IMU's in OpenVINS's global frame (Hamilton quaternion, as published),
one line per message: ``t x y z qx qy qz qw`` (seconds, metres).
"""
import sys

import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped


def main() -> None:
    """Subscribe until shut down, flushing every pose."""
    out = open(sys.argv[1], 'w')
    topic = sys.argv[2] if len(sys.argv) > 2 else '/ov_msckf/poseimu'

    def on_pose(msg: PoseWithCovarianceStamped) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        out.write(f'{msg.header.stamp.to_sec():.9f} {p.x!r} {p.y!r} {p.z!r} '
                  f'{q.x!r} {q.y!r} {q.z!r} {q.w!r}\n')
        out.flush()

    rospy.init_node('uw_pose_to_tum', disable_signals=False)
    rospy.Subscriber(topic, PoseWithCovarianceStamped, on_pose, queue_size=100000)
    rospy.spin()


if __name__ == '__main__':
    main()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""rclpy nodes: thin adapters over the core. The only package that imports rclpy."""

__all__ = ['MESSAGE_PACKAGES']

# ROS 2 message packages every node needs (tf2_msgs is optional: no PyPI wheel)
MESSAGE_PACKAGES = ('builtin_interfaces', 'std_msgs', 'geometry_msgs', 'sensor_msgs',
                    'nav_msgs', 'rosgraph_msgs', 'rcl_interfaces', 'trajectory_msgs')

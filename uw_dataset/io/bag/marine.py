# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Message types of the ROS 2 marine community that rosbags' Jazzy store does not hold.

``marine_acoustic_msgs/msg/Dvl`` (apl-ocean-engineering/marine_msgs, BSD-3-Clause, after
WHOI's ds_sensor_msgs): the field definitions as its Dvl.msg declares them, registered
in the type store from this text (rosbags ``get_types_from_msg``), so bags carry the
definition (MCAP schema, ros2msg) and any reader decodes them without the package.
Frame convention of the message: z along the direction the DVL points, x forward.
"""
from __future__ import annotations

from typing import Any

__all__ = ['DVL_MSG', 'PING_INFO_MSG', 'SONAR_IMAGE_DATA_MSG', 'PROJECTED_SONAR_IMAGE_MSG',
           'MARINE_MESSAGES', 'register_marine_types', 'ACOUSTIC_FROM_SONAR']

DVL_MSG = """\
uint8 DVL_MODE_BOTTOM=1
uint8 DVL_MODE_WATER=2
uint8 DVL_TYPE_PISTON=0
uint8 DVL_TYPE_PHASED_ARRAY=1
std_msgs/Header header
uint8 velocity_mode
uint8 dvl_type
geometry_msgs/Vector3 velocity
float64[9] velocity_covar
float64 altitude
float64 course_gnd
float64 speed_gnd
uint8 num_good_beams
float32 sound_speed
bool beam_ranges_valid
bool beam_velocities_valid
geometry_msgs/Vector3[4] beam_unit_vec
float64[4] range
float32[4] range_covar
float32[4] beam_quality
float32[4] beam_velocity
float32[4] beam_velocity_covar
"""


# ProjectedSonarImage and the two types it holds (same package). Its frame: z forward in
# the plane of the fan, x up (so y to the right); beam_directions are unit vectors in it,
# ranges the centre of each bin, image.data row-major, ranges x beams.
PING_INFO_MSG = """\
float32 frequency
float32 sound_speed
float32[] tx_beamwidths
float32[] rx_beamwidths
"""
SONAR_IMAGE_DATA_MSG = """\
bool is_bigendian
uint32 DTYPE_UINT8=0
uint32 DTYPE_INT8=1
uint32 DTYPE_UINT16=2
uint32 DTYPE_INT16=3
uint32 DTYPE_UINT32=4
uint32 DTYPE_INT32=5
uint32 DTYPE_UINT64=6
uint32 DTYPE_INT64=7
uint32 DTYPE_FLOAT32=8
uint32 DTYPE_FLOAT64=9
uint32 dtype
uint32 beam_count
uint8[] data
"""
PROJECTED_SONAR_IMAGE_MSG = """\
std_msgs/Header header
marine_acoustic_msgs/PingInfo ping_info
geometry_msgs/Vector3[] beam_directions
float32[] ranges
marine_acoustic_msgs/SonarImageData image
"""
# The message's frame (x up, y right, z forward) in our sonar frame (x forward, y left, z up):
# columns are its axes.
ACOUSTIC_FROM_SONAR = ((0.0, 0.0, 1.0), (0.0, -1.0, 0.0), (1.0, 0.0, 0.0))
# message name -> definition, in dependency order (pipeline/ros_msgs.py builds the package)
MARINE_MESSAGES = {'Dvl': DVL_MSG, 'PingInfo': PING_INFO_MSG,
                   'SonarImageData': SONAR_IMAGE_DATA_MSG,
                   'ProjectedSonarImage': PROJECTED_SONAR_IMAGE_MSG}


def register_marine_types(typestore: Any) -> None:
    """Add the marine_acoustic_msgs types we write to a rosbags type store (once)."""
    from rosbags.typesys import get_types_from_msg
    if 'marine_acoustic_msgs/msg/Dvl' in typestore.types:
        return
    types = {}
    for name, text in MARINE_MESSAGES.items():
        types.update(get_types_from_msg(text, f'marine_acoustic_msgs/msg/{name}'))
    typestore.register(types)

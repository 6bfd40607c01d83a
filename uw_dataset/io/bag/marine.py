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

__all__ = ['DVL_MSG', 'register_marine_types']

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


def register_marine_types(typestore: Any) -> None:
    """Add marine_acoustic_msgs/msg/Dvl to a rosbags type store (once)."""
    from rosbags.typesys import get_types_from_msg
    if 'marine_acoustic_msgs/msg/Dvl' not in typestore.types:
        typestore.register(get_types_from_msg(DVL_MSG, 'marine_acoustic_msgs/msg/Dvl'))

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Start the uw_dataset node suite from one scenario file.

ros2 launch uw_dataset simulate.launch.py scenario:=/path/scenario.yaml out:=/tmp/run
    [real_time_factor:=1.0] [render_folder:=/path/render]

real_time_factor 0 runs as fast as possible; the vehicle then waits for the
sensor nodes (lockstep), so nothing is dropped. At the end of the sequence every
node acknowledges the final step, the recorder closes the bag, writes the EuRoC
folder and exits on its own once the vehicle has left; the launch shuts down when
the recorder exits (so it is never signalled mid-export; sigterm_timeout covers a
long export should the launch be stopped by hand).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    """Declare the arguments and the six nodes."""
    share = get_package_share_directory('uw_dataset')
    # typed explicitly: launch would otherwise YAML-parse the strings ('' -> null, '0' -> int)
    scenario = ParameterValue(LaunchConfiguration('scenario'), value_type=str)
    params = {'scenario': scenario,
              'real_time_factor': ParameterValue(LaunchConfiguration('real_time_factor'),
                                                 value_type=float)}
    peers = 'imu_simulator,pressure_simulator,camera_publisher,recorder'
    vehicle = Node(package='uw_dataset', executable='vehicle_simulator', output='screen',
                   parameters=[{**params, 'lockstep_peers': peers}])
    nodes = [
        Node(package='uw_dataset', executable='waypoint_publisher', output='screen',
             parameters=[{'scenario': scenario}]),
        Node(package='uw_dataset', executable='imu_simulator', output='screen',
             parameters=[{'scenario': scenario}]),
        Node(package='uw_dataset', executable='pressure_simulator', output='screen',
             parameters=[{'scenario': scenario}]),
        Node(package='uw_dataset', executable='camera_publisher', output='screen',
             parameters=[{'scenario': scenario}]),
    ]
    recorder = Node(package='uw_dataset', executable='recorder', output='screen',
                    sigterm_timeout='120',
                    parameters=[{'scenario': scenario,
                                 'out': ParameterValue(LaunchConfiguration('out'),
                                                       value_type=str),
                                 'render_folder': ParameterValue(
                                     LaunchConfiguration('render_folder'), value_type=str)}])
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value=os.path.join(share, 'config',
                                                                     'demo.yaml')),
        DeclareLaunchArgument('out', default_value='/tmp/uw_dataset_run'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0'),
        DeclareLaunchArgument('render_folder', default_value=''),
        recorder,
        *nodes,
        vehicle,
        RegisterEventHandler(OnProcessExit(target_action=recorder,
                                           on_exit=[EmitEvent(event=Shutdown())])),
    ])

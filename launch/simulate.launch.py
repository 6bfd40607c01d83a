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
long export should the launch be stopped by hand). A vehicle with a DVL, altimeter or
sonar also gets dvl_simulator / sonar_simulator, which cast against
<out>/scene/scene.ply: build it first (uw-dataset scene SCENARIO -o OUT).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, EmitEvent, OpaqueFunction,
                            RegisterEventHandler)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def _suite(context):
    """Return the nodes the scenario needs (core.live.suite_nodes), the recorder first."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.core.live import suite_nodes
    names, peers = suite_nodes(load_scenario(LaunchConfiguration('scenario').perform(context)))
    # typed explicitly: launch would otherwise YAML-parse the strings ('' -> null, '0' -> int)
    scenario = ParameterValue(LaunchConfiguration('scenario'), value_type=str)
    out = ParameterValue(LaunchConfiguration('out'), value_type=str)
    special = {
        'vehicle_simulator': {'lockstep_peers': ','.join(peers),
                              'real_time_factor': ParameterValue(
                                  LaunchConfiguration('real_time_factor'), value_type=float)},
        'recorder': {'out': out, 'render_folder': ParameterValue(
            LaunchConfiguration('render_folder'), value_type=str)},
        'teleop_bridge': {'out': out},
        'dvl_simulator': {'out': out},        # they cast against <out>/scene/scene.ply
        'sonar_simulator': {'out': out},
    }
    actions = []
    for name in names:
        extra = {'sigterm_timeout': '120'} if name == 'recorder' else {}
        node = Node(package='uw_dataset', executable=name, output='screen',
                    parameters=[{'scenario': scenario, **special.get(name, {})}], **extra)
        actions.append(node)
        if name == 'recorder':
            actions.append(RegisterEventHandler(OnProcessExit(
                target_action=node, on_exit=[EmitEvent(event=Shutdown())])))
    return actions


def generate_launch_description():
    """Declare the arguments and the nodes of the scenario."""
    share = get_package_share_directory('uw_dataset')
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value=os.path.join(share, 'config',
                                                                     'demo.yaml')),
        DeclareLaunchArgument('out', default_value='/tmp/uw_dataset_run'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0'),
        DeclareLaunchArgument('render_folder', default_value=''),
        OpaqueFunction(function=_suite),
    ])

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Start the uw_dataset node suite from one scenario file.

ros2 launch uw_dataset simulate.launch.py scenario:=/path/scenario.yaml out:=/tmp/run
    [real_time_factor:=1.0] [render_folder:=/path/render] [ground_truth_tf:=base_link_gt]

real_time_factor 0 runs as fast as possible; the vehicle then waits for the
sensor nodes (lockstep), so nothing is dropped. At the end of the sequence every
node acknowledges the final step, the recorder closes the bag, writes the EuRoC
folder and exits on its own once the vehicle has left; the launch shuts down when
the recorder exits (so it is never signalled mid-export; sigterm_timeout covers a
long export should the launch be stopped by hand) or when any other node exits
non-zero (the shutdown's reason names it). A vehicle with a DVL, altimeter or
sonar also gets dvl_simulator / sonar_simulator, which cast against
<out>/scene/scene.ply: build it first (uw-dataset scene SCENARIO -o OUT).
"""
import functools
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
    gt_tf = ParameterValue(LaunchConfiguration('ground_truth_tf'), value_type=str)
    special = {
        'vehicle_simulator': {'lockstep_peers': ','.join(peers),
                              'real_time_factor': ParameterValue(
                                  LaunchConfiguration('real_time_factor'), value_type=float),
                              'ground_truth_tf': gt_tf},
        'recorder': {'out': out, 'render_folder': ParameterValue(
            LaunchConfiguration('render_folder'), value_type=str), 'ground_truth_tf': gt_tf},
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
        # the recorder's exit ends the run; any other node's failure ends it too, named
        actions.append(RegisterEventHandler(OnProcessExit(
            target_action=node, on_exit=functools.partial(_on_exit, name))))
    return actions


def _on_exit(name, event, context):
    """Shut the launch down when the recorder exits or another node fails."""
    if name == 'recorder' or event.returncode != 0:
        reason = f'{name} exited with {event.returncode}'
        return [EmitEvent(event=Shutdown(reason=reason))]
    return []


def generate_launch_description():
    """Declare the arguments and the nodes of the scenario."""
    share = get_package_share_directory('uw_dataset')
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value=os.path.join(share, 'config',
                                                                     'demo.yaml'),
                              description='Scenario YAML file.'),
        DeclareLaunchArgument('out', default_value='/tmp/uw_dataset_run',
                              description='Output folder: OUT/bag and OUT/euroc.'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description='Pace of the vehicle; 0 as fast as the peers allow.'),
        DeclareLaunchArgument('render_folder', default_value='',
                              description='A rendered dataset whose images go into the bag.'),
        DeclareLaunchArgument('ground_truth_tf', default_value='base_link_gt',
                              description='Frame the ground truth moves on /tf: base_link_gt, '
                                          'base_link or none.'),
        OpaqueFunction(function=_suite),
    ])

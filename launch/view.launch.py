"""
The simulator with its browser panel and RViz.

ros2 launch dh_robot_sim view.launch.py preset:=puma560 port:=8080
The panel (open the address it prints) sends joint_commands only when a person edits a
joint, so Home, Random, trajectories and target poses are never undone by it, as
joint_state_publisher_gui's 10 Hz republishing would. The simulator publishes TF for every
link itself (/tf, /tf_static), so no robot_state_publisher is needed.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    rviz_config = os.path.join(get_package_share_directory('dh_robot_sim'), 'config',
                               'dh_sim.rviz')
    return LaunchDescription([
        DeclareLaunchArgument('preset', default_value='default',
                              description='preset name or preset/params YAML path'),
        Node(package='dh_robot_sim', executable='dh_sim_node', name='dh_sim_node',
             output='screen', parameters=[{'preset': LaunchConfiguration('preset')}]),
        DeclareLaunchArgument('port', default_value='8080', description="the panel's port"),
        Node(package='dh_robot_sim', executable='dh_sim_panel', name='dh_sim_panel',
             output='screen', arguments=['--port', LaunchConfiguration('port')]),
        Node(package='rviz2', executable='rviz2', name='rviz2', arguments=['-d', rviz_config]),
    ])

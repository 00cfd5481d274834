"""Start dh_sim_node: ros2 launch dh_robot_sim dh_sim.launch.py preset:=puma560 namespace:=arm1."""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('preset', default_value='default',
                              description='preset name or preset/params YAML path'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the simulated robot'),
        Node(package='dh_robot_sim', executable='dh_sim_node', name='dh_sim_node',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[{'preset': LaunchConfiguration('preset')}]),
    ])

"""
Start tire_force_node with the package's parameter file.

    ros2 launch tire_force_node tire_force_node.launch.py
    ros2 launch tire_force_node tire_force_node.launch.py namespace:=car1 \
        params_file:=/path/to/my.yaml use_sim_time:=true
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'tire_force_node'


def generate_launch_description():
    """Return the launch description: the node, its parameter file and namespace."""
    default_params = os.path.join(get_package_share_directory(PACKAGE), 'config',
                                  'tire_force_node.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='YAML parameter file of the node'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the node and its wheel topics'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='use /clock instead of the system clock'),
        Node(
            package=PACKAGE,
            executable='tire_force_node',
            name='tire_force_node',
            namespace=LaunchConfiguration('namespace'),
            parameters=[LaunchConfiguration('params_file'),
                        {'use_sim_time': LaunchConfiguration('use_sim_time')}],
            output='screen',
        ),
    ])

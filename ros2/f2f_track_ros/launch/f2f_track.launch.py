"""Launch the f2f_track node with its parameters file (override with params_file:=...)."""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    default = str(Path(get_package_share_directory("f2f_track_ros")) / "config" / "f2f_track.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=default),
        Node(package="f2f_track_ros", executable="f2f_track_node", name="f2f_track", output="screen",
             parameters=[LaunchConfiguration("params_file")]),
    ])

"""ROS 2 launch: robot_state_publisher + RViz + the signbot node.

    ros2 launch config/signbot.launch.py [urdf:=urdf/signbot.urdf] [params:=config/signbot.yaml] [signbot:=signbot]

`signbot` is the path of the signbot binary (`cargo build` leaves it in target/debug/). The
node publishes /joint_states and the latched /robot_description; robot_state_publisher turns
them into /tf for RViz (fixed frame `world`).
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import Command, LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def generate_launch_description():
    urdf = LaunchConfiguration("urdf")
    params = LaunchConfiguration("params")
    signbot = LaunchConfiguration("signbot")
    return LaunchDescription([
        DeclareLaunchArgument("urdf", default_value=os.path.join(ROOT, "urdf", "signbot.urdf")),
        DeclareLaunchArgument("params", default_value=os.path.join(HERE, "signbot.yaml")),
        DeclareLaunchArgument("signbot", default_value="signbot"),
        Node(
            package="robot_state_publisher",
            executable="robot_state_publisher",
            parameters=[{"robot_description": ParameterValue(Command(["cat ", urdf]), value_type=str)}],
        ),
        Node(
            package="rviz2",
            executable="rviz2",
            arguments=["-d", os.path.join(HERE, "signbot.rviz")],
        ),
        ExecuteProcess(
            cmd=[signbot, "--config", params, "--urdf", urdf, "serve"],
            output="screen",
        ),
    ])

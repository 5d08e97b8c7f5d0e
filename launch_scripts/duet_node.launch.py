"""ROS 2 launch file for duet-node (for users with a ROS 2 installation).

    ros2 launch launch_scripts/duet_node.launch.py [params_file:=...] [record:=out.mcap] [urdf:=duet.urdf]

duet-node is a Cargo binary, not a colcon package, so it is started with ExecuteProcess: build it first
(`cargo build --release --bin duet-node`) or point `node_bin` at it. Parameters come from the same ROS 2
parameter file as always (params/duet_node.yaml); ROS_DOMAIN_ID is taken from the environment as usual.
"""

from pathlib import Path

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

REPO = Path(__file__).resolve().parents[1]


def generate_launch_description():
    # An empty --record or --urdf means "not given" to duet-node, so one command line serves every case.
    cmd = [LaunchConfiguration("node_bin"), "--params-file", LaunchConfiguration("params_file"),
           "--record", LaunchConfiguration("record"), "--urdf", LaunchConfiguration("urdf")]
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=str(REPO / "params" / "duet_node.yaml")),
        DeclareLaunchArgument("record", default_value="", description="MCAP file for the node's topics"),
        DeclareLaunchArgument("urdf", default_value="", description="URDF for /duet/robot_description"),
        DeclareLaunchArgument("node_bin", default_value=str(REPO / "target" / "release" / "duet-node")),
        ExecuteProcess(cmd=cmd, cwd=str(REPO), output="screen"),
    ])

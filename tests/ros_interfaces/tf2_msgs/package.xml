<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.0.0</version>
  <description>
    A stand-in for ROS 2 Jazzy's tf2_msgs with only its TFMessage type, for the rclpy tests of
    duet-node: PyPI has no tf2_msgs wheel. Not for a ROS workspace, which has the real package
    (hence the COLCON_IGNORE in the folder above).
  </description>
  <maintainer email="duet@example.org">duet developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

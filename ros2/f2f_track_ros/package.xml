<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>f2f_track_ros</name>
  <version>0.1.0</version>
  <description>ROS 2 node of f2f_track: stereo images and camera_info in, the diver's pose, the IBVS twist, tf, markers and diagnostics out.</description>
  <maintainer email="f2f-track@example.org">f2f_track developers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- f2f_track itself is a pip package: pip install f2f_track (see README.md) -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

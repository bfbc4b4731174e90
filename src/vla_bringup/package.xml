<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>vla_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, parameter YAML, the pip-only runner, the rosbag recorder and the analysis reports of the VLA pointing graph.</description>
  <maintainer email="vla-pointing@example.org">VLA pointing developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>vla_interfaces</exec_depend>
  <exec_depend>vla_ephemeris</exec_depend>
  <exec_depend>vla_servo</exec_depend>
  <exec_depend>vla_plant</exec_depend>
  <exec_depend>vla_gree</exec_depend>
  <exec_depend>vla_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <!-- pip: foxglove-sdk (the live view's WebSocket server), websocket-client (its test) -->
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

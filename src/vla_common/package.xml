<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>vla_common</name>
  <version>0.1.0</version>
  <description>Shared helpers of the VLA pointing graph's node packages (node spin and shutdown, units, stamps, and the memo's axis model: vla_common.memo).</description>
  <maintainer email="vla-pointing@example.org">VLA pointing developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

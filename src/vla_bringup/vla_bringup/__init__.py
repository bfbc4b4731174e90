"""ROS 2 package vla_bringup (see package.xml for what it holds)."""

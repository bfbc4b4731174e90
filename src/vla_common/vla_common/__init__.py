"""ROS 2 package vla_common: the small pieces every node package of the graph shares."""

<?xml version="1.0"?>
<package format="2">
  <name>floorsight_ros</name>
  <version>0.1.0</version>
  <description>roslaunch files and node entry points for the floorsight ROS 1 nodes (the nodes run `floorsight ros NODE`).</description>
  <maintainer email="dev@floorsight.invalid">floorsight</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
</package>

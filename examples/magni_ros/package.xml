<?xml version="1.0"?>
<package format="2">
  <name>qrecover_magni</name>
  <version>0.1.0</version>
  <description>
    qrecover on a Ubiquity Robotics Magni: a node that learns by tabular Q-learning to drive a
    straight path despite damage (unequal motors, a pulling caster), a simulated Magni node,
    launch files and an RViz view.
  </description>
  <maintainer email="maintainers@qrecover.invalid">qrecover maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosgraph_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <build_depend>eigen</build_depend>
  <build_depend>fmt</build_depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_fsmc</name>
  <version>0.1.0</version>
  <description>
    Robust AUV trajectory tracking after Sun et al., "Fuzzy-sliding-mode-based robust
    tracking control of autonomous underwater vehicles": a Fossen-model plant simulator,
    line-of-sight waypoint guidance and sliding mode / adaptive fuzzy sliding mode control,
    as ROS 2 nodes over a ROS-free Python core.
  </description>
  <maintainer email="maintainers@auv-fsmc.dev">auv_fsmc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <!-- optional: plant_sim broadcasts /tf when tf2_msgs is there -->
  <exec_depend>tf2_msgs</exec_depend>
  <!-- the `mcap` Python library with zstandard and lz4: rosdep's pip key mcap-ros2-support -->
  <exec_depend>mcap-ros2-support</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

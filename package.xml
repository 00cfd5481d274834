<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dh_robot_sim</name>
  <version>0.1.0</version>
  <description>
    A generic serial-robot simulator: any robot given by a Denavit-Hartenberg table becomes a
    node that clamps joint commands to the limits and publishes joint states, the end-effector
    pose and transform, a URDF and RViz markers of the robot.
  </description>
  <maintainer email="dh-robot-sim@example.com">dh_robot_sim maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <!-- FollowJointTrajectory and /tf; on the PyPI route make build makes both (interfaces/) -->
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>controller_manager_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- dh_sim_snapshot only -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- dh_sim_panel: viser has no rosdep key; pip install viser (requirements/common.txt) -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<package format="3">
  <name>control_msgs</name>
  <version>0.0.1</version>
  <description>
    The part of control_msgs that dh_sim_node uses (FollowJointTrajectory and its messages,
    QueryTrajectoryState, and
    DynamicJointState for joint_state_broadcaster),
    built for the PyPI route only; a desktop install uses the distro's control_msgs.
  </description>
  <maintainer email="dh-robot-sim@example.com">dh_robot_sim maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

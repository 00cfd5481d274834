cmake_minimum_required(VERSION 3.10)
project(control_msgs)

# jazzy (control_msgs 5.x) or kilted (6.x), from the environment (the Makefile sets it):
# their FollowJointTrajectory feedback differs.
set(CONTROL_MSGS_RELEASE "$ENV{CONTROL_MSGS_RELEASE}")
if(NOT CONTROL_MSGS_RELEASE MATCHES "^(jazzy|kilted)$")
  message(FATAL_ERROR "CONTROL_MSGS_RELEASE must be jazzy or kilted, not '${CONTROL_MSGS_RELEASE}'")
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/DynamicJointState.msg
  msg/InterfaceValue.msg
  msg/JointComponentTolerance.msg
  msg/JointTolerance.msg
  msg/JointTrajectoryControllerState.msg
  srv/QueryTrajectoryState.srv
  "${CMAKE_CURRENT_SOURCE_DIR}/${CONTROL_MSGS_RELEASE}:action/FollowJointTrajectory.action"
  DEPENDENCIES action_msgs builtin_interfaces geometry_msgs std_msgs trajectory_msgs
)

include("${CMAKE_CURRENT_SOURCE_DIR}/../wheel_fixes.cmake")

ament_export_dependencies(rosidl_default_runtime)
ament_package()

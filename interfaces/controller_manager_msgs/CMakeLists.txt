cmake_minimum_required(VERSION 3.10)
project(controller_manager_msgs)

# jazzy (ros2_control 4.x) or kilted (5.x), from the environment (the Makefile sets it, the
# same variable as control_msgs's): their HardwareComponentState differs.
set(CONTROL_MSGS_RELEASE "$ENV{CONTROL_MSGS_RELEASE}")
if(NOT CONTROL_MSGS_RELEASE MATCHES "^(jazzy|kilted)$")
  message(FATAL_ERROR "CONTROL_MSGS_RELEASE must be jazzy or kilted, not '${CONTROL_MSGS_RELEASE}'")
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(lifecycle_msgs REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/ChainConnection.msg
  msg/ControllerManagerActivity.msg
  msg/ControllerState.msg
  "${CMAKE_CURRENT_SOURCE_DIR}/${CONTROL_MSGS_RELEASE}:msg/HardwareComponentState.msg"
  msg/HardwareInterface.msg
  msg/NamedLifecycleState.msg
  srv/CleanupController.srv
  srv/ConfigureController.srv
  srv/ListControllerTypes.srv
  srv/ListControllers.srv
  srv/ListHardwareComponents.srv
  srv/ListHardwareInterfaces.srv
  srv/LoadController.srv
  srv/ReloadControllerLibraries.srv
  srv/SetHardwareComponentState.srv
  srv/SwitchController.srv
  srv/UnloadController.srv
  DEPENDENCIES builtin_interfaces lifecycle_msgs std_msgs
)

include("${CMAKE_CURRENT_SOURCE_DIR}/../wheel_fixes.cmake")

ament_export_dependencies(rosidl_default_runtime)
ament_package()

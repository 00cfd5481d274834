# One hardware component, as ListHardwareComponents returns it (ros2_control 5.x drops
# 4.x's deprecated class_type).
string name
string type  # system, actuator or sensor
bool is_async
uint16 rw_rate  # read/write rate in Hz
string plugin_name
lifecycle_msgs/State state
HardwareInterface[] command_interfaces
HardwareInterface[] state_interfaces

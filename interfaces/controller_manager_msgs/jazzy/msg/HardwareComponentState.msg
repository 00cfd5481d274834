# One hardware component, as ListHardwareComponents returns it (ros2_control 4.x).
string name
string type  # system, actuator or sensor
bool is_async
uint16 rw_rate  # read/write rate in Hz
string class_type  # deprecated: plugin_name holds it
string plugin_name
lifecycle_msgs/State state
HardwareInterface[] command_interfaces
HardwareInterface[] state_interfaces

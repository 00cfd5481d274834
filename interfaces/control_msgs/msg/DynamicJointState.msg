# Every interface value of some joints, as joint_state_broadcaster publishes on
# dynamic_joint_states.
std_msgs/Header header
string[] joint_names
InterfaceValue[] interface_values  # one for each of joint_names

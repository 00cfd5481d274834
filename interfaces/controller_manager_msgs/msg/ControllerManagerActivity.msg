# The lifecycle states of the controllers and hardware components, sent when one changes.
std_msgs/Header header
NamedLifecycleState[] controllers
NamedLifecycleState[] hardware_components

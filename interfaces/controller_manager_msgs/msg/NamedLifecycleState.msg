# The lifecycle state of one controller or hardware component.
string name
lifecycle_msgs/State state

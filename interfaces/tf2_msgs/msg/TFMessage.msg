# The transforms of a tree of frames, each from its parent frame to its child frame.
geometry_msgs/TransformStamped[] transforms

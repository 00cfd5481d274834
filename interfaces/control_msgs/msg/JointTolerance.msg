# How far one joint may be from its reference, position, velocity and acceleration.
# 0 takes the controller's default; a negative value switches the check off.
string name
float64 position  # rad (revolute) or m (prismatic)
float64 velocity  # rad/s or m/s
float64 acceleration  # rad/s^2 or m/s^2

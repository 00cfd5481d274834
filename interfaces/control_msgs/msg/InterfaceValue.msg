# The values of one joint's interfaces, e.g. ["position", "velocity"] and [1.0, 0.0].
string[] interface_names
float64[] values

# One loaded controller, as ListControllers returns it.
string name
string state  # unconfigured, inactive, active or finalized
string type  # the plugin, e.g. joint_trajectory_controller/JointTrajectoryController
bool is_async
uint16 update_rate  # Hz
string[] claimed_interfaces  # the command interfaces it holds now
string[] required_command_interfaces
string[] required_state_interfaces
bool is_chainable  # whether it can export reference interfaces to a chain
bool is_chained  # whether another controller claims its reference interfaces
string[] exported_state_interfaces  # only when is_chainable
string[] reference_interfaces  # only when is_chainable
ChainConnection[] chain_connections  # the controllers it is chained to and their references

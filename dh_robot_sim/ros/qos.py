"""The QoS of dh_sim_node's topics, shared by the node and its clients (snapshot, tests)."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

# robot_markers, robot_description and workspace_markers: a late joiner gets the last one.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# obstacles: every marker a cell's publisher has sent, for a node or panel started after it.
OBSTACLES = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A second of commands at 100 Hz may wait while the node is busy or descheduled, and a
# second of states for a reliable subscriber that falls behind.
COMMAND_QUEUE_DEPTH = 100
STATE_HISTORY_DEPTH = 100
DEFAULT_DEPTH = 10

__all__ = ['COMMAND_QUEUE_DEPTH', 'DEFAULT_DEPTH', 'LATCHED', 'OBSTACLES',
           'STATE_HISTORY_DEPTH']

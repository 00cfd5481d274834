"""
The concurrency budget: every figure that keeps the command path within its bound.

A node serves its commands on one executor thread, beside helper threads and a worker
process, all in one interpreter whose lock one thread holds at a time. Each figure here
bounds how long other work may keep the command path waiting; doc/concurrency.md gives
each mechanism and the measurement behind it. Never imports rclpy.
"""

# s: the longest gap between two joint_states that a stream of commands may see while
# any peer does anything the node allows (bench/stall.py measures it)
STALL_BOUND = 0.05
# s: the interpreter's switch interval in dh_sim_node (Python's default is 5 ms). A helper
# thread busy in Python keeps the lock this long each time the command path's numpy lets
# it go, and one step of a large robot lets it go many times.
SWITCH_INTERVAL = 0.0005
# A collision check costing this much (in CHECK_BUDGET units, about 0.5 ms: a 100-joint
# arm's 4,851 self pairs cost 2.5 times that) is made at most once an
# EXPENSIVE_CHECK_PERIOD while the robot moves; collision_distance repeats the last figure
# in between.
EXPENSIVE_CHECK = 2000
EXPENSIVE_CHECK_PERIOD = 0.05  # s
# s of CPU time a target_pose's IK may search, so that a search spending all of it still
# leaves room for one command period under STALL_BOUND
IK_TIME_BUDGET = 0.03
# s the trajectory thread rests at most after unpacking one trajectory: as long as the
# unpacking took, so that a stream of large ones leaves the interpreter to the commands
# half the time
MAX_UNPACK_REST = 0.05

# values (points x joints, names, tolerances) of a goal past which its memory is handed back
# to the system once the goal is done with: a stream of goals at or past the caps otherwise
# leaves the allocator holding hundreds of MB
LARGE_GOAL_VALUES = 100_000
RELEASE_PERIOD = 1.0  # s between two hand-backs at most

__all__ = ['EXPENSIVE_CHECK', 'EXPENSIVE_CHECK_PERIOD', 'IK_TIME_BUDGET', 'MAX_UNPACK_REST',
           'LARGE_GOAL_VALUES', 'RELEASE_PERIOD', 'STALL_BOUND', 'SWITCH_INTERVAL']

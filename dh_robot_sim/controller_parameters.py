"""
joint_trajectory_controller's parameters, as it declares them, and what they mean for goals.

Names, types, defaults and which are read-only follow the controller's parameters file
(joint_trajectory_controller_parameters.yaml, Jazzy): ``joints``, the interfaces,
``allow_partial_joints_goal``, ``allow_nonzero_velocity_at_trajectory_end``,
``open_loop_control``, ``interpolation_method``, ``action_monitor_rate`` and
``constraints.*``, where a tolerance of 0 is not checked. Pure: the node declares them on
the controller's own node (dh_robot_sim.ros.trajectory_action).
"""

import math
from typing import Any, NamedTuple

from .robot import repeated_names
from .simulator import GoalSettings

MAX_TOLERANCE = 1e6  # rad, m or s: a constraint beyond this is a typing slip
MAX_MONITOR_RATE = 100.0  # Hz of feedback: past the simulation's own rate it says nothing new
COMMAND_INTERFACES = ('position',)
STATE_INTERFACES = ('position', 'velocity')
INTERPOLATION_METHODS = ('splines',)


class ControllerParameter(NamedTuple):
    """One parameter: its name, default, whether it is read-only, and what it means."""

    name: str
    default: Any
    read_only: bool
    description: str


def trajectory_controller_parameters(joints):
    """Return the ControllerParameters of a JointTrajectoryController over ``joints``."""
    return ([ControllerParameter('joints', list(joints), True,
                                 'the joints the controller moves, in its order')]
            + CONTROLLER_WIDE + joint_constraints(joints))


CONTROLLER_WIDE = [
    ControllerParameter('command_interfaces', list(COMMAND_INTERFACES), True,
                        'command interfaces of each joint: position'),
    ControllerParameter('state_interfaces', list(STATE_INTERFACES), True,
                        'state interfaces of each joint: position and velocity'),
    ControllerParameter('allow_partial_joints_goal', False, False,
                        'a goal may name some of the joints; the others hold'),
    ControllerParameter('allow_nonzero_velocity_at_trajectory_end', False, False,
                        'a trajectory whose last point moves is taken, not rejected'),
    ControllerParameter('open_loop_control', False, True,
                        'followed from the desired state (the simulator has no other)'),
    ControllerParameter('interpolation_method', 'splines', True,
                        'between points: splines (cubic or quintic, as given)'),
    ControllerParameter('action_monitor_rate', 20.0, True,
                        'rate of FollowJointTrajectory feedback (Hz)'),
    ControllerParameter('constraints.stopped_velocity_tolerance', 0.01, False,
                        'the goal velocity tolerance (rad/s or m/s; 0: not checked)'),
    ControllerParameter('constraints.goal_time', 0.0, False,
                        'time after the last point to be within the goal tolerance (s; '
                        '0: until the robot comes to rest)'),
]


def joint_constraints(joints):
    """Return the ControllerParameters of each joint's trajectory and goal tolerances."""
    return [parameter for joint in joints for parameter in (
        ControllerParameter(f'constraints.{joint}.trajectory', 0.0, False,
                            f'position tolerance of {joint} on the way (0: not checked)'),
        ControllerParameter(f'constraints.{joint}.goal', 0.0, False,
                            f'position tolerance of {joint} at the end (0: not checked)'))]


def _joints_problem(value, robot_joints):
    if not value:
        return 'no joints: the controller needs at least one'
    unknown = [name for name in value if name not in robot_joints]
    if unknown:
        return f"{', '.join(unknown)}: not a joint of the robot"
    repeated = repeated_names(value)
    return f"{', '.join(repeated)} named twice" if repeated else None


def _interfaces_problem(value, offered, required):
    extra = [name for name in value if name not in offered]
    if extra:
        return f"{', '.join(extra)}: the simulator offers {', '.join(offered)} only"
    return None if required in value else f'{required} is needed'


def parameter_problem(name, value, robot_joints):
    """
    Return why ``value`` cannot be the controller's parameter ``name``, or None.

    ``robot_joints``: the robot's joint names. Tolerances are 0 to MAX_TOLERANCE.
    """
    if name == 'joints':
        return _joints_problem(list(value), robot_joints)
    if name == 'command_interfaces':
        return _interfaces_problem(list(value), COMMAND_INTERFACES, 'position')
    if name == 'state_interfaces':
        return _interfaces_problem(list(value), STATE_INTERFACES, 'position')
    if name == 'interpolation_method' and value not in INTERPOLATION_METHODS:
        return f"{value!r}: this controller interpolates by {', '.join(INTERPOLATION_METHODS)}"
    if name == 'action_monitor_rate' and not (
            _is_number(value) and 0.0 < value <= MAX_MONITOR_RATE):
        return f'{value!r}: a rate is more than 0 and at most {MAX_MONITOR_RATE:g} Hz'
    if name.startswith('constraints.') and not (
            _is_number(value) and math.isfinite(value) and 0.0 <= value <= MAX_TOLERANCE):
        return f'{value!r}: a tolerance is from 0 (not checked) to {MAX_TOLERANCE:g}'
    return None


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def goal_settings(value):
    """
    Return the GoalSettings of the controller's parameters.

    ``value(name)``: a parameter's value. Each joint's trajectory and goal tolerances, the
    stopped velocity tolerance and the goal time are the defaults of a goal that gives 0.
    """
    joints = list(value('joints'))
    return GoalSettings(
        allow_partial_joints_goal=value('allow_partial_joints_goal'),
        path_tolerance={j: float(value(f'constraints.{j}.trajectory')) for j in joints},
        goal_tolerance={j: float(value(f'constraints.{j}.goal')) for j in joints},
        goal_time_tolerance=float(value('constraints.goal_time')),
        stopped_velocity_tolerance=float(value('constraints.stopped_velocity_tolerance')),
        allow_nonzero_velocity_at_trajectory_end=value(
            'allow_nonzero_velocity_at_trajectory_end'),
        joints=tuple(joints))


READ_ONLY = frozenset(['joints'] + [p.name for p in CONTROLLER_WIDE if p.read_only])

__all__ = ['CONTROLLER_WIDE', 'ControllerParameter', 'goal_settings', 'joint_constraints',
           'parameter_problem', 'READ_ONLY', 'trajectory_controller_parameters']

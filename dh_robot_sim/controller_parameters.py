"""
The controllers' parameters, as each real controller declares them, and what they mean.

joint_trajectory_controller's follow its parameters file (Jazzy): ``joints``, the
interfaces, ``allow_partial_joints_goal``, ``allow_nonzero_velocity_at_trajectory_end``,
``open_loop_control``, ``interpolation_method``, ``action_monitor_rate`` and
``constraints.*``, where a tolerance of 0 is not checked. The forward controllers' and
joint_state_broadcaster's are read-only, as theirs are (OWN_PARAMETERS). Pure: the node
declares them on each controller's own node (dh_robot_sim.ros).
"""

import math
from typing import Any, NamedTuple

from .controller_manager import (FORWARD_COMMAND, JOINT_GROUP_POSITION,
                                 JOINT_STATE_BROADCASTER)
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

FORWARD_PARAMETERS = (
    ControllerParameter('joints', [], True, 'the joints it commands, in the order of its '
                        'commands'),
    ControllerParameter('interface_name', '', True, 'the command interface: position'),
)
# what the simulator's broadcaster does whatever they say: it publishes every joint's
# position and velocity in the robot's namespace, and dynamic_joint_states while read
BROADCASTER_PARAMETERS = (
    ControllerParameter('use_local_topics', False, True,
                        "publish in the controller's namespace (the simulator: the robot's)"),
    ControllerParameter('joints', [], True, 'the joints to publish (the simulator: every one)'),
    ControllerParameter('extra_joints', [], True, 'joints to publish at 0 beside them'),
    ControllerParameter('interfaces', [], True, 'the state interfaces to publish (the '
                        'simulator: position and velocity)'),
    ControllerParameter('use_urdf_to_filter', True, True, "publish only the URDF's joints"),
    ControllerParameter('frame_id', 'base_link', True, 'frame_id of joint_states'),
    ControllerParameter('publish_dynamic_joint_states', True, True,
                        'publish dynamic_joint_states (the simulator: while it is read)'),
)
OWN_PARAMETERS = {FORWARD_COMMAND: FORWARD_PARAMETERS, JOINT_GROUP_POSITION: FORWARD_PARAMETERS,
                  JOINT_STATE_BROADCASTER: BROADCASTER_PARAMETERS}
_KIND_OF = {list: 'a list of names', str: 'a string', bool: 'true or false'}


def own_parameter_problem(controller_type, name, value):
    """
    Return what the simulator makes of a forward controller's or broadcaster's ``value``.

    None when it does as the real controller would; else the words: a value of the wrong
    kind, or one the simulator does not follow (its broadcaster publishes every joint).
    """
    default = next(p.default for p in OWN_PARAMETERS[controller_type] if p.name == name)
    kind = type(default)
    if kind is list:
        right = isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value)
    else:
        right = isinstance(value, kind)
    if not right:
        return f'{value!r} is not {_KIND_OF[kind]}'
    if controller_type == JOINT_STATE_BROADCASTER and value != default:
        return f'{value!r}: {_BROADCASTER_DOES[name]}' if name in _BROADCASTER_DOES else None
    return None


_EVERY_JOINT = "the simulator publishes every joint's position and velocity, in the robot's " \
    'namespace'
_BROADCASTER_DOES = {'use_local_topics': _EVERY_JOINT, 'joints': _EVERY_JOINT,
                     'extra_joints': _EVERY_JOINT, 'interfaces': _EVERY_JOINT,
                     'frame_id': 'joint_states carry no frame_id here',
                     'publish_dynamic_joint_states': 'dynamic_joint_states goes out while it '
                     'is read'}

__all__ = ['BROADCASTER_PARAMETERS', 'CONTROLLER_WIDE', 'ControllerParameter',
           'FORWARD_PARAMETERS', 'goal_settings', 'joint_constraints', 'own_parameter_problem',
           'OWN_PARAMETERS', 'parameter_problem', 'READ_ONLY',
           'trajectory_controller_parameters']

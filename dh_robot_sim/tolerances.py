"""
The tolerances of a FollowJointTrajectory goal, as control_msgs defines them, and its judging.

A goal gives per-joint path and goal tolerances (position and velocity) and a goal time
tolerance; 0 takes the node's default, -1 (any negative value of control_msgs' "erase")
means no check. Plain data here: the action server turns messages into these arrays.
The judging is pure functions of the errors, as joint_trajectory_controller keeps
check_state_tolerance_per_joint in its tolerances.hpp; a goal's end is a Verdict, named
as control_msgs' Result codes are.
"""

import enum
import math

import numpy as np

from .motion import TrajectoryRefused
from .robot import repeated_names

NO_CHECK = math.inf


class ToleranceRefused(ValueError):
    """A goal's tolerance cannot be used; the message says which joint and why."""


class JointsRefused(TrajectoryRefused):
    """A goal's joints are unknown, repeated or missing: control_msgs' INVALID_JOINTS."""


class Verdict(enum.Enum):
    """How a goal ended; each but CANCELED is the name of a control_msgs Result code."""

    SUCCESSFUL = enum.auto()
    CANCELED = enum.auto()
    INVALID_GOAL = enum.auto()
    INVALID_JOINTS = enum.auto()
    PATH_TOLERANCE_VIOLATED = enum.auto()
    GOAL_TOLERANCE_VIOLATED = enum.auto()

    @property
    def status(self):
        """Return the goal's final status: 'succeeded', 'canceled' or 'aborted'."""
        return {'SUCCESSFUL': 'succeeded', 'CANCELED': 'canceled'}.get(self.name, 'aborted')


def refusal_verdict(refusal):
    """Return the Verdict of a goal refused with ``refusal``: by its class, never its words."""
    return Verdict.INVALID_JOINTS if isinstance(refusal, JointsRefused) else Verdict.INVALID_GOAL


def goal_joints_problem(robot_joints, names, allow_partial):
    """
    Raise JointsRefused if a goal's ``names`` are not joints of the robot, each once.

    ``robot_joints``: the robot's joint names in order; ``allow_partial``: whether a goal
    may leave some of them out (allow_partial_joints_goal).
    """
    known = set(robot_joints)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise JointsRefused(f"unknown joint(s) {', '.join(unknown)}")
    repeated = repeated_names(names)
    if repeated:
        raise JointsRefused(f"joint(s) named twice: {', '.join(repeated)}")
    if not allow_partial:
        given = set(names)
        missing = [name for name in robot_joints if name not in given]
        if missing:
            raise JointsRefused(f"joint(s) {', '.join(missing)} missing "
                                '(allow_partial_joints_goal is false)')


def tolerance_value(value, default, where):
    """
    Return the tolerance that ``value`` means: ``default`` for 0, NO_CHECK for -1.

    ``default`` is the node's (0 = no check); ``where`` names the joint and field for the
    refusal of NaN, inf, or a negative value other than -1.
    """
    if not math.isfinite(value):
        raise ToleranceRefused(f'{where} is {value!r}')
    if value == 0.0:
        return default if default > 0.0 else NO_CHECK
    if value == -1.0:
        return NO_CHECK
    if value < 0.0:
        raise ToleranceRefused(f'{where} is {value!r}: a tolerance is > 0, 0 (the default) '
                               'or -1 (no check)')
    return float(value)


class Tolerances:
    """
    The tolerances of one goal, per joint of its trajectory (rad or m, and per s).

    path_position, path_velocity, goal_position, goal_velocity: (len(names),), NO_CHECK
    where none; goal_time: s after the last point's time that the goal may take, NO_CHECK
    for no limit (the goal is then judged once the robot comes to rest).
    """

    def __init__(self, names, path, goal, goal_time, defaults):
        """
        Take a goal's tolerances; ToleranceRefused names a bad or unknown joint's.

        ``path`` and ``goal``: (name, position, velocity) per joint, as the goal gives
        them (any order, any subset); ``goal_time``: s; ``defaults``: the controller's
        (path_position, goal_position, goal_time[, goal_velocity]), each position and
        velocity one for every name or one per name, 0 meaning no check.
        """
        index = {name: i for i, name in enumerate(names)}
        path_default, goal_default, time_default, *velocity_default = defaults

        def unless_zero(default):
            default = np.broadcast_to(np.asarray(default, dtype=float), (len(names),))
            return np.where(default > 0.0, default, NO_CHECK)
        self.path_position = unless_zero(path_default)
        self.goal_position = unless_zero(goal_default)
        self.path_velocity = np.full(len(names), NO_CHECK)
        self.goal_velocity = unless_zero(velocity_default[0] if velocity_default else 0.0)
        for kind, given, positions, velocities in (
                ('path_tolerance', path, self.path_position, self.path_velocity),
                ('goal_tolerance', goal, self.goal_position, self.goal_velocity)):
            for name, position, velocity in given:
                if name not in index:
                    raise ToleranceRefused(f'{kind} names {name!r}, not a joint of the '
                                           'trajectory')
                i = index[name]
                positions[i] = tolerance_value(position, positions[i],
                                               f'{kind} position of {name}')
                velocities[i] = tolerance_value(velocity, velocities[i],
                                                f'{kind} velocity of {name}')
        self.goal_time = tolerance_value(goal_time, time_default, 'goal_time_tolerance')


def first_violation(names, tolerance, error, field):
    """
    Return 'name: field off by |e| (tolerance t)' for the first joint outside, or None.

    ``tolerance`` and ``error``: (len(names),) arrays, in rad or m (or per s).
    """
    outside = np.abs(error) > tolerance
    if not outside.any():
        return None
    i = int(np.argmax(outside))
    return (f'{names[i]}: {field} off by {abs(float(error[i])):.6g} '
            f'(tolerance {float(tolerance[i]):.6g})')


def path_violation(names, tolerances, position_error, velocity_error):
    """
    Return the words of the first path tolerance a goal's state violates, or None.

    ``position_error``, ``velocity_error``: actual - desired per joint of the goal (rad or
    m, and per s).
    """
    violation = (first_violation(names, tolerances.path_position, position_error, 'position')
                 or first_violation(names, tolerances.path_velocity, velocity_error,
                                    'velocity'))
    return f'path tolerance violated: {violation}' if violation else None


def goal_verdict(names, tolerances, position_error, velocity, late, at_rest):
    """
    Return (Verdict, words) once a goal past its last point's time is judged, or None.

    ``position_error``: actual - the last point's requested positions; ``velocity``: the
    actual velocities (rad or m, and per s); ``late``: s since the last point's time;
    ``at_rest``: the robot no longer moves, so nothing will change. Reached within the
    goal tolerances: SUCCESSFUL. Outside them past goal_time, or at rest: violated.
    """
    miss = (first_violation(names, tolerances.goal_position, position_error, 'position')
            or first_violation(names, tolerances.goal_velocity, velocity, 'velocity'))
    if miss is None:
        return Verdict.SUCCESSFUL, 'goal reached'
    if late > tolerances.goal_time or at_rest:
        return (Verdict.GOAL_TOLERANCE_VIOLATED,
                f'goal tolerance violated {late:.3g} s after the last point: {miss}')
    return None


__all__ = ['first_violation', 'goal_joints_problem', 'goal_verdict', 'JointsRefused',
           'NO_CHECK', 'path_violation', 'refusal_verdict', 'tolerance_value',
           'ToleranceRefused', 'Tolerances', 'Verdict']

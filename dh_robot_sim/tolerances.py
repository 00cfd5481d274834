"""
The tolerances of a FollowJointTrajectory goal, as control_msgs defines them.

A goal gives per-joint path and goal tolerances (position and velocity) and a goal time
tolerance; 0 takes the node's default, -1 (any negative value of control_msgs' "erase")
means no check. Plain data here: the action server turns messages into these arrays.
"""

import math

import numpy as np

NO_CHECK = math.inf


class ToleranceRefused(ValueError):
    """A goal's tolerance cannot be used; the message says which joint and why."""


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
        them (any order, any subset); ``goal_time``: s; ``defaults``: the node's
        (path_position, goal_position, goal_time), 0 meaning no check.
        """
        index = {name: i for i, name in enumerate(names)}
        path_default, goal_default, time_default = defaults
        self.path_position = np.full(len(names), path_default if path_default > 0 else NO_CHECK)
        self.goal_position = np.full(len(names), goal_default if goal_default > 0 else NO_CHECK)
        self.path_velocity = np.full(len(names), NO_CHECK)
        self.goal_velocity = np.full(len(names), NO_CHECK)
        for kind, given, positions, velocities, position_default in (
                ('path_tolerance', path, self.path_position, self.path_velocity, path_default),
                ('goal_tolerance', goal, self.goal_position, self.goal_velocity, goal_default)):
            for name, position, velocity in given:
                if name not in index:
                    raise ToleranceRefused(f'{kind} names {name!r}, not a joint of the '
                                           'trajectory')
                i = index[name]
                positions[i] = tolerance_value(position, position_default,
                                               f'{kind} position of {name}')
                velocities[i] = tolerance_value(velocity, 0.0, f'{kind} velocity of {name}')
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


__all__ = ['first_violation', 'NO_CHECK', 'tolerance_value', 'ToleranceRefused', 'Tolerances']

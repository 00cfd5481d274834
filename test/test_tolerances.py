"""A goal's tolerances and its judging, alone: the pure functions the simulator calls."""

import math

from dh_robot_sim.tolerances import (first_violation, goal_joints_problem, goal_verdict,
                                     JointsRefused, NO_CHECK, path_violation,
                                     refusal_verdict, tolerance_value, ToleranceRefused,
                                     Tolerances, Verdict)
from hypothesis import given, strategies as st
import numpy as np
import pytest

NAMES = ['joint1', 'joint2', 'joint3']
DEFAULTS = (0.0, 0.01, 0.0)  # the node's: no path check, 0.01 at the goal, no time limit


def test_a_tolerance_of_0_is_the_default_and_of_minus_1_no_check():
    assert tolerance_value(0.0, 0.02, 'x') == 0.02
    assert tolerance_value(0.0, 0.0, 'x') == NO_CHECK  # a default of 0: not checked
    assert tolerance_value(-1.0, 0.02, 'x') == NO_CHECK
    assert tolerance_value(0.3, 0.02, 'x') == 0.3
    for bad in (-0.5, math.nan, math.inf):
        with pytest.raises(ToleranceRefused, match='path_tolerance position of joint2'):
            tolerance_value(bad, 0.02, 'path_tolerance position of joint2')


def test_a_goals_tolerances_fill_the_defaults_and_name_an_unknown_joint():
    tolerances = Tolerances(NAMES, [('joint2', 0.1, -1.0)], [('joint3', 0.0, 0.5)], 2.0,
                            DEFAULTS)
    np.testing.assert_array_equal(tolerances.path_position, [NO_CHECK, 0.1, NO_CHECK])
    np.testing.assert_array_equal(tolerances.path_velocity, [NO_CHECK] * 3)
    np.testing.assert_array_equal(tolerances.goal_position, [0.01, 0.01, 0.01])
    np.testing.assert_array_equal(tolerances.goal_velocity, [NO_CHECK, NO_CHECK, 0.5])
    assert tolerances.goal_time == 2.0
    with pytest.raises(ToleranceRefused, match="goal_tolerance names 'wrist', not a joint"):
        Tolerances(NAMES, [], [('wrist', 0.1, 0.0)], 0.0, DEFAULTS)


def test_the_path_is_judged_on_the_first_joint_outside_its_tolerance():
    tolerances = Tolerances(NAMES, [('joint2', 0.1, 0.0), ('joint3', 0.05, 0.2)], [], 0.0,
                            DEFAULTS)
    assert path_violation(NAMES, tolerances, np.array([5.0, 0.1, 0.05]), np.zeros(3)) is None
    assert path_violation(NAMES, tolerances, np.array([0.0, -0.2, 0.06]), np.zeros(3)) == (
        'path tolerance violated: joint2: position off by 0.2 (tolerance 0.1)')
    assert path_violation(NAMES, tolerances, np.zeros(3), np.array([0.0, 9.0, -0.3])) == (
        'path tolerance violated: joint3: velocity off by 0.3 (tolerance 0.2)')


def test_a_goal_succeeds_inside_its_tolerance_and_is_violated_late_or_at_rest():
    tolerances = Tolerances(NAMES, [], [], 0.5, DEFAULTS)
    inside, outside = np.array([0.01, -0.01, 0.0]), np.array([0.0, 0.02, 0.0])
    assert goal_verdict(NAMES, tolerances, inside, np.zeros(3), 0.0, False) == (
        Verdict.SUCCESSFUL, 'goal reached')
    assert goal_verdict(NAMES, tolerances, outside, np.zeros(3), 0.4, False) is None  # waits
    verdict, words = goal_verdict(NAMES, tolerances, outside, np.zeros(3), 0.6, False)
    assert verdict is Verdict.GOAL_TOLERANCE_VIOLATED
    assert words == ('goal tolerance violated 0.6 s after the last point: joint2: position '
                     'off by 0.02 (tolerance 0.01)')
    # at rest outside it, nothing will change: judged at once, however early
    assert goal_verdict(NAMES, tolerances, outside, np.zeros(3), 0.0, True)[0] is \
        Verdict.GOAL_TOLERANCE_VIOLATED


def test_a_goals_joints_are_known_each_once_and_all_unless_partial_goals_are_allowed():
    joints = ['joint1', 'joint2', 'joint3', 'joint4']
    goal_joints_problem(joints, ['joint2', 'joint1', 'joint3', 'joint4'], False)
    goal_joints_problem(joints, ['joint2'], True)
    for names, allow_partial, words in (
            (['joint1', 'wrist'], True, 'unknown joint(s) wrist'),
            (['joint1', 'joint1'], True, 'joint(s) named twice: joint1'),
            (['joint1', 'joint3'], False, 'joint(s) joint2, joint4 missing '
                                          '(allow_partial_joints_goal is false)')):
        with pytest.raises(JointsRefused) as refused:
            goal_joints_problem(joints, names, allow_partial)
        assert str(refused.value) == words
        assert refusal_verdict(refused.value) is Verdict.INVALID_JOINTS
    assert refusal_verdict(ToleranceRefused('any words')) is Verdict.INVALID_GOAL
    assert refusal_verdict(ValueError('joint(s) in its words')) is Verdict.INVALID_GOAL


def test_each_verdict_has_a_final_status():
    assert {verdict: verdict.status for verdict in Verdict} == {
        Verdict.SUCCESSFUL: 'succeeded', Verdict.CANCELED: 'canceled',
        Verdict.INVALID_GOAL: 'aborted', Verdict.INVALID_JOINTS: 'aborted',
        Verdict.PATH_TOLERANCE_VIOLATED: 'aborted', Verdict.GOAL_TOLERANCE_VIOLATED: 'aborted'}


@given(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
       st.lists(st.floats(0.001, 1.0), min_size=3, max_size=3))
def test_first_violation_names_the_first_joint_whose_error_exceeds_its_tolerance(errors,
                                                                                 limits):
    found = first_violation(NAMES, np.array(limits), np.array(errors), 'position')
    outside = [i for i in range(3) if abs(errors[i]) > limits[i]]
    if not outside:
        assert found is None
    else:
        assert found.startswith(f'{NAMES[outside[0]]}: position off by ')


def test_a_refused_tolerance_says_which_joint_field_and_value():
    with pytest.raises(ToleranceRefused) as refused:
        tolerance_value(-0.5, 0.02, 'path_tolerance position of joint2')
    assert str(refused.value) == ('path_tolerance position of joint2 is -0.5: a tolerance is '
                                  '> 0, 0 (the default) or -1 (no check)')
    for path, goal, goal_time, words in (
            ([('joint2', math.nan, 0.0)], [], 0.0, 'path_tolerance position of joint2 is nan'),
            ([], [('joint3', 0.0, -2.0)], 0.0, 'goal_tolerance velocity of joint3 is -2.0: a '
                                               'tolerance is > 0, 0 (the default) or -1 (no '
                                               'check)'),
            ([], [], math.inf, 'goal_time_tolerance is inf'),
            ([('wrist', 0.1, 0.0)], [], 0.0,
             "path_tolerance names 'wrist', not a joint of the trajectory")):
        with pytest.raises(ToleranceRefused) as refused:
            Tolerances(NAMES, path, goal, goal_time, DEFAULTS)
        assert str(refused.value) == words


def test_the_nodes_defaults_fill_the_tolerances_a_goal_leaves_out():
    tolerances = Tolerances(NAMES, [], [], 0.0, (0.5, 0.25, 3.0))
    np.testing.assert_array_equal(tolerances.path_position, [0.5] * 3)
    np.testing.assert_array_equal(tolerances.goal_position, [0.25] * 3)
    assert tolerances.goal_time == 3.0
    unchecked = Tolerances(NAMES, [], [], 0.0, (0.0, 0.0, 0.0))  # 0: no check
    for values in (unchecked.path_position, unchecked.goal_position, unchecked.goal_velocity):
        np.testing.assert_array_equal(values, [NO_CHECK] * 3)
    assert unchecked.goal_time == NO_CHECK


def test_a_goal_missed_by_its_velocity_says_so_and_waits_out_its_goal_time_exactly():
    tolerances = Tolerances(NAMES, [], [('joint2', 0.0, 0.1)], 0.5, DEFAULTS)
    moving = np.array([0.0, 0.5, 0.0])
    assert goal_verdict(NAMES, tolerances, np.zeros(3), moving, 0.5, False) is None
    assert goal_verdict(NAMES, tolerances, np.zeros(3), moving, 0.75, False) == (
        Verdict.GOAL_TOLERANCE_VIOLATED, 'goal tolerance violated 0.75 s after the last '
        'point: joint2: velocity off by 0.5 (tolerance 0.1)')


def test_every_unknown_or_repeated_joint_of_a_goal_is_named():
    joints = ['joint1', 'joint2', 'joint3']
    for names, words in ((['joint1', 'wrist', 'elbow'], 'unknown joint(s) wrist, elbow'),
                         (['joint1', 'joint2', 'joint1', 'joint2'],
                          'joint(s) named twice: joint1, joint2')):
        with pytest.raises(JointsRefused) as refused:
            goal_joints_problem(joints, names, True)
        assert str(refused.value) == words


def test_the_default_goal_velocity_tolerance_is_checked_unless_0():
    moving = Tolerances(NAMES, [], [], 0.0, (0.0, 0.01, 0.0, 0.05))
    np.testing.assert_array_equal(moving.goal_velocity, [0.05] * 3)
    per_joint = Tolerances(NAMES, [], [('joint3', 0.0, 0.0)], 0.0,
                           (0.0, [0.01, 0.0, 0.02], 0.0, [0.0, 0.1, 0.2]))
    np.testing.assert_array_equal(per_joint.goal_position, [0.01, NO_CHECK, 0.02])
    np.testing.assert_array_equal(per_joint.goal_velocity, [NO_CHECK, 0.1, 0.2])

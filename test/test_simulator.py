"""The simulator core without ROS: every input a call, every answer an Outcome."""

import math

from dh_robot_sim import load_preset
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.collision import CollisionChecker, Obstacle, SPHERE
from dh_robot_sim.collision_guard import CollisionGuard
from dh_robot_sim.commands import CommandRefused
from dh_robot_sim.motion import velocity_limits
from dh_robot_sim.simulator import GoalSettings, prepare_goal, Simulator, Unreachable
from dh_robot_sim.tolerances import Verdict
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

PUMA = load_preset('puma560')
PERIOD = 0.01  # s
SPHERE_AT = (0.4, 0.0, 0.2)  # above the Puma's upper arm at home: joint 2 runs into it
RAISED = np.array([0.0, 0.42, 0.0, 0.0, 0.0, 0.0])  # the upper arm in that sphere
NO_TOLERANCES = ([], [])


def simulator(robot=PUMA, speed=0.0, mode='off', obstacles=()):
    """Return a Simulator of ``robot`` at home, with ``obstacles`` in its cell."""
    guard = CollisionGuard(mode)
    for obstacle in obstacles:
        guard.obstacles.add(tuple(obstacle.label.split('/')), obstacle)
    return Simulator(robot, BodyModel(robot), velocity_limits(speed, robot.dof), PERIOD, guard)


def sphere(diameter=0.1, at=SPHERE_AT):
    pose = np.eye(4)
    pose[:3, 3] = at
    return Obstacle('cell/4', SPHERE, pose, (diameter,) * 3)


def run(sim, start=0.0, seconds=5.0):
    """Step ``sim`` from ``start`` until nothing moves; return every GoalEnded on the way."""
    ended, now = [], start
    while now < start + seconds:
        now += PERIOD
        outcome = sim.step(now)
        ended += outcome.ended
        if not outcome.moving:
            break
    return ended


def start_goal(sim, token, arrays, start, tolerances, goal_time, settings):
    """Prepare a goal as the action's thread does, then start it as the node's thread does."""
    try:
        prepared = prepare_goal(sim.robot, arrays, tolerances, goal_time, settings)
    except ValueError as refusal:
        prepared = refusal
    return sim.start_goal(token, prepared, start)


def arrays(names, points):
    """Return trajectory arrays of (time s, positions) points, positions only."""
    return (list(names), [t for t, _ in points], [list(p) for _, p in points],
            [[] for _ in points], [[] for _ in points])


def test_a_command_is_clamped_into_the_limits_and_unknown_names_are_noted():
    sim = simulator()
    outcome = sim.command(['joint2', 'elbow'], [9.0, 1.0])
    assert outcome.moved and not outcome.moving and outcome.refusal is None
    assert sim.q[1] == PUMA.upper[1] and np.count_nonzero(sim.q) == 1
    kinds = [kind for kind, _ in outcome.notes]
    assert kinds == ['joint_commands', 'joint_commands clamped to the limits']
    assert outcome.notes[1][1]() == (f'joint2 by {9.0 - PUMA.upper[1]:.6g} rad above the '
                                     'upper limit')


def test_a_refused_command_moves_nothing_and_says_why():
    sim = simulator()
    outcome = sim.command(['joint1'], [math.nan])
    assert isinstance(outcome.refusal, CommandRefused) and not outcome.moved
    assert "'joint1' is nan" in str(outcome.refusal)
    np.testing.assert_array_equal(sim.q, PUMA.home)


def test_under_speed_limits_a_command_is_stepped_at_the_limit_until_reached():
    sim = simulator(speed=1.0)
    outcome = sim.command(['joint1'], [0.5])
    assert outcome.moving and not outcome.moved and sim.heading()[0] == 0.5
    first = sim.step(PERIOD)
    assert first.moved and sim.q[0] == pytest.approx(1.0 * PERIOD)  # 1 rad/s for one period
    run(sim, PERIOD)
    assert sim.q[0] == 0.5


def test_a_goal_is_followed_to_its_last_point_and_succeeds():
    sim = simulator()
    token = object()
    target = [0.2, -0.3, 0.4, 0.1, -0.2, 0.3]
    started = start_goal(sim, token, arrays(PUMA.joint_names, [(0.5, target)]), 0.0,
                         NO_TOLERANCES, 0.0, GoalSettings())
    assert started.moving and not started.ended
    ended = run(sim)
    assert [(e.token, e.verdict, e.text) for e in ended] == [
        (token, Verdict.SUCCESSFUL, 'goal reached')]
    np.testing.assert_allclose(sim.q, target, rtol=0.0, atol=1e-12)
    assert sim.goal is None


def test_a_bad_goal_is_ended_with_invalid_joints_and_the_running_one_goes_on():
    sim = simulator()
    good, bad, worse = object(), object(), object()
    start_goal(sim, good, arrays(PUMA.joint_names, [(1.0, [0.5] * 6)]), 0.0, NO_TOLERANCES,
               0.0, GoalSettings())
    sim.step(0.3)
    refused = start_goal(sim, bad, arrays(['joint1', 'wrist'], [(1.0, [0.1, 0.1])]), 0.3,
                         NO_TOLERANCES, 0.0, GoalSettings())
    assert [(e.token, e.verdict) for e in refused.ended] == [(bad, Verdict.INVALID_JOINTS)]
    assert refused.ended[0].text == 'unknown joint(s) wrist'
    partial = start_goal(sim, worse, arrays(['joint1'], [(1.0, [0.1])]), 0.3, NO_TOLERANCES,
                         0.0, GoalSettings())
    assert partial.ended[0].verdict is Verdict.INVALID_JOINTS
    assert partial.ended[0].text.startswith('joint(s) joint2, joint3, joint4, joint5, joint6 '
                                            'missing')
    timeless = start_goal(sim, worse, arrays(PUMA.joint_names, [(-1.0, [0.1] * 6)]), 0.3,
                          NO_TOLERANCES, 0.0, GoalSettings())
    assert timeless.ended[0].verdict is Verdict.INVALID_GOAL
    assert sim.goal.token is good
    assert [e.verdict for e in run(sim, 0.3)] == [Verdict.SUCCESSFUL]


def test_a_good_goal_preempts_the_running_one_and_a_command_takes_over():
    sim = simulator()
    first, second = object(), object()
    start_goal(sim, first, arrays(PUMA.joint_names, [(1.0, [0.5] * 6)]), 0.0, NO_TOLERANCES,
               0.0, GoalSettings())
    preempting = start_goal(sim, second, arrays(PUMA.joint_names, [(1.0, [0.2] * 6)]), 0.0,
                            NO_TOLERANCES, 0.0, GoalSettings())
    assert [(e.token, e.verdict, e.text) for e in preempting.ended] == [
        (first, Verdict.INVALID_GOAL, 'preempted by a new FollowJointTrajectory goal')]
    taken = sim.command(['joint1'], [0.1])
    assert [(e.token, e.text) for e in taken.ended] == [
        (second, 'a joint_commands message took over')]
    assert sim.goal is None and sim.q[0] == 0.1


def test_a_robot_held_back_by_its_speed_limit_violates_the_path_tolerance():
    sim = simulator(speed=0.1)
    token = object()
    start_goal(sim, token, arrays(['joint1'], [(0.5, [1.0])]), 0.0, ([('joint1', 0.05, 0.0)], []),
               0.0, GoalSettings(allow_partial_joints_goal=True))
    ended = run(sim)
    assert [e.verdict for e in ended] == [Verdict.PATH_TOLERANCE_VIOLATED]
    assert ended[0].text.startswith('path tolerance violated: joint1: position off by ')
    assert sim.q[0] < 0.1  # held where it was when it fell behind


def test_a_goal_that_comes_to_rest_outside_its_tolerance_is_judged_at_once():
    sim = simulator()
    beyond = PUMA.upper[1] + 0.5  # clamped into the limits: it can never be reached
    started = start_goal(sim, object(), arrays(['joint2'], [(0.2, [beyond])]), 0.0,
                         NO_TOLERANCES, 0.0, GoalSettings(allow_partial_joints_goal=True))
    assert started.notes[0][0] == 'FollowJointTrajectory clamped to the limits'
    ended = run(sim)
    assert [e.verdict for e in ended] == [Verdict.GOAL_TOLERANCE_VIOLATED]
    assert 'joint2: position off by 0.5 (tolerance 0.01)' in ended[0].text


def test_a_cancel_holds_the_robot_and_ends_the_goal_canceled():
    sim = simulator()
    token = object()
    start_goal(sim, token, arrays(['joint1'], [(1.0, [1.0])]), 0.0, NO_TOLERANCES, 0.0,
               GoalSettings(allow_partial_joints_goal=True))
    sim.step(0.5)
    held = sim.q.copy()
    canceled = sim.cancel_goal(token)
    assert [(e.verdict, e.text) for e in canceled.ended] == [
        (Verdict.CANCELED, 'canceled: the robot holds')]
    assert not sim.step(0.6).moved
    np.testing.assert_array_equal(sim.q, held)
    assert 0.0 < held[0] < 1.0 and Verdict.CANCELED.status == 'canceled'


def test_a_protective_stop_halts_before_the_obstacle_and_aborts_the_goal():
    checker = CollisionChecker(BodyModel(PUMA), obstacles=[sphere()])
    sim = simulator(mode='stop', obstacles=[sphere()])
    token = object()
    start_goal(sim, token, arrays(PUMA.joint_names, [(0.5, RAISED)]), 0.0, NO_TOLERANCES, 0.0,
               GoalSettings())
    ended = run(sim)
    assert [e.verdict for e in ended] == [Verdict.PATH_TOLERANCE_VIOLATED]
    assert ended[0].text.startswith('collision: link3 and obstacle cell/4')
    assert ended[0].text.endswith('ahead; protective stop')
    assert 0.0 < sim.q[1] < RAISED[1]
    assert checker.clearance(PUMA.frames(sim.q)).distance >= 0.0
    home = sim.home()  # the way back is clear
    assert home.stopped is None and home.moved
    np.testing.assert_array_equal(sim.q, PUMA.home)


def test_home_through_an_obstacle_under_a_stop_names_where_it_stopped():
    sim = simulator(mode='warn', obstacles=[sphere()])
    sim.command([], [0.0, 1.0, 0.0, 0.0, 0.0, 0.0])  # through it, only warned of
    sim.guard.configure('stop', False)
    outcome = sim.home()
    assert outcome.stopped is not None and outcome.stopped.second == 'obstacle cell/4'
    np.testing.assert_array_equal(outcome.target, PUMA.home)
    assert 0.5 < sim.q[1] < 1.0


def test_under_a_stop_a_robot_whose_home_is_in_an_obstacle_is_not_installed():
    sim = simulator(mode='stop', obstacles=[sphere(at=(0.4, 0.0, 0.05))])
    problem = sim.install_refusal(BodyModel(PUMA))
    assert problem.startswith('under collision_check stop, its home would put link')
    assert problem.endswith('and obstacle cell/4, 12.9 mm deep')
    sim.guard.configure('warn', False)
    assert sim.install_refusal(BodyModel(PUMA)) is None


def test_random_draws_inside_the_limits_and_clear_of_the_cell_or_is_refused():
    rng = np.random.default_rng(5)
    sim = simulator(mode='warn', obstacles=[sphere(diameter=0.6)])
    checker = CollisionChecker(BodyModel(PUMA), obstacles=[sphere(diameter=0.6)])
    for _ in range(5):
        outcome = sim.random(rng)
        assert outcome.moved and np.all((PUMA.lower <= sim.q) & (sim.q <= PUMA.upper))
        assert checker.clearance(PUMA.frames(sim.q)).distance >= 0.0
    engulfed = simulator(mode='warn', obstacles=[sphere(diameter=5.0, at=(0.0, 0.0, 0.0))])
    refused = engulfed.random(rng)
    assert isinstance(refused.refusal, CommandRefused) and not refused.moved
    assert str(refused.refusal) == 'no collision-free configuration in 256 draws'


def test_a_target_pose_out_of_reach_is_refused_with_its_residual():
    sim = simulator()
    far = np.eye(4)
    far[:3, 3] = (5.0, 0.0, 0.0)
    outcome = sim.target(far, 0.03)
    assert isinstance(outcome.refusal, Unreachable) and not outcome.moved
    assert str(outcome.refusal).startswith('residual ')
    q = np.radians([20, -30, 40, 10, -20, 30])
    reached = sim.target(PUMA.fk(q), None)
    assert reached.moved
    np.testing.assert_allclose(PUMA.fk(sim.q), PUMA.fk(q), atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(PUMA.joint_names), st.floats(-10.0, 10.0)),
                min_size=1, max_size=6, unique_by=lambda pair: pair[0]))
def test_any_finite_command_leaves_the_robot_inside_its_limits_at_the_clamped_target(named):
    sim = simulator()
    names, values = zip(*named)
    sim.command(list(names), list(values))
    expected = PUMA.home.copy()
    for name, value in named:
        i = PUMA.joint_index[name]
        expected[i] = min(max(value, PUMA.lower[i]), PUMA.upper[i])
    np.testing.assert_array_equal(sim.q, expected)


def test_a_goal_prepared_for_a_robot_since_replaced_is_ended_and_nothing_moves():
    sim = simulator()
    prepared = prepare_goal(PUMA, arrays(PUMA.joint_names, [(0.5, [0.3] * 6)]), NO_TOLERANCES,
                            0.0, GoalSettings())
    other = load_preset('puma560')
    sim.install(other, BodyModel(other))
    token = object()
    outcome = sim.start_goal(token, prepared, 0.0)
    assert [(e.token, e.verdict, e.text) for e in outcome.ended] == [
        (token, Verdict.INVALID_GOAL, 'another robot was set while the goal was checked')]
    assert not outcome.moving and sim.goal is None


def test_a_positions_only_goal_with_a_goal_velocity_tolerance_succeeds_once_at_rest():
    sim = simulator()
    token = object()
    start_goal(sim, token, arrays(PUMA.joint_names, [(0.5, [0.3] * 6)]), 0.0,
               ([], [(name, 0.0, 0.01) for name in PUMA.joint_names]), 0.0, GoalSettings())
    assert [(e.verdict, e.text) for e in run(sim)] == [(Verdict.SUCCESSFUL, 'goal reached')]

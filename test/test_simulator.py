"""The simulator core without ROS: every input a call, every answer an Outcome."""

import functools
import math

from dh_robot_sim import collision_guard, load_preset, Robot
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.collision import CollisionChecker, Obstacle, SPHERE, sweep
from dh_robot_sim.collision_guard import CollisionGuard, describe_contact
from dh_robot_sim.commands import CommandRefused
from dh_robot_sim.motion import Trajectory, TrajectoryRefused, velocity_limits
from dh_robot_sim.robot import MAX_JOINTS
from dh_robot_sim.simulator import (END_VELOCITY, end_velocity_problem, goal_start, GoalSettings,
                                    prepare_goal, reference_at, sample_along, Simulator,
                                    Unreachable)
from dh_robot_sim.tolerances import JointsRefused, NO_CHECK, Verdict
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

PUMA = load_preset('puma560')
PERIOD = 0.01  # s
SPHERE_AT = (0.4, 0.0, 0.2)  # above the Puma's upper arm at home: joint 2 runs into it
RAISED = np.array([0.0, 0.42, 0.0, 0.0, 0.0, 0.0])  # the upper arm in that sphere
NO_TOLERANCES = ([], [])


def simulator(robot=PUMA, speed=0.0, mode='off', obstacles=(), clock=None):
    """Return a Simulator of ``robot`` at home, with ``obstacles`` in its cell."""
    guard = CollisionGuard(mode) if clock is None else CollisionGuard(mode, clock=clock)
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


def partial(points, velocities=None):
    """Return trajectory arrays of (time s, {joint name: position}) points, velocities too."""
    names = list(points[0][1])
    return (names, [t for t, _ in points], [[p[n] for n in names] for _, p in points],
            [[v[n] for n in names] for v in velocities] if velocities else
            [[] for _ in points], [[] for _ in points])


def goal(sim, token, points, start=0.0, tolerances=NO_TOLERANCES, goal_time=0.0,
         velocities=None):
    """Start a goal of some joints (allow_partial_joints_goal) of ``points``; return it."""
    return start_goal(sim, token, partial(points, velocities), start, tolerances, goal_time,
                      GoalSettings(allow_partial_joints_goal=True))


def long_arm():
    """Return an arm of MAX_JOINTS joints: checking it is expensive; it overlaps itself."""
    n = MAX_JOINTS
    return Robot(['revolute'] * n, [0.0] * n, [0.01] * n, [0.02] * n, [0.5] * n, [-3.0] * n,
                 [3.0] * n)


class FrozenClock:
    """A monotonic clock that never moves: every expensive check is put off but the first."""

    def __call__(self):
        return 0.0


def test_a_sample_gives_the_robots_velocity_over_the_period_when_it_can():
    trajectory = Trajectory(PUMA, ['joint2', 'joint4'], [1.0], [[0.5, -0.5]], [[]])
    q, last = np.array([0.0, 0.2, 0.0, 0.3, 0.0, 0.0]), np.array([0.1, 0.1, 0.0, 0.4, 0.0, 0.0])
    sample = sample_along(trajectory, 0.5, np.zeros(2), q, last, 0.5)
    np.testing.assert_array_equal(sample.joints, [1, 3])
    np.testing.assert_allclose(sample.desired, [0.25, -0.25], rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(sample.desired_velocity, [0.5, -0.5], rtol=0.0, atol=1e-15)
    np.testing.assert_array_equal(sample.actual, [0.2, 0.3])
    np.testing.assert_allclose(sample.actual_velocity, [0.2, -0.2], rtol=0.0, atol=1e-15)
    assert (sample.time_from_start, sample.index) == (0.5, 0)
    np.testing.assert_array_equal(sample.desired_acceleration, [0.0, 0.0])  # linear
    # a cubic from rest at 0 to rest at 1 rad in 1 s: 3 rad/s^2 a quarter of the way
    cubic = Trajectory(PUMA, ['joint1'], [1.0, 2.0], [[1.0], [1.0]], [[0.0], [0.0]])
    early = sample_along(cubic, 0.25, np.zeros(1), q, last, 0.5)
    np.testing.assert_allclose(early.desired_acceleration, [3.0], rtol=1e-12)
    assert (early.time_from_start, early.index) == (0.25, 0)
    assert sample_along(cubic, 1.5, np.zeros(1), q, last, 0.5).index == 1
    # with no configuration a period before, one of another robot, or no time: at rest
    for before, period in ((None, 0.5), (last[:5], 0.5), (last, 0.0)):
        still = sample_along(trajectory, 0.5, np.zeros(2), q, before, period)
        np.testing.assert_array_equal(still.actual_velocity, [0.0, 0.0])


def test_a_check_after_a_move_warns_of_the_collision_once():
    sim = simulator(mode='warn', obstacles=[sphere()])
    assert sim.check() == []  # installed at home, clear of the sphere
    sim.command([], list(RAISED))
    notes = sim.check()
    inside = CollisionChecker(BodyModel(PUMA), obstacles=[sphere()]).clearance(
        PUMA.frames(RAISED))
    assert [kind for kind, _ in notes] == ['collision']
    assert notes[0][1]() == describe_contact(inside.collisions[0]) + ' (and 1 more pair(s))'
    sim.home()
    assert sim.check() == []


def test_a_protective_stops_distances_are_the_check_of_where_it_stopped():
    # checking the long arm costs more than an expensive check: with a frozen clock, every
    # check is put off but the first, and the distances the stop measured are its check
    arm = long_arm()
    sim = simulator(robot=arm, mode='stop', clock=FrozenClock())
    assert sim.check() == []  # install checked home: nothing new to say
    moved = sim.command(['joint1'], [0.01])
    assert moved.moved and moved.stopped is None and sim.q[0] == 0.01
    notes = sim.check()
    assert [kind for kind, _ in notes] == ['collision']  # some links overlap in every pose
    assert sim.check() == []  # no distances known now: the check is put off


def test_a_move_checked_in_parts_goes_on_paced_until_it_arrives(monkeypatch):
    # no time for more than one part of a sweep in one call: each step checks the next
    monkeypatch.setattr(collision_guard, 'sweep', functools.partial(sweep, seconds=0.0))
    arm = long_arm()
    sim = simulator(robot=arm, mode='stop')
    outcome = sim.command(['joint1'], [0.3])
    assert outcome.moved and outcome.moving and 0.0 < sim.q[0] < 0.3
    steps = 0
    while outcome.moving and steps < 100:
        steps += 1
        outcome = sim.step(steps * PERIOD)
        assert outcome.stopped is None
    assert steps > 1 and sim.q[0] == 0.3 and not outcome.moving


def test_a_stop_that_allows_no_part_of_a_move_moves_nothing():
    sim = simulator(mode='stop', obstacles=[sphere()])
    assert sim.command([], list(RAISED)).stopped is not None
    stopped_at = sim.q.copy()
    assert 0.0 < stopped_at[1] < RAISED[1]
    again = sim.command([], list(RAISED))
    assert again.stopped is not None and not again.moved
    assert again.notes == [('protective stop', f'{describe_contact(again.stopped)} ahead; '
                            'the robot stops before it')]
    np.testing.assert_array_equal(sim.q, stopped_at)


def test_a_goal_is_judged_at_its_last_points_time_and_fed_back_on_the_way():
    sim = simulator()
    token = object()
    goal(sim, token, [(0.5, {'joint1': 0.3})], start=1.0)
    halfway = sim.step(1.25)
    assert halfway.feedback == (token, halfway.sample) and not halfway.ended
    np.testing.assert_array_equal(halfway.sample.joints, [0])
    np.testing.assert_allclose(halfway.sample.desired, [0.15], rtol=0.0, atol=1e-15)
    last = sim.step(1.5)  # exactly the last point's time
    assert [(e.token, e.verdict) for e in last.ended] == [(token, Verdict.SUCCESSFUL)]
    assert not last.moving and sim.goal is None


def test_a_goal_followed_exactly_keeps_to_its_path_tolerances():
    sim = simulator()
    path = ([(name, 0.01, 0.8) for name in PUMA.joint_names], [])
    start_goal(sim, object(), arrays(PUMA.joint_names, [(0.5, [0.3] * 6)]), 0.0, path, 0.0,
               GoalSettings())
    assert [e.verdict for e in run(sim)] == [Verdict.SUCCESSFUL]


def test_a_goal_still_moving_past_its_time_is_judged_on_its_velocity_too():
    slow = simulator(speed=1.0)  # 1 rad/s: 0.02 rad behind at the last point's time
    goal(slow, object(), [(0.5, {'joint1': 0.52})], tolerances=([], [('joint1', 0.05, 0.1)]),
         goal_time=0.001)
    ended = run(slow)
    assert [e.verdict for e in ended] == [Verdict.GOAL_TOLERANCE_VIOLATED]
    assert ended[0].text.endswith('joint1: velocity off by 1 (tolerance 0.1)')
    assert slow.q[0] < 0.515  # a goal violated stops the robot where it is
    reached = simulator(speed=1.0)
    goal(reached, object(), [(0.5, {'joint1': 0.52})], tolerances=([], [('joint1', 0.05, 0.0)]))
    ended = run(reached)
    assert [e.verdict for e in ended] == [Verdict.SUCCESSFUL]
    assert reached.q[0] == 0.52  # a goal reached lets the trajectory finish


def test_a_goal_reached_within_its_goal_time_succeeds():
    sim = simulator(speed=1.0)  # at 0.6 rad by 0.6 s: 0.1 s after the last point
    goal(sim, object(), [(0.5, {'joint1': 0.6})], goal_time=0.3)
    assert [e.verdict for e in run(sim)] == [Verdict.SUCCESSFUL]
    late = simulator(speed=1.0)
    goal(late, object(), [(0.5, {'joint1': 0.6})], goal_time=0.05)
    ended = run(late)
    assert [e.verdict for e in ended] == [Verdict.GOAL_TOLERANCE_VIOLATED]
    assert ended[0].text.startswith('goal tolerance violated 0.0')


def test_a_trajectory_is_followed_and_stopped_and_takes_over_a_goal():
    sim = simulator()
    token = object()
    goal(sim, token, [(1.0, {'joint1': 0.5})])
    beyond = PUMA.upper[1] + 0.5, PUMA.upper[2] + 0.25
    followed = sim.follow(partial([(0.5, {'joint2': beyond[0], 'joint3': beyond[1]})]), 0.0,
                          'a joint_trajectory')
    assert followed.moving and followed.refusal is None
    assert [(e.token, e.verdict, e.text) for e in followed.ended] == [
        (token, Verdict.INVALID_GOAL, 'a joint_trajectory took over')]
    (kind, words), = followed.notes
    assert kind == 'joint_trajectory clamped to the limits'
    assert [part.split(' (')[0] for part in words.split('; ')] == [
        'joint2 by up to 0.5', 'joint3 by up to 0.25']
    step = sim.step(0.25)
    assert step.feedback is None and step.moving
    np.testing.assert_allclose(step.sample.desired, [PUMA.upper[1] / 2, PUMA.upper[2] / 2],
                               rtol=0.0, atol=1e-12)
    held = sim.stop_following('a joint_trajectory with no points')
    assert not held.ended and not sim.step(0.3).moved
    np.testing.assert_array_equal(sim.q[1:3], step.sample.actual)
    refused = sim.follow(partial([(0.5, {'wrist': 0.1})]), 0.0, 'a joint_trajectory')
    assert isinstance(refused.refusal, TrajectoryRefused) and not refused.moving
    assert str(refused.refusal) == 'unknown joint(s) wrist'
    again = sim.follow(partial([(0.5, {'joint1': 0.2})]), 1.0, 'a joint_trajectory')
    assert again.notes == [] and again.moving
    assert run(sim, 1.0) == [] and sim.q[0] == 0.2


def at_rest(reference, q):
    """Assert that ``reference`` gives the joints at ``q``, at rest."""
    np.testing.assert_array_equal(reference.positions, q)
    np.testing.assert_array_equal(reference.velocities, np.zeros(len(q)))
    np.testing.assert_array_equal(reference.accelerations, np.zeros(len(q)))


def test_the_reference_at_a_time_is_the_splines_and_outside_the_trajectory_is_refused():
    sim = simulator()
    nothing = reference_at(sim.motion, sim.q, 0.0)
    assert nothing.problem == 'no trajectory is being followed'
    at_rest(nothing, PUMA.home)
    sim.follow(partial([(1.0, {'joint2': 0.2}), (3.0, {'joint2': 0.6})],
                       velocities=[{'joint2': 0.3}, {'joint2': 0.0}]), 10.0, 'a joint_trajectory')
    # the cubic Hermite segment from (0.2, 0.3 rad/s) to (0.6, 0 rad/s) over h = 2 s, halfway:
    # (p0 + p1) / 2 + h (v0 - v1) / 8, 3 (p1 - p0) / (2 h) - (v0 + v1) / 4, (v1 - v0) / h
    halfway = reference_at(sim.motion, sim.q, 12.0)
    assert halfway.problem is None
    np.testing.assert_allclose([halfway.positions[1], halfway.velocities[1],
                                halfway.accelerations[1]], [0.475, 0.225, -0.15],
                               rtol=0.0, atol=1e-12)
    held = [0, 2, 3, 4, 5]  # the joints it does not move: where they are, at rest
    np.testing.assert_array_equal(halfway.positions[held], sim.q[held])
    assert not np.any(halfway.velocities[held]) and not np.any(halfway.accelerations[held])
    at_point = reference_at(sim.motion, sim.q, 11.0)
    np.testing.assert_allclose([at_point.positions[1], at_point.velocities[1]], [0.2, 0.3],
                               rtol=0.0, atol=1e-12)
    assert reference_at(sim.motion, sim.q, 13.0).positions[1] == 0.6
    assert reference_at(sim.motion, sim.q, 9.5).problem == (
        '9.500000000 s is before the start of the trajectory being followed (10.000000000 s)')
    late = reference_at(sim.motion, sim.q, 13.5)
    assert late.problem == ('13.500000000 s is after the last point of the trajectory being '
                            'followed (13.000000000 s)')
    at_rest(late, sim.q)
    at_rest(reference_at(sim.motion, sim.q, 9.5), sim.q)
    # from the start, at rest where the joint was, to point 0: the first segment's cubic
    start = reference_at(sim.motion, sim.q, 10.0)
    assert start.problem is None and start.positions[1] == PUMA.home[1]
    early = reference_at(sim.motion, sim.q, 10.5)
    assert early.problem is None
    np.testing.assert_allclose(early.positions[1], (PUMA.home[1] + 0.2) / 2 - 0.3 / 8,
                               rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(early.accelerations[1], 0.3 / 1.0, rtol=0.0, atol=1e-12)
    whole = reference_at(sim.motion, [0, 0, 0, 0, 0, 0], 12.0)  # whole numbers: the reals
    assert whole.positions[1] == halfway.positions[1] and whole.positions.dtype == float


def test_stopping_a_trajectory_ends_a_goal_and_leaves_a_paced_command_alone():
    sim = simulator(speed=1.0)
    token = object()
    goal(sim, token, [(1.0, {'joint1': 0.5})])
    stopped = sim.stop_following('a FollowJointTrajectory goal with no points')
    assert [(e.token, e.verdict, e.text) for e in stopped.ended] == [
        (token, Verdict.INVALID_GOAL, 'a FollowJointTrajectory goal with no points took over')]
    sim.command(['joint1'], [0.05])
    assert sim.stop_following('a joint_trajectory with no points').ended == []
    run(sim)
    assert sim.q[0] == 0.05


def test_a_goal_ended_from_outside_or_canceled_by_its_own_token_only():
    sim = simulator()
    assert sim.end_goal('the node shuts down').ended == []
    assert sim.cancel_goal(object()).ended == []
    token = object()
    goal(sim, token, [(1.0, {'joint1': 0.5})])
    assert sim.cancel_goal(object()).ended == [] and sim.goal.token is token
    ended = sim.end_goal('the node shuts down')
    assert [(e.token, e.verdict, e.text) for e in ended.ended] == [
        (token, Verdict.INVALID_GOAL, 'the node shuts down')]
    assert sim.goal is None


def test_each_input_that_takes_over_a_goal_names_itself():
    rng = np.random.default_rng(2)
    for take_over, words in ((lambda sim: sim.home(), '~/home took over'),
                             (lambda sim: sim.random(rng), '~/random took over'),
                             (lambda sim: sim.target(PUMA.fk(np.full(6, 0.2)), None),
                              'a target_pose took over'),
                             (lambda sim: sim.install(PUMA, BodyModel(PUMA)),
                              '~/set took over')):
        sim = simulator()
        token = object()
        goal(sim, token, [(1.0, {'joint1': 0.5})])
        sim.step(0.5)
        outcome = take_over(sim)
        assert outcome.moved and outcome.refusal is None
        assert [(e.token, e.verdict, e.text) for e in outcome.ended] == [
            (token, Verdict.INVALID_GOAL, words)]


def test_an_install_moves_the_robot_home():
    sim = simulator()
    sim.command([], [0.1] * 6)
    installed = sim.install(PUMA, BodyModel(PUMA))
    assert installed.moved and installed.ended == []
    np.testing.assert_array_equal(sim.q, PUMA.home)


def test_unknown_joint_names_of_a_command_are_named():
    outcome = simulator().command(['joint1', 'elbow', 'wrist'], [0.1, 0.2, 0.3])
    assert [(kind, words()) for kind, words in outcome.notes] == [
        ('joint_commands', 'skipped unknown joint(s) elbow, wrist')]


def test_new_speed_limits_pace_the_next_command_and_its_last_step_ends_the_move():
    sim = simulator()
    sim.set_limits(velocity_limits(1.0, PUMA.dof))
    outcome = sim.command(['joint1'], [0.025])
    assert outcome.moving and not outcome.moved
    steps = [sim.step(k * PERIOD) for k in (1, 2, 3)]
    assert [step.moved for step in steps] == [True, True, True]
    assert [step.moving for step in steps] == [True, True, False]
    assert sim.q[0] == 0.025


def test_a_trajectorys_samples_measure_the_velocity_over_the_time_since_the_last_step():
    sim = simulator(speed=2.0)
    sim.follow(partial([(1.0, {'joint1': 1.0})]), 0.0, 'a joint_trajectory')
    sim.step(0.01)
    later = sim.step(0.03)  # 0.02 s after the last step: 0.02 rad
    np.testing.assert_allclose(later.sample.actual_velocity, [1.0], rtol=1e-9)


def test_a_spline_that_overshoots_a_limit_is_followed_inside_the_limits():
    lower, upper = PUMA.lower[1], PUMA.upper[2]
    points = [(0.5, {'joint2': lower + 0.1, 'joint3': upper - 0.1}),
              (1.0, {'joint2': lower + 0.1, 'joint3': upper - 0.1})]
    velocities = [{'joint2': -3.0, 'joint3': 3.0}, {'joint2': 0.0, 'joint3': 0.0}]
    sim = simulator()
    sim.follow(partial(points, velocities), 0.0, 'a joint_trajectory')
    low = high = 0.0
    for k in range(1, 120):
        sim.step(k * PERIOD)
        low, high = min(low, sim.q[1]), max(high, sim.q[2])
    assert low == lower and high == upper  # the spline goes beyond both: clipped at each


def test_a_target_pose_is_sought_from_where_the_robot_is_heading():
    # seven joints reach a pose in many ways: the search from the heading stays on it
    panda = load_preset('panda')
    bent = np.clip(panda.home + 0.3, panda.lower, panda.upper)
    sim = simulator(robot=panda, speed=1.0)
    sim.command([], list(bent))
    assert sim.target(panda.fk(bent), None).moving
    np.testing.assert_allclose(sim.heading(), bent, rtol=0.0, atol=1e-12)
    # no time at all: only where it heads is tried
    spent = simulator(robot=panda).target(panda.fk(bent), 0.0)
    assert isinstance(spent.refusal, Unreachable) and str(spent.refusal).startswith('residual')


def test_a_target_pose_prefers_a_collision_free_solution():
    pose = np.eye(4)
    pose[:3, 3] = (0.41, 0.05, -0.167)  # on the forearm of ``bent``
    obstacle = Obstacle('cell/4', SPHERE, pose, (0.05,) * 3)
    checker = CollisionChecker(BodyModel(PUMA), obstacles=[obstacle])
    bent = np.array([0.3, -0.4, 0.5, 1.2, 0.0, -0.7])
    sim = simulator(mode='warn', obstacles=[obstacle])
    sim.command([], list(bent))
    assert checker.clearance(PUMA.frames(bent)).distance < 0.0
    reached = sim.target(PUMA.fk(bent), 0.5)
    assert reached.moved and checker.clearance(PUMA.frames(sim.q)).distance >= 0.0
    np.testing.assert_allclose(PUMA.fk(sim.q), PUMA.fk(bent), rtol=0.0, atol=1e-9)


def test_a_goal_starts_at_its_stamp_or_now_and_one_ending_in_the_past_is_refused():
    times = [0.5, 1.0]
    for stamp, now, start, shifted in ((0.0, 7.0, 7.0, times),  # 0: now
                                       (6.5, 7.0, 6.5, times),  # begun: on its own clock
                                       # point 0 still ahead: from where the robot is, now,
                                       # toward it at its time (no jump), as JTC does
                                       (6.8, 7.0, 7.0, [0.3, 0.8]),
                                       (6.0, 7.0, 6.0, times),  # its last point is now
                                       (8.0, 7.0, 7.0, [1.5, 2.0])):  # later: from now on
        begins, at = goal_start(stamp, now, times)
        assert begins == start
        np.testing.assert_allclose(at, shifted, rtol=0.0, atol=1e-15)
    with pytest.raises(TrajectoryRefused) as refused:
        goal_start(4.0, 7.0, [0.5, 1.0, 1.5])
    assert str(refused.value) == ("it ends in the past: its stamp plus its last point's time "
                                  'is 1.500 s ago')
    assert goal_start(5.0, 7.0, [0.5, 1.0, 2.5])[0] == 5.0  # its last point is to come


def test_a_last_point_that_moves_is_named_unless_allowed():
    end_velocity_problem(['joint1', 'joint2'], [0.0, 0.0])
    end_velocity_problem(['joint1', 'joint2'], [])
    end_velocity_problem(['joint1'], [1e-15])  # a planner's leftover: JTC's float epsilon
    end_velocity_problem(['joint1', 'joint2'], [END_VELOCITY, -END_VELOCITY])  # not beyond it
    with pytest.raises(TrajectoryRefused):
        end_velocity_problem(['joint1'], [2e-7])
    with pytest.raises(TrajectoryRefused) as refused:
        end_velocity_problem(['joint1', 'joint2', 'joint3'], [0.1, 0.0, -0.2])
    assert str(refused.value) == ('its last point has a velocity for joint1, joint3 '
                                  '(allow_nonzero_velocity_at_trajectory_end is false)')
    strict = GoalSettings(allow_partial_joints_goal=True,
                          allow_nonzero_velocity_at_trajectory_end=False)
    stopping = (['joint1'], [0.5, 1.0, 1.5], [[0.2], [0.3], [0.4]], [[0.0], [0.5], [0.0]],
                [[], [], []])
    assert prepare_goal(PUMA, stopping, NO_TOLERANCES, 0.0, strict).trajectory.duration == 1.5
    with pytest.raises(TrajectoryRefused, match='^no points$'):
        prepare_goal(PUMA, (['joint1'], [], [], [], []), NO_TOLERANCES, 0.0, strict)
    moving = (['joint1'], [0.5, 1.0], [[0.2], [0.3]], [[0.0], [0.5]], [[], []])
    with pytest.raises(TrajectoryRefused, match='velocity for joint1'):
        prepare_goal(PUMA, moving, NO_TOLERANCES, 0.0, strict)
    loose = GoalSettings(allow_partial_joints_goal=True)
    assert prepare_goal(PUMA, moving, NO_TOLERANCES, 0.0, loose).names == ['joint1']


def test_a_goal_names_only_the_controllers_joints():
    settings = GoalSettings(joints=('joint1', 'joint2'))
    both = arrays(['joint2', 'joint1'], [(0.5, [0.1, 0.2])])
    assert prepare_goal(PUMA, both, NO_TOLERANCES, 0.0, settings).names == ['joint2', 'joint1']
    with pytest.raises(JointsRefused, match=r'^unknown joint\(s\) joint3$'):
        prepare_goal(PUMA, arrays(['joint1', 'joint3'], [(0.5, [0.1, 0.2])]), NO_TOLERANCES,
                     0.0, GoalSettings(joints=('joint1', 'joint2'),
                                       allow_partial_joints_goal=True))


def test_the_controllers_default_tolerances_per_joint_and_instead_of_unusable_ones():
    settings = GoalSettings(allow_partial_joints_goal=True, path_tolerance={'joint2': 0.2},
                            goal_tolerance=0.05, goal_time_tolerance=2.0,
                            stopped_velocity_tolerance=0.3)
    path, goal, goal_time, velocity = settings.defaults(['joint1', 'joint2'])
    np.testing.assert_array_equal(path, [0.0, 0.2])
    np.testing.assert_array_equal(goal, [0.05, 0.05])
    assert (goal_time, velocity) == (2.0, 0.3)
    points = arrays(['joint1', 'joint2'], [(0.5, [0.1, 0.2])])
    bad = ([('joint1', math.nan, 0.0)], [('joint2', 0.5, 0.0)])
    prepared = prepare_goal(PUMA, points, bad, 1.0, settings)
    assert prepared.notes == (('FollowJointTrajectory tolerances ignored',
                               "path_tolerance position of joint1 is nan; the controller's "
                               'defaults are used'),)
    tolerances = prepared.tolerances
    np.testing.assert_array_equal(tolerances.path_position, [NO_CHECK, 0.2])
    np.testing.assert_array_equal(tolerances.goal_position, [0.05, 0.05])  # not 0.5
    np.testing.assert_array_equal(tolerances.goal_velocity, [0.3, 0.3])
    assert tolerances.goal_time == 2.0  # not the goal's 1.0
    good = prepare_goal(PUMA, points, ([], [('joint2', 0.5, 0.0)]), 1.0, settings)
    assert good.notes == () and good.tolerances.goal_time == 1.0
    np.testing.assert_array_equal(good.tolerances.goal_position, [0.05, 0.5])

"""Velocity limits and joint trajectories: the motion rules the node follows."""

import math
import re

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.motion import (cubic_hermite, Motion, quintic_hermite, step_toward,
                                 Trajectory, TrajectoryRefused, velocity_limits)
from hypothesis import given, settings, strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest


def test_velocity_limits_one_for_all_or_one_per_joint_and_zero_is_instantaneous():
    np.testing.assert_array_equal(velocity_limits(0.5, 3), [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(velocity_limits([2], 2), [2.0, 2.0])
    np.testing.assert_array_equal(velocity_limits([1.0, 0.0, 3.0], 3), [1.0, math.inf, 3.0])
    assert np.all(np.isinf(velocity_limits(0.0, 6)))


@pytest.mark.parametrize('value, words', [
    ([1.0, 2.0], 'max_joint_velocity: 2 values for 3 joints (give one for all, or one per '
                 'joint)'),
    ([1.0, -2.0, 1.0], 'max_joint_velocity for joint 2: -2.0 is not a speed >= 0'),
    (-1.0, 'max_joint_velocity: -1.0 is not a speed >= 0'),
    ([1.0, math.nan, 1.0], 'for joint 2: nan'),
    ([math.inf], 'inf is not a speed'),
])
def test_bad_velocity_limits_say_which_joint(value, words):
    with pytest.raises(ValueError, match='max_joint_velocity') as error:
        velocity_limits(value, 3)
    assert words in str(error.value)


vectors = hnp.arrays(float, 4, elements=st.floats(-10.0, 10.0))


@settings(max_examples=300, deadline=None)
@given(vectors, vectors, hnp.arrays(float, 4, elements=st.floats(0.0, 5.0)),
       st.floats(1e-4, 0.1))
def test_a_step_never_exceeds_the_limit_nor_overshoots(q, target, speeds, dt):
    limits = np.where(speeds == 0.0, math.inf, speeds)
    moved = step_toward(q, target, limits, dt)
    finite = np.isfinite(limits)
    rounding = 4 * np.finfo(float).eps * (1 + np.abs(q) + np.abs(target))
    assert np.all((np.abs(moved - q) <= limits * dt + rounding)[finite])
    np.testing.assert_array_equal(moved[~finite], target[~finite])
    low, high = np.minimum(q, target), np.maximum(q, target)
    assert np.all((moved >= low - 1e-12) & (moved <= high + 1e-12))


def test_stepping_reaches_the_target_in_distance_over_speed():
    q, target = np.array([0.0, 1.0]), np.array([1.0, 0.5])
    limits, dt = np.array([0.5, 0.5]), 0.01
    steps = 0
    while not np.array_equal(q, target):
        q = step_toward(q, target, limits, dt)
        steps += 1
    assert steps == pytest.approx(1.0 / (0.5 * 0.01), abs=1)


def puma():
    """Return the Puma 560, built inside the test, where mutation testing sees it built."""
    return load_preset('puma560')


@pytest.mark.parametrize('names, times, positions, velocities, words', [
    ([], [1.0], [[]], [[]], 'no joint_names'),
    (['joint1', 'elbow', 'wrist'], [1.0], [[0.0] * 3], [[]], 'unknown joint(s) elbow, wrist'),
    (['joint1', 'joint2', 'joint1', 'joint2'], [1.0], [[0.0] * 4], [[]],
     'joint(s) named twice: joint1, joint2'),
    (['joint1'], [], [], [], 'no points'),
    (['joint1', 'joint2'], [1.0], [[0.0]], [[]], 'point 0: 1 positions for 2 joints'),
    (['joint1'], [1.0], [[0.0]], [[1.0, 2.0]],
     'point 0: 2 velocities for 1 joints (give none or one per joint)'),
    (['joint1'], [1.0, 2.0], [[0.0], [math.nan]], [[], []],
     'point 1: a time, position, velocity or acceleration is NaN or infinite'),
    (['joint1'], [1.0, 1.0], [[0.0], [0.1]], [[], []],
     'point 1: time_from_start 1 s is not after point 0 (1 s)'),
    (['joint1'], [-0.5], [[0.0]], [[]], 'point 0: time_from_start -0.5 s is negative'),
    (['joint1'], [1.0, 2.0], [[0.5]], [[], []],
     'the points have positions, velocities or accelerations missing'),
])
def test_malformed_trajectories_are_refused_with_a_reason(names, times, positions,
                                                          velocities, words):
    with pytest.raises(TrajectoryRefused) as refusal:
        Trajectory(puma(), names, times, positions, velocities)
    assert str(refusal.value) == words


def test_linear_interpolation_from_the_start_through_every_point():
    trajectory = Trajectory(puma(), ['joint2', 'joint1'], [1.0, 3.0],
                            [[0.4, -0.2], [0.0, 0.6]], [[], []])
    np.testing.assert_array_equal(trajectory.joints, [1, 0])
    assert trajectory.velocities is None and trajectory.duration == 3.0
    start = np.array([0.0, 0.0])
    np.testing.assert_allclose(trajectory.setpoint(-1.0, start), start)
    np.testing.assert_allclose(trajectory.setpoint(0.5, start), [0.2, -0.1])
    np.testing.assert_allclose(trajectory.setpoint(1.0, start), [0.4, -0.2])
    np.testing.assert_allclose(trajectory.setpoint(2.0, start), [0.2, 0.2])
    np.testing.assert_allclose(trajectory.setpoint(9.0, start), [0.0, 0.6])
    # the velocity of a linear segment is its slope: the change over the segment's time
    np.testing.assert_allclose(trajectory.sample(0.5, start)[1], [0.4, -0.2])
    np.testing.assert_allclose(trajectory.sample(2.0, start)[1], [-0.2, 0.4])


def test_cubic_interpolation_passes_the_points_with_their_velocities():
    trajectory = Trajectory(puma(), ['joint1'], [1.0, 2.0], [[0.5], [1.0]], [[0.8], [0.0]])
    start = np.array([0.0])
    assert trajectory.velocities is not None
    h = 1e-6
    for t, position, velocity in ((1.0, 0.5, 0.8), (2.0 - h, 1.0, 0.0)):
        assert trajectory.setpoint(t, start)[0] == pytest.approx(position, abs=1e-5)
        slope = (trajectory.setpoint(t + h, start) - trajectory.setpoint(t - h, start)) / (2 * h)
        assert slope[0] == pytest.approx(velocity, abs=1e-4)
    # the first segment leaves the start at rest
    slope = (trajectory.setpoint(2 * h, start) - trajectory.setpoint(h, start)) / h
    assert abs(slope[0]) < 1e-4


def test_points_outside_the_limits_are_clamped_and_named():
    trajectory = Trajectory(puma(), ['joint5'], [1.0, 2.0], [[0.5], [3.0]], [[], []])
    upper = puma().upper[4]
    np.testing.assert_allclose(trajectory.positions[:, 0], [0.5, upper])
    assert len(trajectory.clamped) == 1
    assert trajectory.clamped[0].startswith(f'joint5 by up to {3.0 - upper:.6g}')


# ---------------------------------------------------------------------- Motion
def run(motion, q, start, period, limit=10000):
    """Return the configurations of motion.step from ``start`` (s), one per period, to done."""
    path = []
    for k in range(limit):
        q, done = motion.step(q, start + k * period, puma().lower, puma().upper)
        path.append(q)
        if done:
            return path
    raise AssertionError('the motion never finished')


def test_without_limits_a_command_is_taken_at_once():
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    assert motion.instantaneous
    assert motion.command(np.full(6, 0.3)) is False
    assert not motion.moving
    np.testing.assert_array_equal(motion.heading(np.zeros(6)), np.zeros(6))


def test_with_limits_a_command_is_stepped_at_the_speed_and_ends_exactly():
    motion = Motion(velocity_limits([1.0, 0.5, 0, 0, 0, 0], 6), 0.01)
    goal = np.array([0.5, 0.5, 0.2, 0.0, 0.0, 0.0])
    assert motion.command(goal) is True and motion.moving
    np.testing.assert_array_equal(motion.heading(np.zeros(6)), goal)
    path = np.array(run(motion, np.zeros(6), 100.0, 0.01))
    np.testing.assert_array_equal(path[-1], goal)
    assert len(path) in (100, 101)  # joint 2 at 0.5 rad/s: 1 s of 0.01 s steps, and rounding
    np.testing.assert_allclose(np.abs(np.diff(path[:, :2], axis=0)).max(axis=0), [0.01, 0.005])
    assert path[0][2] == 0.2  # 0 = no limit: at once
    assert not motion.moving


def test_a_stalled_caller_moves_at_most_five_periods_in_one_step():
    motion = Motion(velocity_limits(1.0, 6), 0.01)
    motion.command(np.full(6, 1.0))
    q, _ = motion.step(np.zeros(6), 10.0, puma().lower, puma().upper)
    np.testing.assert_allclose(q, 0.01)  # the first step covers one period
    q, _ = motion.step(q, 12.0, puma().lower, puma().upper)  # two seconds late
    np.testing.assert_allclose(q, 0.06)
    q, _ = motion.step(q, 11.0, puma().lower, puma().upper)  # the clock went back
    np.testing.assert_allclose(q, 0.06)


def test_a_trajectory_is_followed_from_its_start_and_then_done():
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    trajectory = Trajectory(puma(), ['joint2'], [1.0], [[0.4]], [[]])
    q0 = np.zeros(6)
    motion.command(np.ones(6))  # a goal is dropped by a trajectory
    motion.follow(trajectory, 50.0, q0)
    assert motion.goal is None and motion.moving
    q, done = motion.step(q0, 50.5, puma().lower, puma().upper)
    np.testing.assert_allclose(q, [0.0, 0.2, 0.0, 0.0, 0.0, 0.0])
    assert not done
    q, done = motion.step(q, 51.0, puma().lower, puma().upper)
    assert done and not motion.moving
    np.testing.assert_allclose(q, [0.0, 0.4, 0.0, 0.0, 0.0, 0.0])


def test_a_trajectory_that_starts_later_holds_until_then():
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    motion.follow(Trajectory(puma(), ['joint1'], [1.0], [[0.5]], [[]]), 20.0, np.zeros(6))
    q, done = motion.step(np.zeros(6), 19.0, puma().lower, puma().upper)
    np.testing.assert_array_equal(q, np.zeros(6))
    assert not done


def test_trajectory_set_points_are_clipped_into_the_limits_between_points():
    # a cubic segment overshoots between two points at the limit
    upper = puma().upper[1]
    trajectory = Trajectory(puma(), ['joint2'], [1.0, 2.0], [[upper], [upper]], [[5.0], [0.0]])
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    motion.follow(trajectory, 0.0, np.zeros(6))
    assert trajectory.setpoint(1.5, [0.0])[0] > upper
    path = np.array(run(motion, np.zeros(6), 0.0, 0.05))
    assert path[:, 1].max() == upper


def test_a_command_drops_the_trajectory_and_stop_drops_both():
    motion = Motion(velocity_limits(1.0, 6), 0.01)
    motion.follow(Trajectory(puma(), ['joint1'], [1.0], [[0.5]], [[]]), 0.0, np.zeros(6))
    motion.command(np.full(6, 0.1))
    assert motion.trajectory is None and motion.goal is not None
    motion.stop()
    assert not motion.moving
    q, done = motion.step(np.full(6, 0.2), 1.0, puma().lower, puma().upper)
    assert done
    np.testing.assert_array_equal(q, np.full(6, 0.2))


def test_a_point_at_time_zero_is_taken_at_once():
    lone = Trajectory(puma(), ['joint1'], [0.0], [[0.4]], [[]])
    np.testing.assert_array_equal(lone.setpoint(0.0, [1.0]), [0.4])
    np.testing.assert_array_equal(lone.setpoint(-0.5, [1.0]), [1.0])  # before its start
    first = Trajectory(puma(), ['joint1'], [0.0, 1.0], [[0.4], [0.8]], [[], []])
    np.testing.assert_allclose(first.setpoint(0.0, [1.0]), [0.4])
    np.testing.assert_allclose(first.setpoint(0.5, [1.0]), [0.6])
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    motion.follow(lone, 3.0, np.full(6, 1.0))
    q, done = motion.step(np.full(6, 1.0), 3.0, puma().lower, puma().upper)
    assert done and q[0] == 0.4


# ---------------------------------------------------------------------- bounds (hostile peers)
def test_a_trajectory_too_long_too_late_or_too_fast_is_refused():
    many = 2001
    with pytest.raises(TrajectoryRefused, match='2,001 points, more than the 2,000'):
        Trajectory(puma(), ['joint1'], [0.001 * (k + 1) for k in range(many)],
                   [[0.0]] * many, [[]] * many)
    wide = Robot(['prismatic'] * 100, [0.0] * 100, [0.0] * 100, [0.0] * 100, [0.0] * 100,
                 [-1.0] * 100, [1.0] * 100)
    names, points = list(wide.joint_names), 121
    with pytest.raises(TrajectoryRefused, match='121 points of 100 joints, more than the '
                                                '12,000 values'):
        Trajectory(wide, names, [0.001 * (k + 1) for k in range(points)],
                   [[0.0] * 100] * points, [[]] * points)
    assert len(Trajectory(wide, names, [0.001 * (k + 1) for k in range(120)],
                          [[0.0] * 100] * 120, [[]] * 120).times) == 120
    six = Trajectory(puma(), list(puma().joint_names), [0.001 * (k + 1) for k in range(2000)],
                     [[0.0] * 6] * 2000, [[]] * 2000)  # every point a 6-joint arm may have
    assert len(six.times) == 2000
    with pytest.raises(TrajectoryRefused, match='point 0: time_from_start 2e.06 s is beyond'):
        Trajectory(puma(), ['joint1'], [2e6], [[0.0]], [[]])
    # finite but huge velocities overflowed the cubic terms into NaN set points
    with pytest.raises(TrajectoryRefused, match='point 1: a velocity beyond 1e.06'):
        Trajectory(puma(), ['joint1'], [1.0, 1e5], [[0.0], [0.1]], [[0.0], [1e300]])


@pytest.mark.parametrize('accelerations', [None, [[-1e6], [1e6]]])
def test_the_largest_allowed_cubic_and_quintic_stay_finite_and_inside_the_limits(
        accelerations):
    robot = puma()
    trajectory = Trajectory(robot, ['joint1'], [1e-6, 1e6], [[robot.lower[0]], [robot.upper[0]]],
                            [[1e6], [-1e6]], accelerations)
    assert (trajectory.accelerations is not None) == (accelerations is not None)
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    motion.follow(trajectory, 0.0, np.zeros(6))
    q = np.zeros(6)
    for now in (0.0, 5e-7, 1.0, 1e3, 5e5, 999999.0, 1e6 + 1.0):
        q, _ = motion.step(q, now, robot.lower, robot.upper)
        assert np.all(np.isfinite(q)) and robot.lower[0] <= q[0] <= robot.upper[0]
        assert np.all(np.isfinite(trajectory.acceleration(now, [0.0])))


def test_a_non_finite_set_point_is_never_taken():
    robot = puma()
    trajectory = Trajectory(robot, ['joint1'], [1.0], [[0.5]], [[]])
    trajectory.positions[0, 0] = math.nan  # as if a set point had come out non-finite
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    motion.follow(trajectory, 0.0, np.zeros(6))
    q, done = motion.step(np.full(6, 0.1), 2.0, robot.lower, robot.upper)
    np.testing.assert_array_equal(q, np.full(6, 0.1))  # held
    assert done and not motion.moving


def hermite(t, t0, t1, p0, p1, v0, v1):
    """Return the cubic Hermite segment through (t0, p0, v0) and (t1, p1, v1) at t."""
    basis = np.array([[2, -3, 0, 1], [1, -2, 1, 0], [-2, 3, 0, 0], [1, -1, 0, 0]], float)
    s = (t - t0) / (t1 - t0)
    weights = basis @ [s ** 3, s ** 2, s, 1.0]
    h = t1 - t0
    return weights[0] * p0 + weights[1] * h * v0 + weights[2] * p1 + weights[3] * h * v1


def test_a_cubic_of_two_joints_over_long_segments_is_the_hermite_spline():
    times = [2.0, 5.0, 9.0]
    positions = np.array([[0.2, -0.1], [0.6, 0.3], [-0.4, 0.5]])
    velocities = np.array([[0.1, -0.05], [-0.2, 0.1], [0.3, -0.2]])
    trajectory = Trajectory(puma(), ['joint1', 'joint3'], times, positions, velocities)
    start = np.array([0.05, 0.0])
    knots = [(0.0, start, np.zeros(2))] + list(zip(times, positions, velocities))
    for (t0, p0, v0), (t1, p1, v1) in zip(knots, knots[1:]):
        for t in np.linspace(t0, t1, 7)[1:-1]:
            np.testing.assert_allclose(trajectory.setpoint(t, start),
                                       hermite(t, t0, t1, p0, p1, v0, v1), atol=1e-12)


def test_set_points_are_clipped_into_the_lower_limit_too():
    # both points at the lower limit; leaving the first one downward dips below it
    lower = puma().lower[1]
    trajectory = Trajectory(puma(), ['joint2'], [1.0, 2.0], [[lower - 1.0], [lower]],
                            [[-5.0], [0.0]])
    assert trajectory.positions[0, 0] == lower
    assert trajectory.setpoint(1.5, [0.0])[0] < lower
    motion = Motion(velocity_limits(0.0, 6), 0.01)
    motion.follow(trajectory, 0.0, np.zeros(6))
    path = np.array(run(motion, np.zeros(6), 0.0, 0.05))
    assert path[:, 1].min() == lower


def test_only_points_outside_the_limits_are_reported_by_their_excess():
    inside = Trajectory(puma(), ['joint1'], [1.0], [[puma().upper[0]]], [[]])
    assert inside.clamped == []
    upper = puma().upper[0]
    slightly = Trajectory(puma(), ['joint1'], [1.0], [[upper + 0.5]], [[]])
    assert slightly.clamped == [f'joint1 by up to 0.5 (limits [{puma().lower[0]:.6g}, '
                                f'{upper:.6g}])']


def test_times_out_of_order_name_both_points_and_their_times():
    with pytest.raises(TrajectoryRefused, match=re.escape(
            'point 2: time_from_start 1.5 s is not after point 1 (2 s)')):
        Trajectory(puma(), ['joint1'], [1.0, 2.0, 1.5], [[0.0]] * 3, [[]] * 3)


def test_a_new_motion_is_idle_and_holds_where_the_robot_is():
    motion = Motion(velocity_limits(1.0, 6), 0.01)
    assert not motion.moving
    q = np.full(6, 0.1)
    assert motion.heading(q) is q
    np.testing.assert_array_equal(motion.step(q, 0.0, puma().lower, puma().upper)[0], q)


@pytest.mark.parametrize('value', [None, object(), 'fast'])
def test_a_speed_that_is_neither_number_nor_list_is_refused(value):
    with pytest.raises(ValueError, match='max_joint_velocity must be a number or a list'):
        velocity_limits(value, 3)


def test_at_most_1000_speeds_are_taken():
    assert len(velocity_limits([1.0] * 1000, None)) == 1000
    with pytest.raises(ValueError, match='1001 values, more than any robot has'):
        velocity_limits([1.0] * 1001, None)


def test_whole_numbers_anywhere_are_taken_as_the_reals_they_stand_for():
    trajectory = Trajectory(puma(), ['joint1', 'joint4'], [1, 2], [[1, 0], [0, 1]],
                            [[1, 1], [0, 0]])
    np.testing.assert_allclose(trajectory.setpoint(1.5, [0, 0]),
                               hermite(1.5, 1.0, 2.0, np.array([1.0, 0.0]),
                                       np.array([0.0, 1.0]), np.ones(2), np.zeros(2)))
    np.testing.assert_allclose(trajectory.setpoint(0.5, [0, 0]),
                               hermite(0.5, 0.0, 1.0, np.zeros(2), np.array([1.0, 0.0]),
                                       np.zeros(2), np.ones(2)))
    assert trajectory.setpoint(-1.0, [0, 0]).dtype == float
    quintic = Trajectory(puma(), ['joint1'], [1, 2], [[1], [0]], [[1], [0]], [[2], [0]])
    for values in (trajectory.times, trajectory.requested, trajectory.velocities,
                   quintic.accelerations):
        assert values.dtype == float
    motion = Motion(velocity_limits(0, 6), 0.01)
    motion.follow(trajectory, 0, [0, 0, 0, 0, 0, 0])
    assert motion.start_values.dtype == float
    q, _ = motion.step([0, 0, 0, 0, 0, 0], 1.5, puma().lower, puma().upper)
    np.testing.assert_allclose(q[[0, 3]], trajectory.setpoint(1.5, [0.0, 0.0]))
    motion.set_limits([1, 2, 1, 2, 1, 2])
    assert motion.limits.dtype == float


segment_values = st.floats(-10.0, 10.0)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.01, 100.0), st.lists(segment_values, min_size=6, max_size=6),
       st.floats(0.0, 1.0))
def test_cubic_and_quintic_segments_are_scipys_hermite_polynomials(h, ends, s):
    # scipy's BPoly.from_derivatives builds the one polynomial with these end derivatives
    from scipy.interpolate import BPoly
    p0, v0, a0, p1, v1, a1 = ends
    for derivatives, sampled in (
            (([p0, v0], [p1, v1]), cubic_hermite(s, h, p0, v0, p1, v1)),
            (([p0, v0, a0], [p1, v1, a1]), quintic_hermite(s, h, p0, v0, a0, p1, v1, a1))):
        oracle = BPoly.from_derivatives([0.0, h], derivatives)
        scale = 1.0 + abs(p0) + abs(p1) + h * (abs(v0) + abs(v1)) + h * h * (abs(a0) + abs(a1))
        assert sampled[0] == pytest.approx(float(oracle(s * h)), abs=1e-9 * scale)
        assert sampled[1] == pytest.approx(float(oracle(s * h, 1)), abs=1e-9 * scale / h)


def test_a_trajectory_with_accelerations_is_quintic_and_passes_its_points():
    trajectory = Trajectory(puma(), ['joint1', 'joint2'], [1.0, 2.0],
                            [[0.5, -0.2], [1.0, 0.1]], [[0.8, 0.0], [0.0, 0.0]],
                            [[0.0, 1.0], [0.0, 0.0]])
    assert trajectory.accelerations is not None
    start = np.zeros(2)
    for t, point, velocity in ((1.0, [0.5, -0.2], [0.8, 0.0]), (2.0, [1.0, 0.1], [0.0, 0.0])):
        positions, velocities = trajectory.sample(t - 1e-12 if t == 2.0 else t, start)
        np.testing.assert_allclose(positions, point, atol=1e-9)
        np.testing.assert_allclose(velocities, velocity, atol=1e-6)
    # the velocity sampled is the time derivative of the positions sampled
    for t in (0.3, 1.4, 1.9):
        ahead = trajectory.sample(t + 1e-6, start)[0]
        behind = trajectory.sample(t - 1e-6, start)[0]
        np.testing.assert_allclose(trajectory.sample(t, start)[1], (ahead - behind) / 2e-6,
                                   atol=1e-5)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.05, 10.0), st.lists(segment_values, min_size=6, max_size=6),
       st.floats(0.02, 0.98), st.booleans())
def test_the_acceleration_is_scipys_second_derivative_of_each_segment(h, ends, s, quintic):
    from scipy.interpolate import BPoly
    p0, v0, a0, p1, v1, a1 = ends
    accelerations = [[0.0], [a1]] if quintic else None
    trajectory = Trajectory(puma(), ['joint1'], [1.0, 1.0 + h], [[p0 * 0.01], [p1 * 0.01]],
                            [[v0 * 0.01], [v1 * 0.01]], accelerations)
    derivatives = [[p0 * 0.01, v0 * 0.01] + ([0.0] if quintic else []),
                   [p1 * 0.01, v1 * 0.01] + ([a1] if quintic else [])]
    oracle = BPoly.from_derivatives([1.0, 1.0 + h], derivatives)
    t = 1.0 + s * h
    expected = float(oracle(t, 2))
    assert trajectory.acceleration(t, [0.0])[0] == pytest.approx(expected, rel=1e-7,
                                                                 abs=1e-7)
    assert trajectory.point_index(t) == 1
    assert trajectory.acceleration(1.0 + h, [0.0])[0] == 0.0  # after the last point: at rest


def test_a_linear_trajectory_has_no_acceleration_and_indexes_its_points():
    trajectory = Trajectory(puma(), ['joint1'], [1.0, 2.0], [[0.5], [1.0]], [[], []])
    for t in (0.0, 0.3, 1.0, 1.25, 1.5, 1.8):
        assert trajectory.acceleration(t, [0.0])[0] == 0.0
    assert [trajectory.point_index(t) for t in (0.0, 0.99, 1.0, 1.5, 2.0, 5.0)] == [
        0, 0, 1, 1, 1, 1]


@pytest.mark.parametrize('accelerations, words', [
    ([[0.0], [0.0, 1.0]], 'point 1: 2 accelerations for 1 joints'),
    ([[1.0], [float('nan')]], 'NaN or infinite'),
    ([[1e7], [0.0]], 'an acceleration beyond'),
    ([[0.0]], 'the points have positions, velocities or accelerations missing'),
])
def test_bad_accelerations_are_refused_with_a_reason(accelerations, words):
    with pytest.raises(TrajectoryRefused, match=words):
        Trajectory(puma(), ['joint1'], [1.0, 2.0], [[0.5], [1.0]], [[0.0], [0.0]],
                   accelerations)
    with pytest.raises(TrajectoryRefused, match='accelerations need velocities'):
        Trajectory(puma(), ['joint1'], [1.0], [[0.5]], [[]], [[1.0]])


@pytest.mark.parametrize('quintic', [False, True])
def test_every_segment_from_the_start_is_scipys_piecewise_hermite_spline(quintic):
    # BPoly.from_derivatives: the piecewise polynomial with these derivatives at each knot;
    # knot 0 is the start, at rest. Sampled at the knots too, where a segment begins.
    from scipy.interpolate import BPoly
    times = [1.0, 2.5, 3.0]
    start = [0.1, -0.2]
    positions = [[0.4, -0.1], [0.0, 0.3], [-0.3, 0.2]]
    velocities = [[0.5, -0.4], [-0.6, 0.2], [0.3, 0.7]]
    accelerations = [[1.5, -2.0], [-1.0, 2.5], [0.8, -1.2]]
    trajectory = Trajectory(puma(), ['joint1', 'joint3'], times, positions, velocities,
                            accelerations if quintic else None)
    order = 3 if quintic else 2
    # per knot: position, velocity and acceleration of each joint
    knots = np.concatenate([[[start, [0.0, 0.0], [0.0, 0.0]]],
                            np.stack([positions, velocities, accelerations], axis=1)])
    for joint in range(2):
        pieces = [BPoly.from_derivatives([t0, t1], [knots[k, :order, joint],
                                                    knots[k + 1, :order, joint]])
                  for k, (t0, t1) in enumerate(zip([0.0] + times, times))]
        for t in (0.0, 0.4, 1.0, 1.3, 2.0, 2.5, 2.7, 2.99):
            piece = next(piece for piece, t1 in zip(pieces, times) if t < t1)
            position, velocity = trajectory.sample(t, start)
            assert position[joint] == pytest.approx(float(piece(t)), abs=1e-12)
            assert velocity[joint] == pytest.approx(float(piece(t, 1)), abs=1e-11)
            assert trajectory.acceleration(t, start)[joint] == pytest.approx(
                float(piece(t, 2)), abs=1e-10)

"""Jacobian, manipulability and inverse kinematics, against Corke's toolbox and fk itself."""

import gc
import math
import weakref

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.ik import (IkSolver, into_limits, MAX_ITERATIONS, RANDOM_STATE, RESTARTS,
                             shared_start_table, solve_ik, START_SAMPLES, start_samples,
                             START_WORK, StartTable, TOLERANCE)
from dh_robot_sim.kinematics import translation
from dh_robot_sim.parameters import robot_from_parameters, robot_to_parameters
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from strategies import robots

QN = np.array([0.0, math.pi / 4, -math.pi, 0.0, math.pi / 4, 0.0])  # Corke's nominal qn
# roboticstoolbox-python 1.5, Puma560().jacob0(qn), 6 decimals
PUMA_JACOB0_QN = np.array([
    [0.15005, 0.014354, 0.319683, 0.0, 0.0, 0.0],
    [0.596303, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.596303, 0.290974, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.707107, 0.0, 1.0],
    [0.0, -1.0, -1.0, 0.0, -1.0, 0.0],
    [1.0, 0.0, 0.0, -0.707107, 0.0, 0.0]])


def random_6r(rng):
    """Return a generic 6R arm: a, d uniform in [0, 0.5] m, alpha uniform, full turns."""
    return Robot(['revolute'] * 6, [0.0] * 6, rng.uniform(0.0, 0.5, 6).tolist(),
                 rng.uniform(0.0, 0.5, 6).tolist(), rng.uniform(-math.pi, math.pi, 6).tolist(),
                 [-math.pi] * 6, [math.pi] * 6)


def pose_errors(robot, q, target):
    """Return (position error m, orientation error rad) of fk(q) against ``target``."""
    reached = robot.fk(q)
    return (float(np.linalg.norm(reached[:3, 3] - target[:3, 3])),
            float(Rotation.from_matrix(target[:3, :3].T @ reached[:3, :3]).magnitude()))


# ----------------------------------------------------------------------------- Jacobian
def test_puma560_jacobian_and_manipulability_at_qn_match_corke():
    puma = load_preset('puma560')
    np.testing.assert_allclose(puma.jacobian(QN), PUMA_JACOB0_QN, atol=5e-7)
    # Corke's toolbox manual: maniplty(p560, qn) = 0.0786 (Yoshikawa)
    assert puma.manipulability(QN) == pytest.approx(0.0786, abs=5e-5)
    assert puma.manipulability(puma.home) == pytest.approx(0.0, abs=1e-12)  # wrist singular


@settings(max_examples=80, deadline=None)
@given(robots(), st.integers(0, 2 ** 32 - 1))
def test_jacobian_is_the_derivative_of_fk(robot, seed):
    q = robot.random(np.random.default_rng(seed))
    jacobian = robot.jacobian(q)
    assert jacobian.shape == (6, robot.dof)
    step = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = step
        ahead, behind = robot.fk(q + dq), robot.fk(q - dq)
        linear = (ahead[:3, 3] - behind[:3, 3]) / (2 * step)
        skew = (ahead[:3, :3] - behind[:3, :3]) / (2 * step) @ robot.fk(q)[:3, :3].T
        angular = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
        np.testing.assert_allclose(jacobian[:3, i], linear, atol=1e-6 * (1 + robot.reach))
        np.testing.assert_allclose(jacobian[3:, i], angular, atol=1e-6)


def test_manipulability_of_a_planar_2r_arm_is_a1_a2_sin_q2():
    # Yoshikawa's classic example: w = a1 a2 |sin q2| for the planar two-link arm, from the
    # translation rows (the default for fewer than six joints).
    arm = Robot(['revolute', 'revolute'], [0.0, 0.0], [0.0, 0.0], [0.4, 0.3], [0.0, 0.0],
                [-math.pi, -math.pi], [math.pi, math.pi])
    for q2 in (0.3, 1.2, -2.0, 0.0):
        assert arm.manipulability([0.7, q2]) == pytest.approx(0.4 * 0.3 * abs(math.sin(q2)),
                                                              abs=1e-12)
    assert arm.manipulability([0.7, 0.0], axes='rotation') == pytest.approx(0.0, abs=1e-12)
    puma = load_preset('puma560')
    assert puma.manipulability(QN, axes='all') == puma.manipulability(QN)
    with pytest.raises(ValueError, match="axes must be 'all', 'translation' or 'rotation'"):
        puma.manipulability(QN, axes='xyz')


# ----------------------------------------------------------------------------- IK
@pytest.mark.parametrize('name', ['puma560', 'example3', 'stanford', 'puma560_modified', 'ur5e',
                                  'panda', 'iiwa14', 'gen3'])
def test_ik_reaches_random_reachable_poses_exactly_inside_the_limits(name):
    robot = load_preset(name)
    rng = np.random.default_rng(560)
    for _ in range(25):
        target = robot.fk(robot.random(rng))
        result = robot.ik(target)
        assert result.success, result
        assert np.all(result.q >= robot.lower) and np.all(result.q <= robot.upper)
        position_error, orientation_error = pose_errors(robot, result.q, target)
        # the README's "errors ~1e-11": the solver's tolerance, checked independently here
        assert position_error < 2e-11 and orientation_error < 2e-11
        assert result.position_error == pytest.approx(position_error, abs=1e-12)
        assert result.iterations >= 1 and result.attempts >= 1


def test_ik_on_random_6r_arms():
    rng = np.random.default_rng(6)
    for _ in range(20):
        robot = random_6r(rng)
        target = robot.fk(robot.random(rng))
        result = robot.ik(target)
        assert result.success, result
        assert max(pose_errors(robot, result.q, target)) < 1e-9


def test_ik_from_a_nearby_guess_stays_on_that_branch():
    puma = load_preset('puma560')
    q = np.radians([-60, 30, -10, -20, 90, -180])
    result = puma.ik(puma.fk(q), q0=q + 0.02)
    assert result.success
    np.testing.assert_allclose(result.q, q, atol=1e-9)
    assert result.attempts == 1


def test_ik_of_the_current_pose_takes_no_step():
    puma = load_preset('puma560')
    q = np.radians([10, 20, -30, 40, 50, 60])
    result = puma.ik(puma.fk(q), q0=q)
    assert result.success and result.iterations == 0
    np.testing.assert_array_equal(result.q, q)
    # fk(q) is the target to the bit: a residual of 0 is within a tolerance of 0
    exact = solve_ik(puma, puma.fk(q), q0=q, tolerance=0.0)
    assert (exact.success, exact.iterations, exact.attempts) == (True, 0, 1)
    assert (exact.position_error, exact.orientation_error) == (0.0, 0.0)
    np.testing.assert_array_equal(exact.q, q)


def test_a_tolerance_below_the_rounding_is_missed_yet_answered_with_the_residual():
    puma = load_preset('puma560')
    q = np.array([0.3, -0.6, -0.9, 0.4, -0.7, 0.2])
    for offset in (1e-7, 1e-3, 0.1):
        result = solve_ik(puma, puma.fk(q), q0=q + offset, tolerance=0.0, restarts=1)
        assert not result.success and result.attempts == 2
        assert max(pose_errors(puma, result.q, puma.fk(q))) < 1e-14


def test_a_closed_form_answer_stands_within_the_tolerance_asked_and_gives_way_below_it():
    puma = load_preset('puma560')
    solver = IkSolver(puma)
    rng = np.random.default_rng(2)
    position_larger = []
    for _ in range(40):
        q = puma.random(rng)
        target, q0 = puma.fk(q), q + 0.01
        exact = solver.solve(target, q0=q0)
        residuals = (exact.position_error, exact.orientation_error)
        assert exact.success and exact.iterations == 0  # the closed form, to its rounding
        position_larger.append(residuals[0] > residuals[1])
        at_residual = solver.solve(target, q0=q0, tolerance=max(residuals))
        assert at_residual.success and at_residual.iterations == 0
        np.testing.assert_array_equal(at_residual.q, exact.q)
        if min(residuals) == 0.0:
            continue
        below = solver.solve(target, q0=q0, tolerance=min(residuals), restarts=0)
        assert below.iterations > 0  # the closed form misses it: the search answers
        missed = max(below.position_error, below.orientation_error)
        assert not below.success or missed <= min(residuals)
    assert any(position_larger) and not all(position_larger)


def test_unreachable_target_fails_with_the_residual_and_stays_in_limits():
    puma = load_preset('puma560')
    target = np.eye(4)
    target[:3, 3] = (2.0, 0.0, 0.5)  # beyond the reach
    result = puma.ik(target, restarts=5)
    assert not result.success
    # no tool point is farther than the reach from frame 0 (here the world origin) ...
    assert result.position_error >= np.linalg.norm(target[:3, 3]) - puma.reach
    # ... and a position-only solve comes within 1% of the best of 100 000 samples (it is a
    # local optimum: 1.1883 m here, where the best of 400 000 samples is 1.1846 m)
    configurations = np.random.default_rng(1).uniform(puma.lower, puma.upper, (100000, 6))
    samples = puma.fk_batch(configurations)
    best_sampled = np.min(np.linalg.norm(samples[:, :3, 3] - target[:3, 3], axis=1))
    nearest = puma.ik(target, position_only=True, restarts=5)
    assert not nearest.success
    assert best_sampled * 0.99 <= nearest.position_error <= best_sampled * 1.01
    assert result.position_error == pytest.approx(pose_errors(puma, result.q, target)[0])
    assert np.all(result.q >= puma.lower) and np.all(result.q <= puma.upper)


def test_a_spent_time_budget_answers_with_the_best_configuration_so_far():
    arm = Robot(['revolute'] * 100, [0.0] * 100, [0.01] * 100, [0.02] * 100, [0.5] * 100,
                [-3.0] * 100, [3.0] * 100)
    target = np.eye(4)
    target[:3, 3] = (3.0, 0.0, 0.0)  # beyond the 2.2 m reach
    q0 = np.full(100, 0.1)
    spent = arm.ik(target, q0=q0, time_budget=0.0)
    # no step is taken once the budget is spent: the answer is the first guess, measured
    assert (spent.iterations, spent.attempts, spent.success) == (0, 1, False)
    np.testing.assert_array_equal(spent.q, q0)
    assert spent.position_error == pytest.approx(pose_errors(arm, q0, target)[0])
    unbounded = arm.ik(target, q0=q0, restarts=2)
    generous = arm.ik(target, q0=q0, restarts=2, time_budget=1e6)
    assert generous.iterations == unbounded.iterations > 0
    np.testing.assert_array_equal(generous.q, unbounded.q)
    assert unbounded.position_error < spent.position_error


def test_a_pose_beside_the_wrist_singularity_is_reached_exactly():
    # joint 5 at 2e-7 rad: joints 4 and 6 almost aligned. Found by the node's target fuzz:
    # the damped descent stalled 5e-9 m short in every attempt, and the node refused the
    # pose as unreachable; Gauss-Newton steps finish it.
    puma = load_preset('puma560')
    q = np.array([0.6981317007977318, 0.39269908169872414, -2.748893571891069,
                  0.5235987755982988, 2.0805946e-07, 0.0])
    result = puma.ik(puma.fk(q), q0=puma.home)
    assert result.success, result
    position_error, orientation_error = pose_errors(puma, result.q, puma.fk(q))
    assert position_error <= TOLERANCE and orientation_error <= TOLERANCE


def test_gauss_newton_steps_finish_a_descent_within_a_micrometre_and_count_as_iterations():
    puma = load_preset('puma560')
    q = np.array([0.3, -0.6, -0.9, 0.4, -0.7, 0.2])
    target = puma.fk(q)

    def from_off(offset, damped_steps):
        q0 = q.copy()
        q0[0] += offset
        return solve_ik(puma, target, q0=q0, max_iterations=damped_steps, restarts=0)

    # 1e-7 rad off (0.08 um): no damped step, and one Gauss-Newton step reaches it
    assert (from_off(1e-7, 0).success, from_off(1e-7, 0).iterations) == (True, 1)
    # 1e-5 rad off (8 um, past the micrometre): no damped step, so nothing is polished
    assert (from_off(1e-5, 0).success, from_off(1e-5, 0).iterations) == (False, 0)
    # one damped step brings it under the micrometre, then one Gauss-Newton step
    assert (from_off(1e-5, 1).success, from_off(1e-5, 1).iterations) == (True, 2)


def test_a_wide_arm_reaches_a_reachable_pose_exactly():
    # 100 joints, 6 rows: the step is solved in the 6 x 6 form
    arm = Robot(['revolute'] * 100, [0.0] * 100, [0.01] * 100, [0.02] * 100, [0.5] * 100,
                [-3.0] * 100, [3.0] * 100)
    target = arm.fk(arm.random(np.random.default_rng(7)))
    result = arm.ik(target, q0=arm.home)
    assert result.success
    assert max(pose_errors(arm, result.q, target)) < 1e-9


def test_a_joint_limit_can_make_a_pose_unreachable():
    # A 1R arm limited to [0, 1] rad cannot reach the point at angle 2 rad.
    arm = Robot(['revolute'], [0.5], [0.0], [1.0], [0.0], [0.0], [1.0])
    target = np.eye(4)
    target[:3, 3] = (math.cos(2.0), math.sin(2.0), 0.0)
    result = arm.ik(target)
    assert not result.success
    assert result.q[0] == pytest.approx(1.0)  # the nearest the limits allow
    assert result.position_error == pytest.approx(2 * math.sin(0.5), abs=1e-9)
    # from the limit, each step is clipped back: the descent stalls where it is, and a pose
    # 0.5 um beyond is polished by one Gauss-Newton step, which the limit clips back too
    beyond = []
    for angle in (1.1, 1.0 + 5e-7):
        target[:3, 3] = (math.cos(angle), math.sin(angle), 0.0)
        beyond.append(solve_ik(arm, target, q0=[1.0], restarts=0))
        assert not beyond[-1].success and beyond[-1].q[0] == 1.0
        assert beyond[-1].position_error == pytest.approx(2 * math.sin((angle - 1.0) / 2))
    assert 0 < beyond[0].iterations < MAX_ITERATIONS
    assert beyond[1].iterations == beyond[0].iterations + 1


def test_position_only_for_fewer_than_six_joints():
    for name in ('default', 'scara', 'cylindrical', 'example2', 'planar_3r'):
        robot = load_preset(name)
        rng = np.random.default_rng(3)
        for _ in range(10):
            target = robot.fk(robot.random(rng))
            target[:3, :3] = np.eye(3)  # an orientation the arm may not have: ignored
            result = robot.ik(target)
            assert result.success, (name, result)
            assert np.linalg.norm(robot.fk(result.q)[:3, 3] - target[:3, 3]) < 1e-9


def test_position_only_can_be_asked_of_a_six_joint_arm():
    puma = load_preset('puma560')
    target = np.eye(4)
    target[:3, 3] = puma.fk(np.radians([20, 40, -60, 0, 30, 0]))[:3, 3]
    full = puma.ik(target, restarts=3)
    position = puma.ik(target, position_only=True)
    assert position.success and position.position_error < 1e-9
    assert position.iterations <= full.iterations


def test_ik_is_deterministic_and_refuses_a_non_rigid_target():
    puma = load_preset('puma560')
    target = puma.fk(np.radians([5, 50, -100, 20, 40, 10]))
    np.testing.assert_array_equal(puma.ik(target).q, puma.ik(target).q)
    with pytest.raises(ValueError, match='not a finite 4x4 rigid transform'):
        puma.ik(2.0 * target)
    with pytest.raises(ValueError, match='rigid transform'):
        puma.ik(np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match='^ik: the target is not a finite 4x4 rigid'):
        IkSolver(puma).solve(2.0 * target, q0=puma.home)  # refused by the closed form


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-50.0, 50.0), min_size=1, max_size=8), st.data())
def test_into_limits_lands_inside_and_turns_revolute_joints_by_whole_turns(values, data):
    dof = len(values)
    lower = np.array(data.draw(st.lists(st.floats(-4.0, 0.0), min_size=dof, max_size=dof)))
    upper = lower + np.array(data.draw(st.lists(st.floats(0.0, 8.0), min_size=dof,
                                                max_size=dof)))
    revolute = np.array(data.draw(st.lists(st.booleans(), min_size=dof, max_size=dof)))
    q = np.array(values)
    limited = into_limits(q, lower, upper, revolute)
    assert np.all(limited >= lower) and np.all(limited <= upper)
    inside = (q >= lower) & (q <= upper)
    np.testing.assert_array_equal(limited[inside], q[inside])
    turned = ~inside & revolute & (upper - lower >= 2 * math.pi)
    turns = (limited[turned] - q[turned]) / (2 * math.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)


# ------------------------------------------------------------------------ start table
def brute_force_nearest(table, robot, target, count, position_only):
    """Return the table's configurations by the documented distance, nearest first."""
    poses = robot.fk_batch(table.configurations)
    distance = np.sum((poses[:, :3, 3] - target[:3, 3]) ** 2, axis=1)
    if not position_only:
        weight = (robot.reach / 4.0) ** 2
        distance += weight * (3.0 - np.einsum('ij,nij->n', target[:3, :3], poses[:, :3, :3]))
    return table.configurations[np.argsort(distance, kind='stable')[:count]]


@pytest.mark.parametrize('name', ['puma560', 'scara', 'stanford'])
def test_the_nearest_starts_are_those_of_the_documented_distance(name):
    robot = load_preset(name)
    table = StartTable(robot, samples=500)
    rng = np.random.default_rng(4)
    for _ in range(5):
        target = robot.fk(robot.random(rng))
        for count in (1, 3, 8):
            for position_only in (False, True):
                np.testing.assert_array_equal(
                    table.nearest(target, count, position_only),
                    brute_force_nearest(table, robot, target, count, position_only))
        np.testing.assert_array_equal(table.nearest(target, 4),
                                      brute_force_nearest(table, robot, target, 4, False))


def test_the_start_table_lies_inside_the_limits_and_is_the_same_each_time():
    robot = load_preset('puma560')  # joint 3 tops out at 0.785 rad: below 1
    table = StartTable(robot, samples=2000)
    assert np.all((table.configurations >= robot.lower) & (table.configurations <= robot.upper))
    assert table.configurations[:, 2].max() > 0.7
    np.testing.assert_array_equal(table.configurations, StartTable(robot, 2000).configurations)
    seeded = StartTable(robot, 50, np.random.default_rng(11)).configurations
    np.testing.assert_array_equal(seeded, np.random.default_rng(11).uniform(
        robot.lower, robot.upper, (50, 6)))


def test_a_long_arm_samples_fewer_starts_so_the_table_costs_what_a_short_ones_does():
    assert [start_samples(dof) for dof in (1, 6, 20)] == [START_SAMPLES] * 3
    assert start_samples(100) == START_WORK // 100 == 400
    n = 100
    arm = Robot(['revolute'] * n, [0.0] * n, [0.01] * n, [0.02] * n, [0.5] * n,
                [-3.0] * n, [3.0] * n)
    assert StartTable(arm).configurations.shape == (400, 100)
    assert StartTable(load_preset('puma560')).configurations.shape == (START_SAMPLES, 6)


def test_the_first_attempt_starts_from_the_nearest_start_or_else_from_home():
    robot = load_preset('puma560')
    table = StartTable(robot, samples=500)
    target = robot.fk(np.radians([30, 40, -60, 10, 20, 30]))
    for position_only in (True, False):
        first = table.nearest(target, 1, position_only)[0]
        np.testing.assert_array_equal(
            solve_ik(robot, target, position_only=position_only, starts=table, restarts=0).q,
            solve_ik(robot, target, q0=first, position_only=position_only, restarts=0).q)
    np.testing.assert_array_equal(solve_ik(robot, target, restarts=0).q,
                                  solve_ik(robot, target, q0=robot.home, restarts=0).q)


def test_iterations_and_attempts_are_counted():
    robot = load_preset('puma560')
    target = robot.fk(np.radians([30, 40, -60, 10, 20, 30]))
    reached = solve_ik(robot, target, restarts=0)
    assert reached.success and reached.attempts == 1
    assert 2 <= reached.iterations <= MAX_ITERATIONS
    far = translation(3.0, 0.0, 0.0)  # beyond the Puma's reach
    missed = solve_ik(robot, far, restarts=2)
    assert not missed.success and missed.attempts == 3
    assert 3 <= missed.iterations <= 3 * MAX_ITERATIONS
    assert isinstance(missed.orientation_error, float) and missed.orientation_error >= 0.0


def test_a_stretched_arm_pointed_at_a_target_beyond_reach_gives_up_where_it_is():
    # every step from the straight arm lands farther away: the damping grows until it quits
    arm = Robot(['revolute'] * 2, [0.0] * 2, [0.0] * 2, [1.0, 1.0], [0.0] * 2,
                [-math.pi] * 2, [math.pi] * 2)
    target = np.eye(4)
    target[:3, 3] = (5.0, 0.0, 0.0)
    result = solve_ik(arm, target, q0=[0.0, 0.0], restarts=0)
    assert not result.success and result.attempts == 1
    np.testing.assert_array_equal(result.q, [0.0, 0.0])
    assert result.position_error == pytest.approx(3.0, abs=1e-12)
    target[:3, 3] = (2.01, 0.0, 0.0)  # a centimetre beyond: it quits as soon
    near = solve_ik(arm, target, q0=[0.0, 0.0], restarts=0)
    np.testing.assert_array_equal(near.q, [0.0, 0.0])
    assert near.position_error == pytest.approx(0.01, abs=1e-12)
    assert near.iterations == result.iterations < MAX_ITERATIONS


def test_where_no_configuration_comes_closer_the_first_guess_is_kept():
    # a turntable at the origin: its tool point is the origin at every angle
    turntable = Robot(['revolute'], [0.0], [0.0], [0.0], [0.0], [-1.0], [1.0])
    result = solve_ik(turntable, translation(1.0, 0.0, 0.0), q0=[0.25], restarts=3)
    assert not result.success and result.attempts == 4  # no restart did better
    np.testing.assert_array_equal(result.q, [0.25])
    assert result.position_error == 1.0


def test_random_restarts_are_the_same_each_time_and_drawn_from_the_generator_given():
    robot = load_preset('puma560')
    far = translation(3.0, 0.0, 0.0)  # beyond the Puma's reach
    # no iterations: the answer is the best of the starts themselves, home then random ones
    first = solve_ik(robot, far, restarts=6, max_iterations=0)
    np.testing.assert_array_equal(first.q, solve_ik(robot, far, restarts=6, max_iterations=0).q)
    assert np.all((first.q >= robot.lower) & (first.q <= robot.upper))
    drawn = [solve_ik(robot, far, restarts=6, max_iterations=0,
                      rng=np.random.default_rng(seed)).q for seed in (1, 2)]
    assert not np.array_equal(drawn[0], drawn[1])
    starts = np.random.default_rng(1).uniform(robot.lower, robot.upper, (6, 6))
    assert any(np.array_equal(drawn[0], q) for q in [robot.home, *starts])


def test_into_limits_never_turns_a_prismatic_joint_nor_a_joint_already_inside():
    lower, upper = np.array([0.0, -4.6]), np.array([0.5, 4.6])
    revolute = np.array([False, True])
    # 2 pi + 0.2 less one whole turn would land inside the slide's travel: it is clipped
    np.testing.assert_array_equal(into_limits(np.array([2 * math.pi + 0.2, 3.0]), lower, upper,
                                              revolute), [0.5, 3.0])
    np.testing.assert_array_equal(into_limits(np.array([0.2, 5.0]), lower, upper, revolute),
                                  [0.2, 5.0 - 2 * math.pi])


def test_without_a_generator_the_random_restarts_are_those_of_random_state():
    robot = load_preset('puma560')
    # the target is the pose of the third random start: that start is the answer
    draws = np.random.default_rng(RANDOM_STATE).uniform(robot.lower, robot.upper, (3, 6))
    target = robot.fk(draws[2])
    result = solve_ik(robot, target, restarts=3, max_iterations=0)
    np.testing.assert_array_equal(result.q, draws[2])
    assert result.success and result.attempts == 4


def test_each_step_taken_is_one_iteration():
    robot = load_preset('puma560')
    far = robot.fk(np.radians([60, 50, -80, 40, 30, 20]))
    for steps in (1, 3):
        assert solve_ik(robot, far, restarts=0, max_iterations=steps).iterations == steps


def test_a_solution_refused_by_accept_gives_way_to_another_and_is_the_answer_when_alone():
    robot = load_preset('puma560')
    target = robot.fk(np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.1]))
    first = solve_ik(robot, target, q0=robot.home)
    assert first.success

    def elsewhere(q):
        return np.linalg.norm(q - first.q) > 1e-3
    other = solve_ik(robot, target, q0=robot.home, accept=elsewhere)
    assert other.success and elsewhere(other.q)
    np.testing.assert_allclose(robot.fk(other.q), target, atol=1e-9)
    refused = solve_ik(robot, target, q0=robot.home, accept=lambda q: False)
    assert refused.success and refused.attempts == 1 + RESTARTS  # it searched on, kept it
    np.testing.assert_allclose(refused.q, first.q, atol=1e-12)


def test_an_ik_solver_samples_its_start_table_once_and_searches_from_it():
    robot = load_preset('puma560')
    solver = IkSolver(robot)
    assert solver.robot is robot and solver.starts is None
    table = solver.prepare()
    assert solver.starts is table and solver.prepare() is table
    np.testing.assert_array_equal(table.configurations, StartTable(robot).configurations)
    target = robot.fk(np.radians([30, 40, -60, 10, 20, 30]))
    result = solver.solve(target, restarts=2)
    assert result.success and solver.starts is table
    np.testing.assert_array_equal(result.q, solve_ik(robot, target, starts=table, restarts=2).q)
    lazy = IkSolver(robot)
    np.testing.assert_array_equal(lazy.solve(target, restarts=2).q, result.q)
    assert lazy.starts is not None
    given = IkSolver(robot, StartTable(robot, samples=50))
    assert given.prepare().configurations.shape == (50, 6)


def test_robot_ik_shares_one_table_beside_the_robot_and_drops_it_with_the_robot():
    robot = load_preset('scara')
    assert shared_start_table(robot, sample=False) is None
    target = robot.fk(robot.random(np.random.default_rng(8)))
    result = robot.ik(target)
    table = shared_start_table(robot, sample=False)
    assert table is not None and shared_start_table(robot) is table
    np.testing.assert_array_equal(result.q, IkSolver(robot).solve(target).q)
    alive = weakref.ref(robot)
    twin = load_preset('scara')  # equal, yet a robot of its own: a table of its own
    assert twin == robot and shared_start_table(twin, sample=False) is None
    twin_table = shared_start_table(twin)
    assert twin_table is not table and shared_start_table(robot, sample=False) is table
    assert shared_start_table(twin, sample=False) is twin_table
    kept = weakref.ref(table)
    del robot, result, table
    gc.collect()
    assert alive() is None  # the shared table does not keep its robot alive
    assert kept() is None  # and goes with it
    assert shared_start_table(twin, sample=False) is twin_table


def test_of_two_solutions_equally_near_the_guess_the_one_listed_first_is_the_answer():
    # joint 6 free over two turns: a target with it at pi is as near -pi as +pi from 0
    table = robot_to_parameters(load_preset('puma560'))
    table['joint_min'], table['joint_max'] = [-2 * math.pi] * 6, [2 * math.pi] * 6
    robot = robot_from_parameters(table)
    q = np.radians([20.0, 30.0, -60.0, 10.0, 40.0, 180.0])
    guess = np.append(q[:5], 0.0)
    listed = [row for row in robot.ik_all(robot.fk(q)).q
              if np.allclose(row[:5], q[:5], rtol=0.0, atol=1e-9)]
    assert [row[5] for row in listed] == [-math.pi, math.pi]
    answer = robot.ik(robot.fk(q), q0=guess)
    assert answer.success and answer.iterations == 0
    np.testing.assert_array_equal(answer.q, listed[0])

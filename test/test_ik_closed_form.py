"""Every closed-form IK solution: complete, exact, branch by branch, against the toolbox."""

import gc
import math
import weakref

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.ik_closed_form import (closed_form, family, SPHERICAL_WRIST,
                                         THREE_PARALLEL)
from dh_robot_sim.kinematics import xyz_rpy_to_transform
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.optimize import brentq

SPHERICAL = ['puma560', 'puma560_modified', 'stanford']
PARALLEL = ['example3', 'ur3e', 'ur5e', 'ur10e', 'ur16e', 'ur3', 'ur5', 'ur10']
COVERED = SPHERICAL + PARALLEL
EXACT = 1e-12  # m and rad
SAMPLES = 1000  # per preset here; bench/ik.py counts 10,000


def turn_gaps(robot, solutions, q):
    """Return |solution - q| per row, whole turns of revolute joints taken out (rad / m)."""
    gaps = solutions - q
    gaps = np.where(robot.is_revolute, np.mod(gaps + math.pi, 2 * math.pi) - math.pi, gaps)
    return np.abs(gaps).max(axis=1)


def pose_errors(robot, qs, target):
    """Return the largest position (m) and orientation (rad) errors of the rows of ``qs``."""
    reached = robot.fk_batch(qs)
    position = np.linalg.norm(reached[:, :3, 3] - target[:3, 3], axis=1)
    relative = np.einsum('ji,njk->nik', target[:3, :3], reached[:, :3, :3])
    cosine = np.clip((np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    skew = np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] - relative[:, 2, 0],
                     relative[:, 1, 0] - relative[:, 0, 1]], axis=1)
    angle = np.arctan2(0.5 * np.linalg.norm(skew, axis=1), cosine)
    return float(position.max()), float(angle.max())


def assert_complete(robot, q, tolerance=1e-9):
    """Assert that ik_all(fk(q)) holds q up to whole turns, every row exact and inside."""
    target = robot.fk(q)
    found = robot.ik_all(target)
    assert len(found) >= 1 and found.reason == '', found
    assert turn_gaps(robot, found.q, q).min() <= tolerance, (q, found.q)
    assert max(pose_errors(robot, found.q, target)) <= EXACT
    assert np.all(found.q >= robot.lower) and np.all(found.q <= robot.upper)
    return found


# ----------------------------------------------------------------------------- structure
@pytest.mark.parametrize('name', COVERED)
def test_the_classic_arms_are_recognised_from_their_tables(name):
    assert family(load_preset(name)) == (SPHERICAL_WRIST if name in SPHERICAL
                                         else THREE_PARALLEL)


@pytest.mark.parametrize('name', ['default', 'scara', 'planar_3r', 'panda', 'gen3', 'iiwa14'])
def test_a_table_without_a_closed_form_gets_none(name):
    robot = load_preset(name)
    assert family(robot) is None
    assert robot.ik_all(robot.fk(robot.home)) is None


def test_a_generic_6r_arm_gets_none_and_ik_still_solves_it():
    rng = np.random.default_rng(6)
    arm = Robot(['revolute'] * 6, [0.0] * 6, rng.uniform(0.0, 0.5, 6).tolist(),
                rng.uniform(0.0, 0.5, 6).tolist(), rng.uniform(-math.pi, math.pi, 6).tolist(),
                [-math.pi] * 6, [math.pi] * 6)
    target = arm.fk(arm.random(rng))
    assert arm.ik_all(target) is None
    result = arm.ik(target, q0=arm.home)
    assert result.success and result.iterations >= 1


def test_the_structure_is_found_once_per_robot_and_dropped_with_it():
    robot = load_preset('ur5e')
    solver = closed_form(robot)
    assert solver is not None and closed_form(robot) is solver
    assert closed_form(load_preset('ur5e')) is not solver  # equal, yet a robot of its own
    alive = weakref.ref(robot)
    del robot, solver
    gc.collect()
    assert alive() is None


# ----------------------------------------------------------------------------- completeness
@pytest.mark.parametrize('name', COVERED)
def test_every_configuration_is_among_the_solutions_of_its_pose(name):
    robot = load_preset(name)
    rng = np.random.default_rng(2026)
    counts = set()
    for q in rng.uniform(robot.lower, robot.upper, (SAMPLES, 6)):
        counts.add(assert_complete(robot, q).found)
    assert max(counts) == 8  # the eight branches of a generic pose, limits aside


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(['puma560', 'ur5e', 'stanford']), st.sampled_from(['standard',
                                                                          'modified']),
       st.lists(st.floats(-1.0, 1.0, allow_subnormal=False), min_size=12, max_size=12),
       st.lists(st.floats(-3.0, 3.0, allow_subnormal=False), min_size=6, max_size=6),
       st.integers(0, 2 ** 32 - 1))
def test_base_tool_offsets_and_either_convention_keep_the_closed_form(
        name, convention, placement, offsets, seed):
    table = load_preset(name)
    offsets = np.where(table.is_revolute, offsets, 0.0)
    if convention == 'standard':
        theta, d, a, alpha = table.theta, table.d, table.a, table.alpha
    else:  # the same arm in modified D-H: a and alpha move down one row, the last to a tool
        theta, d = table.theta, table.d
        a, alpha = np.r_[0.0, table.a[:-1]], np.r_[0.0, table.alpha[:-1]]
    revolute = table.is_revolute
    theta = np.where(revolute, np.clip(theta + offsets, table.lower + offsets,
                                       table.upper + offsets), theta)
    robot = Robot(list(table.joint_types), theta, d, a, alpha, table.lower, table.upper,
                  convention=convention, joint_offset=offsets,
                  base=xyz_rpy_to_transform(placement[:3], placement[3:6]),
                  tool=xyz_rpy_to_transform(placement[6:9], placement[9:]))
    assert family(robot) == family(table)
    assert_complete(robot, robot.random(np.random.default_rng(seed)))


def test_the_turns_that_fit_the_limits_are_solutions_of_their_own():
    ur5e = load_preset('ur5e')
    q = np.radians([30, -60, 90, -120, 45, 10])
    found = assert_complete(ur5e, q)
    # joints of +-360 deg: q and q -/+ 360 deg each; the elbow of +-180 deg: one value
    assert found.found == 8 and len(found) == 8 * 2 ** 5
    first = found.q[turn_gaps(ur5e, found.q, q) < 1e-9]
    assert len(first) == 2 ** 5 and len({b.config for q_, b in found}) == 8


# ----------------------------------------------------------------------------- branches
def test_the_puma_set_equals_the_toolbox_ikine_a_over_its_eight_configurations():
    rtb = pytest.importorskip('roboticstoolbox')
    toolbox = rtb.models.DH.Puma560()
    puma = load_preset('puma560')
    free = Robot(list(puma.joint_types), puma.theta, puma.d, puma.a, puma.alpha,
                 [-2 * math.pi] * 6, [2 * math.pi] * 6)
    rng = np.random.default_rng(8)
    for q in rng.uniform(puma.lower, puma.upper, (50, 6)):
        target = puma.fk(q)
        shifted = target.copy()
        shifted[2, 3] += toolbox.links[0].d  # the toolbox's Puma stands on its pedestal
        found = free.ik_all(target)
        theirs = {}
        for config in ('lun', 'luf', 'ldn', 'ldf', 'run', 'ruf', 'rdn', 'rdf'):
            solution = toolbox.ikine_a(shifted, config=config)
            assert solution.success
            theirs[config] = np.asarray(solution.q)
        for config, q_theirs in theirs.items():
            gaps = turn_gaps(free, found.q, q_theirs)
            assert gaps.min() < 1e-9
            assert found.branches[int(np.argmin(gaps))].config == config
        assert found.found == 8


def test_branch_words_and_letters():
    puma = load_preset('puma560')
    q = np.radians([-60, 30, -10, -20, 90, -180])
    found = puma.ik_all(puma.fk(q))
    branch = found.branches[int(np.argmin(turn_gaps(puma, found.q, q)))]
    # q5 = +90 deg: flipped, as the toolbox's ikine_a names the Puma's wrist
    assert (branch.shoulder, branch.elbow, branch.wrist) == ('right', 'down', 'flip')
    assert branch.config == 'rdf' and str(branch) == 'right, down, flip'
    assert not branch.degenerate
    assert found.found == 8 and {b.config for b in found.branches} == {'ldn', 'rdn', 'rdf'}
    assert repr(found) == 'Solutions(4 inside the limits of 8, spherical wrist)'  # joint 6: twice


def test_the_wrist_straight_gives_a_representative_marked_degenerate():
    puma = load_preset('puma560')
    q = np.radians([20, 40, -60, 30, 0, 50])
    target = puma.fk(q)
    found = puma.ik_all(target)
    assert max(pose_errors(puma, found.q, target)) <= EXACT
    straight = [b for b in found.branches if 'wrist' in b.degenerate]
    assert straight and 'degenerate: wrist' in str(straight[0])
    # q4 + q6 is what the pose fixes: the representative has q4 = 0 (or a turn of it)
    rows = [k for k, b in enumerate(found.branches) if b.config[:2] == 'rd']
    assert any(np.isclose(found.q[k][3] + found.q[k][5], q[3] + q[5]) or
               np.isclose(abs(found.q[k][3] + found.q[k][5] - q[3] - q[5]), 2 * math.pi)
               for k in rows)


def test_the_shoulder_over_the_base_gives_a_representative_marked_degenerate():
    # the Puma without its shoulder offset, the wrist centre on the axis of joint 1
    puma = load_preset('puma560')
    d = puma.d.copy()
    d[2] = 0.0
    arm = Robot(list(puma.joint_types), puma.theta, d, puma.a, puma.alpha, puma.lower,
                puma.upper)
    q = np.array([0.3, 1.2, 0.0, 0.2, 0.5, 0.1])

    def reach(q3):  # the wrist centre's distance from the axis of joint 1, signed
        centre = arm.frames(np.r_[q[:2], q3, q[3:]])[4][:3, 3]
        return centre[0] * math.cos(q[0]) + centre[1] * math.sin(q[0])
    grid = np.linspace(-math.pi, math.pi, 73)
    k = next(k for k in range(72) if reach(grid[k]) * reach(grid[k + 1]) < 0.0)
    q[2] = brentq(reach, grid[k], grid[k + 1], xtol=1e-15)
    assert np.linalg.norm(arm.frames(q)[4][:2, 3]) < 1e-12
    target = arm.fk(q)
    found = arm.ik_all(target)
    assert len(found) >= 1
    assert max(pose_errors(arm, found.q, target)) <= 1e-9
    assert any('shoulder' in b.degenerate for b in found.branches)


# ----------------------------------------------------------------------------- refusals
def test_a_pose_out_of_reach_is_an_empty_set_with_its_distance():
    puma = load_preset('puma560')
    # the tool is the wrist centre and the shoulder the origin: the reach is a sphere
    longest = math.hypot(0.4318 + math.hypot(0.0203, 0.4318), 0.15005)
    for x in (1.5, 2.0):
        target = np.eye(4)
        target[:3, 3] = (x, 0.0, 0.0)
        found = puma.ik_all(target)
        assert len(found) == 0 and found.found == 0 and found.q.shape == (0, 6)
        assert found.distance == pytest.approx(x - longest, abs=1e-12)
        assert found.reason.startswith('out of reach')
    ur5e = load_preset('ur5e')
    target = np.eye(4)
    target[:3, 3] = (0.0, 0.0, 0.3)  # on the axis of joint 1: within d4 of it
    found = ur5e.ik_all(target)
    assert len(found) == 0 and found.distance > 0.0 and 'axis of joint 1' in found.reason


def test_solutions_all_outside_the_limits_say_so():
    puma = load_preset('puma560')
    tight = Robot(list(puma.joint_types), puma.theta, puma.d, puma.a, puma.alpha,
                  [-0.1] * 6, [0.1] * 6)
    found = tight.ik_all(puma.fk(np.radians([90, 30, -10, -20, 90, -180])))
    assert len(found) == 0 and found.found == 8 and found.distance == 0.0
    assert found.reason == 'outside the limits: 8 solutions, none inside'


@pytest.mark.parametrize('target, words', [
    (2.0 * np.eye(4), 'rotation is not orthonormal'),
    (np.full((4, 4), np.nan), 'NaN or inf'),
    (np.diag([1.0, 1.0, 1.0, math.inf]), 'NaN or inf'),
    (np.eye(3), 'shape (3, 3)'),
    (np.diag([1.0, 1.0, -1.0, 1.0]), 'det +1'),
    (np.r_[np.eye(4)[:3], [[0.0, 0.0, 1.0, 1.0]]], 'last row'),
    ([['a'] * 4] * 4, 'not numbers'),
])
def test_a_target_that_is_not_a_rigid_transform_is_refused_with_the_reason(target, words):
    with pytest.raises(ValueError, match='not a finite 4x4 rigid transform') as refusal:
        load_preset('puma560').ik_all(target)
    assert words in str(refusal.value) and str(refusal.value).startswith('ik_all:')


# ----------------------------------------------------------------------------- ik
def test_ik_from_q0_is_the_nearest_solution_and_keeps_its_branch_along_a_path():
    ur5e = load_preset('ur5e')
    q = np.radians([10, -100, 80, -70, -90, 20])
    for step in range(40):
        target = ur5e.fk(np.radians([10 + step, -100 + step, 80 - step, -70, -90, 20]))
        result = ur5e.ik(target, q0=q)
        assert result.success and (result.iterations, result.attempts) == (0, 1)
        assert result.position_error <= EXACT and result.orientation_error <= EXACT
        assert np.abs(result.q - q).max() < math.radians(2.0)  # one degree a step: no flip
        found = ur5e.ik_all(target)
        nearest = found.q[np.argmin(((found.q - q) ** 2).sum(axis=1))]
        np.testing.assert_allclose(result.q, nearest, atol=1e-12)
        q = result.q


def test_ik_of_a_solution_returns_q0_itself_and_accept_picks_the_next_nearest():
    puma = load_preset('puma560')
    q = np.radians([10, 20, -30, 40, 50, 60])
    result = puma.ik(puma.fk(q), q0=q)
    np.testing.assert_array_equal(result.q, q)
    other = puma.ik(puma.fk(q), q0=q, accept=lambda x: np.abs(x - q).max() > 1e-6)
    assert other.success and np.abs(other.q - q).max() > 1e-6
    refused = puma.ik(puma.fk(q), q0=q, accept=lambda x: False)
    np.testing.assert_array_equal(refused.q, q)


def test_ik_falls_back_to_the_search_when_the_closed_form_has_nothing_inside():
    puma = load_preset('puma560')
    target = np.eye(4)
    target[:3, 3] = (2.0, 0.0, 0.5)
    result = puma.ik(target, q0=puma.home, restarts=2)
    assert not result.success and result.iterations >= 1
    with pytest.raises(ValueError, match='not a finite 4x4 rigid transform'):
        puma.ik(np.full((4, 4), np.nan), q0=puma.home)

"""
dh_sim_node in process: joint_commands and target_pose, over real DDS to a probe.

A command is applied, clamped into the limits or refused whole, saying why in a throttled
warning; with max_joint_velocity it is stepped toward; a target pose is solved for, or
refused. The fuzzed cases drive the callbacks of one node with hypothesis.
"""

import math
import time

from dh_robot_sim import load_preset
from dh_robot_sim.ros import node as node_module
from dh_robot_sim.ros.conversions import matrix_to_pose, pose_to_matrix
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from ros_harness import (any_float, assert_sane, joint_name, next_states, pose_message, PUMA_NAMES,
                         QN, spin_until_logged)
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros


def test_named_partial_and_unnamed_commands(sim):
    node, probe = sim(preset='puma560')
    state = probe.command_and_wait(['joint2', 'joint5'], [0.5, -0.25])
    expected = np.array([0.0, 0.5, 0.0, 0.0, -0.25, 0.0])
    np.testing.assert_allclose(state.position, expected)
    assert list(state.name) == [f'joint{i}' for i in range(1, 7)]
    q = np.radians([-60, 30, -10, -20, 90, -180])
    state = probe.command_and_wait([], q)
    np.testing.assert_allclose(state.position, q)
    # pose and transform come from the same callback, for the same q
    assert probe.spin_until(lambda: len(probe.transforms) and np.allclose(
        np.reshape(probe.transforms[-1].data, (4, 4)), load_preset('puma560').fk(q)))
    np.testing.assert_allclose(pose_to_matrix(probe.poses[-1].pose), load_preset('puma560').fk(q),
                               atol=1e-9)
    assert probe.poses[-1].header.frame_id == 'world'
    layout = probe.transforms[-1].layout.dim
    assert [(d.label, d.size, d.stride) for d in layout] == [('rows', 4, 16), ('cols', 4, 4)]


def test_out_of_limit_values_are_clamped_with_a_warning(sim, capfd):
    node, probe = sim(preset='puma560')
    state = probe.command_and_wait(['joint1'], [4.0])
    assert state.position[0] == pytest.approx(math.radians(160))
    err = capfd.readouterr().err
    assert 'joint1' in err and 'clamped' in err
    assert f'{4.0 - math.radians(160):.6g}' in err


def test_unknown_names_are_skipped_and_named(sim, capfd):
    node, probe = sim(preset='puma560')
    state = probe.command_and_wait(['elbow_typo', 'joint3'], [1.0, -0.5])
    np.testing.assert_allclose(state.position, [0, 0, -0.5, 0, 0, 0])
    assert 'elbow_typo' in capfd.readouterr().err


@pytest.mark.parametrize('names, positions, words', [
    ([], [], 'empty'),
    (['joint1'], [float('nan')], 'nan'),
    ([], [0.0, 0.0, float('inf'), 0.0, 0.0, 0.0], 'inf'),
    (['joint1', 'joint2'], [0.1], '2 names but 1 positions'),
    (['joint1', 'joint1'], [0.1, 0.2], 'more than once: joint1'),
    ([], [0.1, 0.2], '2 positions without names, expected 6'),
    (['nobody'], [0.3], "no known joint among 'nobody'"),
])
def test_bad_commands_move_nothing_and_say_why(sim, capfd, names, positions, words):
    node, probe = sim(preset='puma560')
    probe.command_and_wait(['joint4'], [0.3])
    before = node.q.copy()
    count = len(probe.states)
    probe.send(names, positions)
    # commands are applied in order: once the next one shows, the bad one was handled
    state = probe.command_and_wait(['joint4'], [0.4])  # still alive and obeying
    assert state.position[3] == pytest.approx(0.4)
    assert all(np.allclose(s.position, before) for s in probe.states[count:-1])
    assert words in capfd.readouterr().err


def test_a_burst_of_commands_is_applied_in_order_in_one_wake_up(sim):
    node, probe = sim(preset='planar_3r')
    states = []
    probe.node.create_subscription(JointState, 'joint_states',
                                   lambda state: states.append(state.position[0]), 200)
    assert probe.spin_until(lambda: node._state.joint_states.get_subscription_count() >= 2)
    burst = [round(0.01 * k, 2) for k in range(1, 61)]  # more than rclpy's usual depth of 10
    # a reader of our own beside the node's, in a context the test does not spin with it
    witness_context = rclpy.Context()
    rclpy.init(context=witness_context)
    witness = rclpy.create_node('witness', context=witness_context)
    seen = []
    witness.create_subscription(JointState, 'joint_commands', seen.append, 200)
    executor = rclpy.executors.SingleThreadedExecutor(context=witness_context)
    executor.add_node(witness)
    # a writer that keeps the whole burst: one of depth 10 may overwrite unacknowledged ones
    commands = probe.node.create_publisher(JointState, 'joint_commands', len(burst))
    try:
        deadline = time.monotonic() + 10.0
        while commands.get_subscription_count() < 2 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for value in burst:
            commands.publish(JointState(name=['joint1'], position=[value]))
        while len(seen) < len(burst) and time.monotonic() < deadline + 20.0:
            executor.spin_once(timeout_sec=0.05)
        assert len(seen) == len(burst)
        time.sleep(0.2)  # DDS has delivered to every reader by now; a margin for the other
    finally:
        executor.shutdown()
        witness.destroy_node()
        rclpy.try_shutdown(context=witness_context)
    node._on_command(JointState(name=['joint1'], position=[0.0]))
    assert node.q[0] == burst[-1]  # one callback took the whole queue
    assert probe.spin_until(lambda: burst[-1] in states)
    applied = [value for value in states if value in burst]
    assert applied == burst  # each one applied and published, in order


def test_warnings_are_throttled_by_kind_so_one_never_hides_another(sim, capfd):
    node, probe = sim(preset='puma560')
    for position in (10.0, 11.0, 12.0):  # clamped, three times within the second
        node.command(['joint1'], [position], 'joint_commands')
    node.command(['nobody', 'joint2'], [0.0, 0.1], 'joint_commands')
    node.command(['joint1', 'joint1'], [0.0, 0.1], 'joint_commands')
    probe.spin_for(0.2)
    logged = capfd.readouterr().err
    assert logged.count('joint_commands clamped to the limits: joint1') == 1
    assert logged.count('joint_commands: skipped unknown joint(s) nobody') == 1
    assert logged.count('joint_commands refused: ') == 1


def test_a_warning_about_100000_unknown_names_is_one_short_line(sim, capfd):
    node, probe = sim(preset='puma560')
    names = [f'nobody_{k}' for k in range(100000)] + ['joint2']
    node._on_command(JointState(name=names, position=[0.0] * 100000 + [0.3]))
    assert node.q[1] == 0.3
    err = capfd.readouterr().err
    warning = next(line for line in err.splitlines() if 'skipped unknown joint' in line)
    assert len(warning) < 500 and 'more)' in warning  # cut, saying how much was left out


def test_max_joint_velocity_moves_toward_commands_at_that_speed(sim):
    node, probe = sim(preset='puma560', max_joint_velocity=[1.0, 0.5, 0.0, 0.0, 0.0, 0.0])
    probe.spin_until(lambda: probe.states)
    probe.states.clear()
    probe.send(['joint1', 'joint2', 'joint3'], [0.6, -0.2, 0.3])
    assert probe.spin_until(lambda: probe.states and np.allclose(
        probe.states[-1].position[:3], [0.6, -0.2, 0.3]), timeout=10.0)
    moving = [s for s in probe.states if not np.allclose(s.position[:2], 0.0)]
    times = np.array([s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec for s in moving])
    positions = np.array([s.position for s in moving])
    assert len(moving) > 20  # published along the way, at about sim_rate
    assert times[-1] - times[0] > 0.5  # 0.6 rad at 1 rad/s, 0.2 at 0.5 rad/s: never faster
    # Over any span, no faster than the limit. A stamp is taken after its step, by a delay
    # the machine's load sets, so allow 50 ms of it per span; the exact per-step law is
    # tested on Motion itself (test_motion.py).
    for lag in (1, 10):
        travel = np.abs(positions[lag:, :2] - positions[:-lag, :2])
        allowed = (times[lag:] - times[:-lag] + 0.05)[:, None] * np.array([1.0, 0.5])
        assert np.all(travel <= allowed * 1.05)
    assert positions[0, 2] == pytest.approx(0.3)  # 0 = instantaneous


def test_with_speed_limits_a_partial_command_applies_to_the_target(sim):
    node, probe = sim(preset='puma560', max_joint_velocity=0.5)
    node._on_command(JointState(name=['joint1'], position=[0.3]))
    np.testing.assert_array_equal(node.q, np.zeros(6))  # not there yet: it steps
    node._on_command(JointState(name=['joint2'], position=[0.2]))
    # joint1 goes on
    np.testing.assert_array_equal(node.simulator.motion.goal, [0.3, 0.2, 0, 0, 0, 0])
    assert probe.spin_until(lambda: probe.states and np.allclose(
        probe.states[-1].position, [0.3, 0.2, 0, 0, 0, 0]), timeout=60.0)


def test_target_pose_moves_the_end_effector_there(sim):
    node, probe = sim(preset='puma560')
    puma = load_preset('puma560')
    goal = np.radians([-60, 30, -10, -20, 90, -180])
    probe.spin_until(lambda: probe.states)
    probe.targets.publish(pose_message(puma.fk(goal)))
    assert probe.spin_until(lambda: probe.states and np.allclose(
        puma.fk(probe.states[-1].position), puma.fk(goal), atol=1e-9))
    q = np.array(probe.states[-1].position)
    assert np.all(q >= puma.lower) and np.all(q <= puma.upper)
    assert probe.spin_until(lambda: np.allclose(
        pose_to_matrix(probe.poses[-1].pose), puma.fk(goal), atol=1e-6))


def test_target_pose_in_a_planar_arm_matches_the_position(sim):
    node, probe = sim(preset='planar_3r')
    probe.spin_until(lambda: probe.states)
    target = np.eye(4)
    target[:3, 3] = (0.3, 0.5, 0.0)
    probe.targets.publish(pose_message(target, frame_id=''))
    assert probe.spin_until(lambda: probe.poses and np.allclose(
        [probe.poses[-1].pose.position.x, probe.poses[-1].pose.position.y], [0.3, 0.5],
        atol=1e-9))


@pytest.mark.parametrize('frame, position, words', [
    ('world', (3.0, 0.0, 0.5), 'target_pose unreachable, the robot stays where it is: residual'),
    ('map', (0.3, 0.1, 0.2), "target_pose refused: frame 'map' is not frame_id 'world'"),
    ('world', (math.nan, 0.0, 0.0), 'target_pose refused: a NaN'),
])
def test_bad_target_poses_leave_the_robot_where_it_is(sim, capfd, frame, position, words):
    node, probe = sim(preset='puma560')
    start = probe.command_and_wait([], QN).position
    target = np.eye(4)
    target[:3, 3] = position
    probe.targets.publish(pose_message(target, frame))
    spin_until_logged(probe, capfd, words)
    assert all(np.allclose(s.position, start) for s in next_states(probe, 2))


def test_the_ik_start_table_is_sampled_after_set_not_by_the_first_target_pose(sim):
    node, probe = sim(preset='puma560')
    node.set_parameters([Parameter('preset', value='stanford')])
    assert probe.call('set').success
    # sampled in a turn of its own after ~/set, with no target_pose asked for
    solver = node.simulator.ik_solver
    assert solver.robot is node.robot
    assert probe.spin_until(lambda: solver.starts is not None)
    starts = solver.starts
    goal = node.robot.random(np.random.default_rng(5))
    target = PoseStamped()
    target.header.frame_id = 'world'
    target.pose = matrix_to_pose(node.robot.fk(goal))
    probe.targets.publish(target)
    assert probe.spin_until(lambda: np.allclose(node.robot.fk(node.q), node.robot.fk(goal),
                                                atol=1e-6))
    assert solver.starts is starts  # the same table, reused


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(PUMA_NAMES), min_size=1, max_size=6, unique=True), st.data())
def test_fuzzed_good_joint_commands_move_exactly_the_named_joints(fuzz_node, names, data):
    values = data.draw(st.lists(st.floats(-10.0, 10.0), min_size=len(names),
                                max_size=len(names)))
    before = fuzz_node.q.copy()
    fuzz_node._on_command(JointState(name=names, position=values))
    expected = before.copy()
    for name, value in zip(names, values):  # by hand: put in, clip to that joint's limits
        i = PUMA_NAMES.index(name)
        expected[i] = min(max(value, fuzz_node.robot.lower[i]), fuzz_node.robot.upper[i])
    np.testing.assert_array_equal(fuzz_node.q, expected)
    assert_sane(fuzz_node)


@settings(max_examples=200, deadline=None)
@given(st.lists(joint_name, max_size=8), st.lists(any_float, max_size=8))
def test_fuzzed_joint_commands_are_applied_or_refused_never_worse(fuzz_node, names, positions):
    before = fuzz_node.q.copy()
    fuzz_node._on_command(JointState(name=names, position=positions))
    assert_sane(fuzz_node)
    unknown_only = names and not set(names) & set(PUMA_NAMES)
    if unknown_only or any(not math.isfinite(v) for v in positions) or not positions:
        np.testing.assert_array_equal(fuzz_node.q, before)  # refused whole


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-0.98, 0.98), min_size=6, max_size=6), st.sampled_from(['', 'world']))
def test_fuzzed_reachable_target_poses_are_reached_exactly(fuzz_node, fractions, frame):
    # inside the limits: for a pose whose only configurations lie on joint limits the IK
    # may stall short of it (a known weakness of the numerical search)
    robot = fuzz_node.robot
    q = robot.lower + (np.array(fractions) + 1.0) / 2.0 * (robot.upper - robot.lower)
    target = robot.fk(q)  # reachable by construction
    # Without the 40 ms budget (its own promise, tested in test_ik): near the limits some
    # reachable poses take 25 to 41 ms of CPU here (26 to 32 attempts), more on a busy
    # machine, and the node then refuses them as unreachable.
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(node_module, 'IK_TIME_BUDGET', None)
        fuzz_node._on_target_pose(pose_message(target, frame))
    assert_sane(fuzz_node)
    reached = robot.fk(fuzz_node.q)
    np.testing.assert_allclose(reached[:3, 3], target[:3, 3], atol=1e-9)
    np.testing.assert_allclose(reached[:3, :3], target[:3, :3], atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(any_float, min_size=7, max_size=7), st.sampled_from(['', 'world', 'map']))
def test_fuzzed_target_poses_move_exactly_or_not_at_all(fuzz_node, values, frame):
    before = fuzz_node.q.copy()
    message = PoseStamped()
    message.header.frame_id = frame
    p, o = message.pose.position, message.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = values
    fuzz_node._on_target_pose(message)
    assert_sane(fuzz_node)
    if not np.array_equal(fuzz_node.q, before):
        reached = fuzz_node.robot.fk(fuzz_node.q)[:3, 3]
        np.testing.assert_allclose(reached, values[:3], atol=1e-9)

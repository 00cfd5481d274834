"""
dh_sim_node in process: the joint_trajectory topic, over real DDS to a probe.

A trajectory is followed in time from its header stamp, replaced by the next, stopped by an
empty one or by any other command, and refused before it is unpacked when it is too large.
The fuzzed cases hand one node's trajectory thread anything hypothesis draws.
"""

import math
import re
import time

from builtin_interfaces.msg import Duration
from dh_robot_sim.motion import MAX_TRAJECTORY_BYTES
from dh_robot_sim.ros import conversions as conversions_module
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from ros_harness import (any_float, assert_sane, joint_name, next_states, pose_message, PUMA_NAMES,
                         spin_until_logged, take_trajectory, trajectory_message)
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

pytestmark = pytest.mark.ros


def test_joint_trajectory_is_followed_in_time(sim):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    probe.states.clear()
    sent = time.monotonic()
    probe.trajectories.publish(trajectory_message(['joint2', 'joint1'], [
        (0.4, [0.2, -0.4], []), (0.8, [0.4, 0.4], [])]))
    assert probe.spin_until(lambda: probe.states and np.allclose(
        probe.states[-1].position[:2], [0.4, 0.4]), timeout=10.0)
    assert time.monotonic() - sent > 0.7
    states = np.array([s.position for s in probe.states])
    # it passed through point 0 (joint1 -0.4, joint2 0.2) on its way
    assert np.min(states[:, 0]) == pytest.approx(-0.4, abs=0.05)
    assert np.max(np.abs(states[:, 2:])) == 0.0  # the other joints hold


def test_a_new_trajectory_replaces_the_old_and_an_empty_one_stops(sim):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    probe.trajectories.publish(trajectory_message(['joint1'], [(5.0, [1.0], [])]))
    assert probe.spin_until(lambda: probe.states[-1].position[0] > 0.05)
    probe.trajectories.publish(trajectory_message(['joint1'], [(0.3, [-0.2], [0.0])]))
    assert probe.spin_until(lambda: np.isclose(probe.states[-1].position[0], -0.2))
    assert all(np.isclose(s.position[0], -0.2) for s in next_states(probe, 3))  # it ended
    probe.trajectories.publish(trajectory_message(['joint1'], [(5.0, [1.0], [])]))
    assert probe.spin_until(lambda: probe.states[-1].position[0] > 0.0)
    probe.trajectories.publish(trajectory_message(['joint1'], []))
    assert probe.spin_until(lambda: node._motion_timer is None)  # stopped
    held = node.q[0]
    assert all(s.position[0] == held for s in next_states(probe, 3)) and held < 0.5


def test_malformed_trajectory_is_refused_and_nothing_moves(sim, capfd):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    probe.trajectories.publish(trajectory_message(['joint1', 'wrist'], [(1.0, [0.5, 0.5], [])]))
    spin_until_logged(probe, capfd, 'joint_trajectory refused: unknown joint(s) wrist')
    assert all(np.allclose(s.position, 0.0) for s in next_states(probe, 2))


def test_a_trajectory_of_too_many_points_is_refused_before_it_is_unpacked(sim, capfd,
                                                                          monkeypatch):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    unpacked = []
    real = conversions_module.deserialize_message
    monkeypatch.setattr(conversions_module, 'deserialize_message',
                        lambda *args: unpacked.append(1) or real(*args))
    # 2001 empty points: far under the byte bound, so only the count can refuse it
    many = trajectory_message(['joint1'], [(k + 1.0, [], []) for k in range(2001)])
    assert len(serialize_message(many)) < MAX_TRAJECTORY_BYTES
    logged = []

    def refused():  # sent again until heard: a reader just matched may miss the first
        if not len(logged) % 20:
            probe.trajectories.publish(many)
        logged.append(capfd.readouterr().err)
        return ('joint_trajectory refused: 2,001 points, more than the 2,000 a trajectory '
                'may have') in ''.join(logged)
    assert probe.spin_until(refused, 20.0)
    assert unpacked == []
    probe.trajectories.publish(trajectory_message(['joint1'], [(0.2, [0.5], [])]))
    assert probe.spin_until(lambda: probe.states[-1].position[0] == 0.5)
    assert unpacked == [1]


def test_an_oversized_trajectory_is_refused_before_it_is_unpacked(sim, capfd):
    node, probe = sim(preset='puma560')
    points = MAX_TRAJECTORY_BYTES // (8 * 6) + 1  # past the byte bound on positions alone
    message = trajectory_message(PUMA_NAMES, [(1.0 + k, [0.1] * 6, []) for k in range(points)])
    probe.trajectories.publish(message)
    logged = spin_until_logged(probe, capfd, 'joint_trajectory refused: ')
    size = re.search(r'refused: ([\d,]+) bytes, more than the ([\d,]+) a trajectory', logged)
    assert int(size[1].replace(',', '')) > MAX_TRAJECTORY_BYTES
    assert int(size[2].replace(',', '')) == MAX_TRAJECTORY_BYTES
    probe.spin_for(0.3)
    assert np.all(np.array(probe.states[-1].position) == 0.0)  # nothing moved


@pytest.mark.parametrize('interrupt', ['command', 'home', 'target'])
def test_any_command_cancels_a_running_trajectory(sim, interrupt):
    node, probe = sim(preset='puma560')
    take_trajectory(node, serialize_message(
        trajectory_message(['joint1'], [(30.0, [1.0], [])])))
    assert node.simulator.motion.trajectory is not None
    if interrupt == 'command':
        node._on_command(JointState(name=['joint3'], position=[0.2]))
    elif interrupt == 'home':
        assert probe.call('home').success
    else:
        node._on_target_pose(pose_message(node.robot.fk(np.full(6, 0.1))))
    assert node.simulator.motion.trajectory is None
    position = node.q[0]
    # a state published before the interruption may still be on its way: from the first
    # one at the new position on, joint1 stays
    assert probe.spin_until(lambda: probe.states and probe.states[-1].position[0] == position)
    assert all(s.position[0] == position for s in next_states(probe, 3))


def test_trajectory_timing_follows_the_header_stamp(sim):
    node, probe = sim(preset='puma560')
    now = node.get_clock().now().nanoseconds * 1e-9
    message = trajectory_message(['joint1'], [(0.5, [0.8], [])])
    message.header.stamp.sec, message.header.stamp.nanosec = int(now) + 3, 250_000_000
    take_trajectory(node, serialize_message(message))
    assert node.simulator.motion.start == pytest.approx(int(now) + 3.25, abs=1e-9)
    motion, robot = node.simulator.motion, node.robot
    q, done = motion.step(node.q, int(now) + 3.0, robot.lower, robot.upper)
    assert q[0] == 0.0 and not done  # before its stamp it holds
    q, done = motion.step(q, int(now) + 3.5, robot.lower, robot.upper)
    assert q[0] == pytest.approx(0.4)  # half way, a quarter second after the stamp
    take_trajectory(node, serialize_message(trajectory_message(['joint1'], [(0.5, [0.8], [])])))
    assert abs(node.simulator.motion.start - node.get_clock().now().nanoseconds * 1e-9) < 5.0


@st.composite
def good_trajectories(draw):
    """
    Draw a trajectory that must be taken, as (names, points).

    Known names once each, increasing times (some from 0 s), finite positions (some past the
    limits), and velocities on every point or none.
    """
    names = draw(st.lists(st.sampled_from(PUMA_NAMES), min_size=1, max_size=6, unique=True))
    gaps = draw(st.lists(st.floats(0.01, 2.0), min_size=1, max_size=5))
    first = draw(st.sampled_from([0.0, 0.05, 0.5]))
    times = [first + sum(gaps[:k]) for k in range(len(gaps))]
    cubic = draw(st.booleans())
    points = []
    for t in times:
        positions = draw(st.lists(st.floats(-6.0, 6.0), min_size=len(names),
                                  max_size=len(names)))
        velocities = draw(st.lists(st.floats(-3.0, 3.0), min_size=len(names),
                                   max_size=len(names))) if cubic else []
        points.append((t, positions, velocities))
    return names, points


@settings(max_examples=150, deadline=None)
@given(good_trajectories())
def test_fuzzed_good_trajectories_are_taken_and_end_at_the_clamped_last_point(
        fuzz_node, trajectory):
    names, points = trajectory
    fuzz_node.simulator.motion.stop()
    take_trajectory(fuzz_node, serialize_message(trajectory_message(names, points)))
    taken = fuzz_node.simulator.motion.trajectory
    assert taken is not None  # every one of these is valid
    robot = fuzz_node.robot
    start = fuzz_node.simulator.motion.start
    q = fuzz_node.q
    for elapsed in list(np.linspace(0.0, taken.duration, 7)) + [taken.duration + 0.01]:
        q, done = fuzz_node.simulator.motion.step(q, start + elapsed, robot.lower, robot.upper)
        assert np.all(np.isfinite(q)) and np.all(q >= robot.lower) and np.all(q <= robot.upper)
    indices = [PUMA_NAMES.index(n) for n in names]
    last = np.clip(points[-1][1], robot.lower[indices], robot.upper[indices])
    np.testing.assert_allclose(q[indices], last, atol=1e-12)
    assert done
    if fuzz_node._motion_timer is not None:
        fuzz_node.destroy_timer(fuzz_node._motion_timer)
        fuzz_node._motion_timer = None


@settings(max_examples=150, deadline=None)
@given(st.lists(joint_name, max_size=4),
       st.lists(st.tuples(any_float, st.lists(any_float, max_size=4),
                          st.lists(any_float, max_size=4)), max_size=4))
def test_fuzzed_trajectories_are_taken_or_refused(fuzz_node, names, points):
    message = JointTrajectory(joint_names=names)
    for seconds, positions, velocities in points:
        finite = seconds if math.isfinite(seconds) else 0.0
        whole = int(max(-2 ** 31, min(2 ** 31 - 1, math.floor(finite))))
        message.points.append(JointTrajectoryPoint(
            positions=positions, velocities=velocities,
            time_from_start=Duration(sec=whole, nanosec=int((finite - math.floor(finite)) * 1e9)
                                     % 10 ** 9)))
    take_trajectory(fuzz_node, serialize_message(message))
    if fuzz_node.simulator.motion.trajectory is not None:
        trajectory = fuzz_node.simulator.motion.trajectory
        assert np.all(np.isfinite(trajectory.positions))
        for elapsed in (0.0, 0.5 * trajectory.duration, trajectory.duration + 1.0):
            values = trajectory.setpoint(elapsed, fuzz_node.q[trajectory.joints])
            assert np.all(np.isfinite(values))
        fuzz_node._on_motion_timer()
    fuzz_node.simulator.motion.stop()
    assert_sane(fuzz_node)

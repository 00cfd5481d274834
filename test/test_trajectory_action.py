"""FollowJointTrajectory against a dh_sim_node process, driven as MoveIt drives a controller."""

import math
import random

from action_msgs.msg import GoalStatus
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance, JointTrajectoryControllerState
from dh_robot_sim import load_preset
import numpy as np
import pytest
from ros_harness import Cdr, duration, FollowClient
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

pytestmark = pytest.mark.ros

PUMA = load_preset('puma560')
Result = FollowJointTrajectory.Result


def goal_of(names, points, **fields):
    """Return a Goal of ``points``: (time s, positions, velocities, accelerations) each."""
    goal = FollowJointTrajectory.Goal(**fields)
    goal.trajectory.joint_names = list(names)
    goal.trajectory.points = [
        JointTrajectoryPoint(positions=list(p), velocities=list(v), accelerations=list(a),
                             time_from_start=duration(t)) for t, p, v, a in points]
    return goal


class MoveItLike(FollowClient):
    """A client as moveit_simple_controller_manager is, and a reader of controller_state."""

    def __init__(self, context):
        super().__init__(context, 'moveit_like')
        self.states = []
        self.node.create_subscription(JointTrajectoryControllerState,
                                      'joint_trajectory_controller/controller_state',
                                      self.states.append, 10)

    def reaches(self, q):
        """Return whether joint_states reach ``q`` (to 1e-9): a result and a state come apart."""
        return self.probe.spin_until(lambda: self.probe.states and np.allclose(
            self.probe.states[-1].position, q, rtol=0.0, atol=1e-9))


FOLLOWER = MoveItLike  # conftest's follower, the module's one client


@pytest.fixture
def moveit(follower):
    """Yield the MoveItLike client, with the node at home and its defaults put back."""
    client = follower
    client.probe.reset(max_joint_velocity=0.0, allow_partial_joints_goal=False,
                       goal_tolerance=0.01, path_tolerance=0.0, goal_time_tolerance=0.0)
    client.feedback.clear()
    client.states.clear()
    client.probe.send([], PUMA.home)
    assert client.probe.spin_until(lambda: client.probe.states and np.array_equal(
        client.probe.states[-1].position, PUMA.home))
    return client


def shuffled(q, seed):
    """Return the Puma's joint names and ``q`` in a shuffled order."""
    order = list(range(PUMA.dof))
    random.Random(seed).shuffle(order)
    return [PUMA.joint_names[i] for i in order], np.asarray(q)[order]


def test_a_goal_in_a_shuffled_order_with_velocities_and_accelerations_is_followed(moveit):
    q1, q2 = np.radians([20, -30, 40, 10, -20, 30]), np.radians([40, -10, 10, -30, 20, 90])
    names, p1 = shuffled(q1, 1)
    _, p2 = shuffled(q2, 1)
    zeros = [0.0] * PUMA.dof
    goal = goal_of(names, [(0.5, p1, (p2 - p1) / 1.0, zeros), (1.5, p2, zeros, zeros)])
    status, result = moveit.run(goal)
    assert (status, result.error_code) == (GoalStatus.STATUS_SUCCEEDED, Result.SUCCESSFUL), \
        result.error_string
    assert moveit.reaches(q2)
    # feedback in the goal's order; with no speed limit the robot is where it is wanted
    assert moveit.feedback and all(f.joint_names == names for f in moveit.feedback)
    errors = np.array([f.error.positions for f in moveit.feedback])
    assert np.abs(errors).max() == 0.0
    assert len(moveit.feedback) >= 10  # 20 Hz over 1.5 s, on a loaded machine
    assert moveit.states and moveit.states[-1].joint_names == list(PUMA.joint_names)


def test_a_single_point_is_a_goal_and_a_future_stamp_starts_then(moveit):
    q = np.radians([0, -45, 45, 0, 30, 0])
    goal = goal_of(PUMA.joint_names, [(0.0, q, [], [])])
    now = moveit.node.get_clock().now().nanoseconds * 1e-9
    goal.trajectory.header.stamp = duration(now + 1.0)  # sec and nanosec alike
    handle = moveit.send(goal)
    moveit.probe.spin_for(0.5)
    np.testing.assert_allclose(moveit.probe.states[-1].position, PUMA.home, atol=1e-12)
    status, result = moveit.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    assert moveit.reaches(q)


def test_a_goal_clamped_into_the_limits_misses_its_tolerance_by_the_clamp(moveit):
    q = np.array(PUMA.home, dtype=float)
    q[1] = PUMA.upper[1] + 0.2  # joint2 beyond its upper limit
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.2, q, [], [])]))
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == Result.GOAL_TOLERANCE_VIOLATED
    assert 'joint2: position off by 0.2' in result.error_string


def test_a_robot_held_back_by_its_speed_limit_violates_the_path_tolerance(moveit):
    assert moveit.probe.set_parameters(max_joint_velocity=0.2)[0].successful
    q = np.array(PUMA.home, dtype=float)
    q[0] += 1.0  # 1 rad in 0.5 s: ten times the limit
    tolerance = JointTolerance(name='joint1', position=0.05)
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.5, q, [], [])],
                                        path_tolerance=[tolerance]))
    assert (status, result.error_code) == (GoalStatus.STATUS_ABORTED,
                                           Result.PATH_TOLERANCE_VIOLATED)
    assert result.error_string.startswith('path tolerance violated: joint1: position off by')
    moveit.probe.spin_for(0.2)  # the state of the step that stopped it may come after
    held = moveit.probe.states[-1].position[0]
    moveit.probe.spin_for(0.3)
    assert moveit.probe.states[-1].position[0] == held < PUMA.home[0] + 1.0  # it holds


def test_with_a_speed_limit_and_no_path_tolerance_the_goal_is_reached_late(moveit):
    assert moveit.probe.set_parameters(max_joint_velocity=1.0)[0].successful
    q = np.array(PUMA.home, dtype=float)
    q[0] += 0.5  # 0.5 s at the limit, asked for in 0.1 s
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.1, q, [], [])]))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    assert moveit.probe.set_parameters(goal_time_tolerance=0.1)[0].successful
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.1, PUMA.home, [], [])]))
    assert result.error_code == Result.GOAL_TOLERANCE_VIOLATED
    assert 'after the last point: joint1' in result.error_string


def test_a_cancel_holds_the_robot_and_the_goal_is_canceled(moveit):
    q = np.array(PUMA.home, dtype=float)
    q[0] += 1.0
    handle = moveit.send(goal_of(PUMA.joint_names, [(3.0, q, [], [])]))
    assert moveit.probe.spin_until(lambda: moveit.probe.states[-1].position[0] > 0.1)
    cancel = handle.cancel_goal_async()
    assert moveit.probe.spin_until(cancel.done)
    status, _ = moveit.result(handle)
    assert status == GoalStatus.STATUS_CANCELED
    moveit.probe.spin_for(0.2)
    held = moveit.probe.states[-1].position[0]
    assert held < 1.0
    moveit.probe.spin_for(0.3)
    assert moveit.probe.states[-1].position[0] == held


def test_a_new_goal_preempts_the_running_one_whose_client_is_told(moveit):
    q = np.array(PUMA.home, dtype=float)
    q[0] += 1.0
    first = moveit.send(goal_of(PUMA.joint_names, [(3.0, q, [], [])]))
    second = moveit.send(goal_of(PUMA.joint_names, [(0.3, PUMA.home, [], [])]))
    status, result = moveit.result(first)
    assert (status, result.error_code) == (GoalStatus.STATUS_ABORTED, Result.INVALID_GOAL)
    assert 'preempted' in result.error_string
    assert moveit.result(second)[0] == GoalStatus.STATUS_SUCCEEDED


@pytest.mark.parametrize('what', ['joint_commands', 'home', 'joint_trajectory'])
def test_another_command_during_a_goal_aborts_it_naming_what_took_over(moveit, what):
    q = np.array(PUMA.home, dtype=float)
    q[0] += 1.0
    handle = moveit.send(goal_of(PUMA.joint_names, [(3.0, q, [], [])]))
    assert moveit.probe.spin_until(lambda: moveit.probe.states[-1].position[0] > 0.05)
    if what == 'joint_commands':
        moveit.probe.commands.publish(JointState(name=['joint2'], position=[0.1]))
    elif what == 'home':
        assert moveit.probe.call('home').success
    else:
        trajectory = JointTrajectory(joint_names=['joint3'], points=[JointTrajectoryPoint(
            positions=[0.2], time_from_start=duration(0.1))])
        moveit.probe.trajectories.publish(trajectory)
    status, result = moveit.result(handle)
    assert (status, result.error_code) == (GoalStatus.STATUS_ABORTED, Result.INVALID_GOAL)
    assert what.replace('home', '~/home') in result.error_string
    assert 'took over' in result.error_string


@pytest.mark.parametrize('names, points, code, words', [
    (['joint1', 'jointX'], [(1.0, [0.0, 0.0], [], [])], Result.INVALID_JOINTS, 'jointX'),
    (['joint1'], [(1.0, [0.0], [], [])], Result.INVALID_JOINTS, 'joint2, joint3'),
    (list(PUMA.joint_names[:5]) + ['joint1'], [(1.0, [0.0] * 6, [], [])], Result.INVALID_JOINTS,
     'named twice'),
    (PUMA.joint_names, [(1.0, [0.0] * 5, [], [])], Result.INVALID_GOAL, '5 positions'),
    (PUMA.joint_names, [(1.0, [math.nan] * 6, [], [])], Result.INVALID_GOAL, 'NaN'),
    (PUMA.joint_names, [(1.0, [0.0] * 6, [], []), (0.5, [0.1] * 6, [], [])],
     Result.INVALID_GOAL, 'not after point 0'),
    (PUMA.joint_names, [], Result.INVALID_GOAL, 'no points'),
])
def test_a_bad_goal_is_aborted_with_the_reason(moveit, names, points, code, words):
    status, result = moveit.run(goal_of(names, points))
    assert (status, result.error_code) == (GoalStatus.STATUS_ABORTED, code)
    assert words in result.error_string
    np.testing.assert_allclose(moveit.probe.states[-1].position, PUMA.home, atol=1e-12)


@pytest.mark.parametrize('tolerance, words', [
    (JointTolerance(name='joint1', position=math.nan), 'path_tolerance position of joint1'),
    (JointTolerance(name='joint1', position=-2.0), 'or -1 (no check)'),
    (JointTolerance(name='jointX', position=0.1), "names 'jointX'"),
])
def test_a_bad_tolerance_is_aborted_with_the_reason(moveit, tolerance, words):
    goal = goal_of(PUMA.joint_names, [(0.2, PUMA.home, [], [])], path_tolerance=[tolerance])
    status, result = moveit.run(goal)
    assert result.error_code == Result.INVALID_GOAL and words in result.error_string


def test_a_partial_goal_is_taken_once_allowed_and_the_other_joints_hold(moveit):
    assert moveit.probe.set_parameters(allow_partial_joints_goal=True)[0].successful
    status, result = moveit.run(goal_of(['joint3'], [(0.2, [0.5], [], [])]))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    expected = np.array(PUMA.home, dtype=float)
    expected[2] = 0.5
    assert moveit.reaches(expected)


def test_the_controllers_joint_trajectory_topic_moves_the_robot(moveit):
    publisher = moveit.node.create_publisher(JointTrajectory,
                                             'joint_trajectory_controller/joint_trajectory', 10)
    assert moveit.probe.spin_until(lambda: publisher.get_subscription_count() > 0)
    assert moveit.probe.spin_until(
        lambda: moveit.node.count_publishers('joint_trajectory_controller/controller_state'))
    moveit.states.clear()
    publisher.publish(JointTrajectory(joint_names=['joint4'], points=[JointTrajectoryPoint(
        positions=[0.3], time_from_start=duration(0.5))]))
    assert moveit.probe.spin_until(lambda: moveit.probe.states[-1].position[3] == 0.3)
    # controller_state runs with it, as JTC's does: the reference leads to 0.3
    references = [state.reference.positions[3] for state in moveit.states]
    assert len(references) >= 10 and 0.0 < references[len(references) // 2] < 0.3


@pytest.mark.parametrize('topic', ['joint_trajectory',
                                   'joint_trajectory_controller/joint_trajectory'])
def test_bytes_that_do_not_unpack_are_refused_and_goals_and_trajectories_go_on(
        moveit, puma, topic):
    """28 bytes that count one point, then end: they once ended the trajectory thread."""
    publisher = moveit.node.create_publisher(JointTrajectory, topic, 10)
    assert moveit.probe.spin_until(lambda: publisher.get_subscription_count() > 0)
    publisher.publish(bytes(Cdr().put('i', 0).put('I', 0).string('').put('I', 0, 1).data))
    assert moveit.probe.spin_until(lambda: 'joint_trajectory refused: not a trajectory_msgs/'
                                   'JointTrajectory' in puma.stderr()), puma.stderr()[-2000:]
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.2, [0.1] * 6, [], [])]))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    publisher.publish(JointTrajectory(joint_names=['joint4'], points=[JointTrajectoryPoint(
        positions=[0.3], time_from_start=duration(0.2))]))
    assert moveit.probe.spin_until(lambda: moveit.probe.states[-1].position[3] == 0.3)
    assert 'Traceback' not in puma.stderr()

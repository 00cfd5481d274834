"""FollowJointTrajectory against a dh_sim_node process, driven as MoveIt drives a controller."""

import math
import random

from action_msgs.msg import GoalStatus
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance, JointTrajectoryControllerState
from dh_robot_sim import load_preset
from dh_robot_sim.ros.conversions import stamp_seconds
import numpy as np
import pytest
from ros_harness import Cdr, controller_parameters, duration, FollowClient, goal_of
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

pytestmark = pytest.mark.ros

PUMA = load_preset('puma560')
CONTROLLER = 'joint_trajectory_controller'
Result = FollowJointTrajectory.Result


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
    client.probe.reset(max_joint_velocity=0.0)
    assert all(result.successful for result in client.probe.set_parameters(
        node_name=CONTROLLER, allow_partial_joints_goal=False,
        allow_nonzero_velocity_at_trajectory_end=False, **{
            'constraints.goal_time': 0.0, 'constraints.stopped_velocity_tolerance': 0.01},
        **{f'constraints.{joint}.{kind}': 0.0 for joint in PUMA.joint_names
           for kind in ('trajectory', 'goal')}))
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
    # feedback of every controller joint in its order, as JTC sends it; with no speed limit
    # the robot is where it is wanted
    assert moveit.feedback and all(f.joint_names == list(PUMA.joint_names)
                                   for f in moveit.feedback)
    errors = np.array([f.error.positions for f in moveit.feedback])
    assert np.abs(errors).max() == 0.0
    assert len(moveit.feedback) >= 10  # 20 Hz over 1.5 s, on a loaded machine
    since = [stamp_seconds(f.desired.time_from_start) for f in moveit.feedback]
    assert since == sorted(since) and 0.0 <= since[0] and since[-1] <= 1.5 + 1e-9
    # the quintic's second derivative: the acceleration halfway along the second segment
    halfway = min(moveit.feedback, key=lambda f: abs(
        stamp_seconds(f.desired.time_from_start) - 1.0))
    t = stamp_seconds(halfway.desired.time_from_start)
    expected = quintic_acceleration(t - 0.5, 1.0, q1, q2 - q1, q2)
    np.testing.assert_allclose(halfway.desired.accelerations, expected, rtol=0.0, atol=1e-6)
    if hasattr(halfway, 'index'):  # Kilted's: the point being followed
        assert halfway.index == 1
    assert moveit.states and moveit.states[-1].joint_names == list(PUMA.joint_names)


def quintic_acceleration(t, h, p0, v0, p1):
    """Return the acceleration at ``t`` of the quintic from (p0, v0, 0) to (p1, 0, 0) in h s."""
    # the quintic through those ends, solved for its coefficients, differentiated twice
    powers = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                       [1, h, h ** 2, h ** 3, h ** 4, h ** 5],
                       [0, 1, 2 * h, 3 * h ** 2, 4 * h ** 3, 5 * h ** 4],
                       [0, 0, 2, 6 * h, 12 * h ** 2, 20 * h ** 3]])
    ends = np.array([p0, v0, np.zeros_like(p0), p1, np.zeros_like(p0), np.zeros_like(p0)])
    c = np.linalg.solve(powers, ends)
    return 2 * c[2] + 6 * c[3] * t + 12 * c[4] * t ** 2 + 20 * c[5] * t ** 3


def test_a_single_point_is_a_goal_and_a_future_stamp_moves_at_once_to_arrive_then(moveit):
    # as JTC: from where the arm is when the goal comes, to the point at stamp + its time
    q = np.radians([0, -45, 45, 0, 30, 0])
    goal = goal_of(PUMA.joint_names, [(0.0, q, [], [])])
    now = moveit.node.get_clock().now().nanoseconds * 1e-9
    goal.trajectory.header.stamp = duration(now + 1.0)  # sec and nanosec alike
    handle = moveit.send(goal)
    moveit.probe.spin_for(0.5)
    halfway = np.array(moveit.probe.states[-1].position)
    assert np.all(np.abs(halfway - PUMA.home) > 0.05 * np.abs(q - PUMA.home) - 1e-12)
    assert np.all(np.abs(halfway - PUMA.home) <= np.abs(q - PUMA.home) + 1e-12)
    assert not np.allclose(halfway, q, atol=1e-3)
    status, result = moveit.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    assert moveit.reaches(q)
    assert moveit.node.get_clock().now().nanoseconds * 1e-9 >= now + 1.0


def test_a_trajectory_stamped_so_that_it_ends_in_the_past_is_rejected(moveit, puma):
    goal = goal_of(PUMA.joint_names, [(0.5, [0.1] * 6, [], [])])
    now = moveit.node.get_clock().now().nanoseconds * 1e-9
    goal.trajectory.header.stamp = duration(now - 2.0)
    assert_rejected(moveit, puma, goal, 'it ends in the past')


def assert_rejected(moveit, puma, goal, words):
    """Assert that ``goal`` is rejected, the reason logged, and the robot still at home."""
    moveit.probe.spin_for(1.05)  # the line of a rejection before it went out in this second
    assert moveit.rejects(goal)
    assert moveit.probe.spin_until(lambda: 'FollowJointTrajectory goal rejected' in
                                   puma.stderr() and words in puma.stderr()), puma.stderr()[-800:]
    np.testing.assert_allclose(moveit.probe.states[-1].position, PUMA.home, atol=1e-12)


def test_a_goal_clamped_into_the_limits_misses_its_tolerance_by_the_clamp(moveit):
    assert moveit.probe.set_parameters(node_name=CONTROLLER, **{
        'constraints.joint2.goal': 0.01})[0].successful
    q = np.array(PUMA.home, dtype=float)
    q[1] = PUMA.upper[1] + 0.2  # joint2 beyond its upper limit
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.2, q, [], [])]))
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == Result.GOAL_TOLERANCE_VIOLATED
    assert 'joint2: position off by 0.2' in result.error_string


def test_with_no_goal_constraint_a_clamped_goal_succeeds_as_jtcs_default_does(moveit):
    q = np.array(PUMA.home, dtype=float)
    q[1] = PUMA.upper[1] + 0.2
    status, result = moveit.run(goal_of(PUMA.joint_names, [(0.2, q, [], [])]))
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string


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
    assert moveit.probe.set_parameters(node_name=CONTROLLER, **{'constraints.goal_time': 0.1,
                                       'constraints.joint1.goal': 0.01})[0].successful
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


@pytest.mark.parametrize('names, points, words', [
    (['joint1', 'jointX'], [(1.0, [0.0, 0.0], [], [])], 'jointX'),
    (['joint1'], [(1.0, [0.0], [], [])], 'joint2, joint3'),
    (list(PUMA.joint_names[:5]) + ['joint1'], [(1.0, [0.0] * 6, [], [])], 'named twice'),
    (PUMA.joint_names, [(1.0, [0.0] * 5, [], [])], '5 positions'),
    (PUMA.joint_names, [(1.0, [math.nan] * 6, [], [])], 'NaN'),
    (PUMA.joint_names, [(1.0, [0.0] * 6, [], []), (0.5, [0.1] * 6, [], [])], 'not after point 0'),
    (PUMA.joint_names, [], 'no points'),
])
def test_a_bad_goal_is_rejected_with_the_reason_logged(moveit, puma, names, points, words):
    assert_rejected(moveit, puma, goal_of(names, points), words)


def test_a_bad_goal_while_a_good_one_runs_is_rejected_and_the_good_one_goes_on(moveit, puma):
    good = moveit.send(goal_of(PUMA.joint_names, [(1.0, [0.3] * 6, [], [])]))
    moveit.probe.spin_for(0.2)
    assert moveit.rejects(goal_of(['joint1', 'jointX'], [(1.0, [0.0, 0.0], [], [])]))
    status, result = moveit.result(good)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    assert moveit.reaches([0.3] * 6)


@pytest.mark.parametrize('velocities, effort, words', [
    ([0.1] + [0.0] * 5, [], 'its last point has a velocity for joint1'),
    ([], [1.0] * 6, 'effort given'),
])
def test_a_last_point_that_moves_or_an_effort_is_rejected_as_jtc_does(moveit, puma, velocities,
                                                                      effort, words):
    goal = goal_of(PUMA.joint_names, [(0.5, [0.1] * 6, velocities, [])])
    goal.trajectory.points[-1].effort = effort
    assert_rejected(moveit, puma, goal, words)


def test_a_last_point_that_moves_is_taken_once_allowed(moveit):
    assert moveit.probe.set_parameters(node_name=CONTROLLER, **{
        'allow_nonzero_velocity_at_trajectory_end': True})[0].successful
    goal = goal_of(PUMA.joint_names, [(0.5, [0.1] * 6, [0.1] + [0.0] * 5, [])])
    status, result = moveit.run(goal)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string


@pytest.mark.parametrize('tolerance, words', [
    (JointTolerance(name='joint1', position=math.nan), 'path_tolerance position of joint1'),
    (JointTolerance(name='joint1', position=-2.0), 'or -1 (no check)'),
    (JointTolerance(name='jointX', position=0.1), "names 'jointX'"),
])
def test_a_bad_tolerance_is_replaced_by_the_defaults_with_a_warning(moveit, puma, tolerance,
                                                                    words):
    goal = goal_of(PUMA.joint_names, [(0.2, [0.1] * 6, [], [])], path_tolerance=[tolerance])
    moveit.probe.spin_for(1.05)  # the line of the one before went out in this second
    status, result = moveit.run(goal)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    assert moveit.probe.spin_until(lambda: 'FollowJointTrajectory tolerances ignored' in
                                   puma.stderr() and words in puma.stderr())
    assert "the controller's defaults are used" in puma.stderr()


def test_a_partial_goal_is_taken_once_allowed_and_the_other_joints_hold(moveit):
    assert moveit.probe.set_parameters(node_name=CONTROLLER, allow_partial_joints_goal=True)[
        0].successful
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
    publisher.publish(every_joint_but_joint4_home(0.3, 0.5))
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
    publisher.publish(every_joint_but_joint4_home(0.3, 0.2))
    assert moveit.probe.spin_until(lambda: moveit.probe.states[-1].position[3] == 0.3)
    assert 'Traceback' not in puma.stderr()


def every_joint_but_joint4_home(joint4, seconds):
    """Return a JointTrajectory of one point: every joint at home, joint4 at ``joint4``."""
    positions = list(PUMA.home)
    positions[3] = joint4
    return JointTrajectory(joint_names=list(PUMA.joint_names), points=[JointTrajectoryPoint(
        positions=positions, time_from_start=duration(seconds))])


def test_the_controllers_topic_refuses_what_jtc_refuses_and_the_nodes_own_takes_it(
        moveit, puma):
    controllers = moveit.node.create_publisher(
        JointTrajectory, 'joint_trajectory_controller/joint_trajectory', 10)
    own = moveit.node.create_publisher(JointTrajectory, 'joint_trajectory', 10)
    assert moveit.probe.spin_until(lambda: controllers.get_subscription_count() > 0
                                   and own.get_subscription_count() > 0)
    partial = JointTrajectory(joint_names=['joint4'], points=[JointTrajectoryPoint(
        positions=[0.3], time_from_start=duration(0.2))])
    controllers.publish(partial)
    assert moveit.probe.spin_until(lambda: 'joint_trajectory_controller/joint_trajectory '
                                   'refused: joint(s) joint1' in puma.stderr())
    moveit.probe.spin_for(0.4)
    np.testing.assert_array_equal(moveit.probe.states[-1].position, PUMA.home)
    own.publish(partial)  # the node's own topic takes a partial trajectory, as it always has
    assert moveit.probe.spin_until(lambda: moveit.probe.states[-1].position[3] == 0.3)


def test_the_controllers_parameters_are_on_its_own_node_as_jtcs_are(moveit):
    values = controller_parameters(moveit.probe)
    assert values['joints'] == list(PUMA.joint_names)
    assert values['command_interfaces'] == ['position']
    assert values['state_interfaces'] == ['position', 'velocity']
    assert values['action_monitor_rate'] == 20.0
    assert values['constraints.stopped_velocity_tolerance'] == 0.01
    assert {f'constraints.{j}.goal' for j in PUMA.joint_names} <= set(values)
    dh_sim_node = controller_parameters(moveit.probe, node_name='dh_sim_node')
    assert 'controller_name' in dh_sim_node and 'goal_tolerance' not in dh_sim_node
    for name, value, words in (('joints', ['joint1'], 'read-only'),
                               ('constraints.joint1.goal', -0.5, 'a tolerance is from 0'),
                               ('action_monitor_rate', 50.0, 'read-only')):
        result, = moveit.probe.set_parameters(node_name=CONTROLLER, **{name: value})
        assert not result.successful and words in result.reason, result.reason


def test_a_set_robot_gives_the_controller_its_joints_and_their_constraints(sim):
    node, probe = sim(namespace='/other', preset='default')  # beside the module's Puma
    controller = 'other/' + CONTROLLER
    assert controller_parameters(probe, ['joints'], controller)['joints'] == [
        'joint1', 'joint2', 'joint3']
    assert probe.set_parameters(preset='ur5')[0].successful
    assert probe.call('set').success
    ur5 = load_preset('ur5')
    assert 'joint1' not in ur5.joint_names
    values = controller_parameters(probe, node_name=controller)
    assert values['joints'] == list(ur5.joint_names)
    assert {f'constraints.{j}.trajectory' for j in ur5.joint_names} <= set(values)
    assert not any(name.startswith('constraints.joint1.') for name in values)


def test_controller_state_goes_out_at_the_update_rate_at_rest_too(moveit):
    moveit.states.clear()
    moveit.probe.spin_for(1.0)
    assert len(moveit.states) >= 50  # 100 Hz (sim_rate), on a loaded machine
    last = moveit.states[-1]
    np.testing.assert_array_equal(last.reference.positions, PUMA.home)
    np.testing.assert_array_equal(last.error.positions, [0.0] * PUMA.dof)


def query_state(client, at):
    """Return the controller's query_state answer for ``at`` (s on the node's clock)."""
    from control_msgs.srv import QueryTrajectoryState
    service = client.node.create_client(QueryTrajectoryState, f'{CONTROLLER}/query_state')
    assert client.probe.spin_until(service.service_is_ready, 20.0)
    future = service.call_async(QueryTrajectoryState.Request(time=duration(at)))
    assert client.probe.spin_until(future.done, 10.0)
    client.node.destroy_client(service)
    return future.result()


def test_query_state_samples_the_goal_being_followed_and_refuses_outside_it(moveit):
    now = moveit.node.get_clock().now().nanoseconds * 1e-9
    at_rest = query_state(moveit, now)
    assert not at_rest.success and at_rest.message == 'no trajectory is being followed'
    assert list(at_rest.name) == list(PUMA.joint_names)
    np.testing.assert_array_equal(at_rest.position, PUMA.home)
    np.testing.assert_array_equal(at_rest.velocity, [0.0] * PUMA.dof)
    # stamped, so that the segment between the two points lies at known times on the clock
    q1, q2 = np.radians([10, -20, 30, 0, 20, 0]), np.radians([30, -40, 40, 20, 40, 60])
    goal = goal_of(PUMA.joint_names, [(1.0, q1, [], []), (3.0, q2, [], [])])
    stamp = now + 0.5
    goal.trajectory.header.stamp = duration(stamp)
    handle = moveit.send(goal)
    assert moveit.probe.spin_until(lambda: moveit.probe.states and not np.allclose(
        moveit.probe.states[-1].position, PUMA.home))
    between = query_state(moveit, stamp + 2.5)  # 3/4 of the way from q1 to q2, linear
    assert between.success, between.message
    np.testing.assert_allclose(between.position, q1 + 0.75 * (q2 - q1), rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(between.velocity, (q2 - q1) / 2.0, rtol=0.0, atol=1e-9)
    np.testing.assert_array_equal(between.acceleration, [0.0] * PUMA.dof)
    after = query_state(moveit, stamp + 3.5)
    assert not after.success and 'after the last point' in after.message
    before = query_state(moveit, now - 10.0)
    assert not before.success and 'before the start' in before.message
    status, result = moveit.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string

"""
A hostile peer against a real dh_sim_node process, over DDS, driven by hypothesis.

Each case is a few things any peer on the graph may do: set any parameter to any value
of any type, call any service, publish anything on any subscription, send any
FollowJointTrajectory goal or a flood of them, send goals at and past the caps, cancel
goals that are not there, call the controller manager's services, command a forward
controller. After each case the node is alive, everything it published is finite and
inside the limits of the robot it described, and a good command is still answered.
"""

import functools
import math
import os
import xml.etree.ElementTree as ElementTree

from action_msgs.srv import CancelGoal
from builtin_interfaces.msg import Time
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance
from control_msgs.srv import QueryTrajectoryState
from controller_manager_msgs.srv import (CleanupController, ConfigureController,
                                         ListControllers, ListControllerTypes,
                                         ListHardwareComponents, ListHardwareInterfaces,
                                         LoadController, ReloadControllerLibraries,
                                         SwitchController, UnloadController)
from dh_robot_sim.motion import MAX_TRAJECTORY_POINTS, MAX_TRAJECTORY_VALUES
from dh_robot_sim.parameters import MAX_TEXT, PARAMETERS, PRESET_NAMES as PRESETS
from dh_robot_sim.ros.parameter_server import MAX_REQUEST_NAMES
from dh_robot_sim.ros.qos import OBSTACLES
from geometry_msgs.msg import PoseStamped
from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
from processes import FORWARD_CONTROLLER, PUMA_CONTROLLERS
import pytest
from rcl_interfaces.msg import Parameter as ParameterMessage, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters, SetParametersAtomically
import rclpy
from ros_harness import Cdr, FOLLOW, FollowClient, humble_cube_array, Probe, Simulator
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros

ANSWER_TIMEOUT = 5.0  # s: a liveness bound; bench/stall.py measures the real figure
SERVICES = ('home', 'random', 'set', 'workspace', 'save')
MANAGER_SERVICES = {
    'list_controllers': ListControllers, 'list_controller_types': ListControllerTypes,
    'list_hardware_components': ListHardwareComponents,
    'list_hardware_interfaces': ListHardwareInterfaces, 'switch_controller': SwitchController,
    'load_controller': LoadController, 'configure_controller': ConfigureController,
    'unload_controller': UnloadController, 'cleanup_controller': CleanupController,
    'reload_controller_libraries': ReloadControllerLibraries}

numbers = st.one_of(st.floats(), st.floats(-10.0, 10.0), st.integers(-10, 10).map(float))
names = st.one_of(st.sampled_from(['joint1', 'joint2', 'joint6', 'j', '']),
                  st.text(max_size=12))
texts = st.one_of(st.sampled_from(['puma560', 'scara', 'degree', 'modified', 'world', 'map',
                                   'joint1', 'revolute', 'prismatic', '', 'tool', 'link0',
                                   'x.yaml', '/dev/stdin', 'sub/dir.yaml', 'stop', 'warn',
                                   'off']),
                  st.text(max_size=40).filter(lambda text: not text.startswith(('/', '~'))),
                  st.just('f' * 5000))
# Every type a ROS parameter can have, with any value of it.
parameter_values = st.one_of(
    st.booleans().map(lambda v: ParameterValue(type=ParameterType.PARAMETER_BOOL,
                                               bool_value=v)),
    st.integers(-2 ** 63, 2 ** 63 - 1).map(
        lambda v: ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)),
    st.one_of(numbers, st.sampled_from([1e-12, 1e12, 0.0, 5e-324])).map(
        lambda v: ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)),
    texts.map(lambda v: ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)),
    st.lists(numbers, max_size=8).map(
        lambda v: ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=v)),
    st.lists(st.integers(-5, 5), max_size=8).map(
        lambda v: ParameterValue(type=ParameterType.PARAMETER_INTEGER_ARRAY,
                                 integer_array_value=v)),
    st.lists(texts, max_size=8).map(
        lambda v: ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                                 string_array_value=v)),
    st.lists(st.booleans(), max_size=4).map(
        lambda v: ParameterValue(type=ParameterType.PARAMETER_BOOL_ARRAY, bool_array_value=v)),
)
# The node's parameters, and the ones rclpy declares on its own.
PARAMETER_NAMES = [s.name for s in PARAMETERS] + ['use_sim_time', 'start_type_description_service']
set_parameter = st.tuples(st.just('parameters'),
                          st.lists(st.tuples(st.sampled_from(PARAMETER_NAMES),
                                             parameter_values), min_size=1, max_size=4))
# One atomic request naming preset again and again, up to past the request bound.
repeated_preset = st.tuples(st.just('atomic'), st.lists(
    st.one_of(texts, st.sampled_from(PRESETS)), min_size=1, max_size=MAX_REQUEST_NAMES + 20))
call_service = st.tuples(st.just('call'), st.sampled_from(SERVICES))
joint_command = st.tuples(st.just('command'), st.tuples(
    st.lists(names, max_size=8), st.lists(numbers, max_size=8)))
target_pose = st.tuples(st.just('target'), st.tuples(
    st.sampled_from(['', 'world', 'map']), st.lists(numbers, min_size=7, max_size=7)))
trajectory = st.tuples(st.just('trajectory'), st.tuples(
    st.lists(names, max_size=3),
    st.lists(st.tuples(numbers, st.lists(numbers, max_size=3), st.lists(numbers, max_size=3)),
             max_size=4)))
durations = st.tuples(st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 999_999_999))
tolerances = st.lists(st.tuples(names, numbers, numbers), max_size=3)
goal = st.tuples(st.just('goal'), st.tuples(
    st.lists(names, max_size=7),
    st.lists(st.tuples(durations, st.lists(numbers, max_size=7), st.lists(numbers, max_size=7),
                       st.lists(numbers, max_size=7)), max_size=4),
    tolerances, tolerances, durations, durations))
# A flood of goals, as many as a client's own response queue (depth 10) holds; and cancels
# of goals that are not, or no longer, the node's.
goal_flood = st.tuples(st.just('flood'), st.integers(2, 10))
# Markers on obstacles of any type, action, frame, pose and scale; and more solids than held.
obstacle_marker = st.tuples(st.integers(0, 12), st.integers(0, 4), st.sampled_from(
    ['world', 'map', '']), st.sampled_from(['cell', '', 'x' * 300]), st.integers(-3, 3),
    st.lists(numbers, min_size=10, max_size=10))
obstacles = st.tuples(st.just('obstacles'), st.lists(obstacle_marker, max_size=6))
obstacle_flood = st.tuples(st.just('obstacle flood'), st.integers(100, 1500))
cancel = st.tuples(st.just('cancel'), st.binary(min_size=16, max_size=16))
# Bytes on every subscription the node unpacks itself: any, after a CDR encapsulation, and
# the ones that once ended it (a count and nothing after; a Humble peer's Marker).
RAW_TOPICS = ('obstacles', 'joint_trajectory', 'joint_trajectory_controller/joint_trajectory')
raw_bytes = st.tuples(st.just('raw'), st.tuples(st.sampled_from(RAW_TOPICS), st.one_of(
    st.binary(max_size=64).map(lambda tail: b'\x00\x01\x00\x00' + tail), st.binary(max_size=32),
    st.sampled_from([bytes(Cdr().put('I', 1).data), humble_cube_array(),
                     bytes(Cdr().put('i', 0).put('I', 0).string('').put('I', 0, 1).data)]))))
# The thinnest and thickest links, taken by ~/set and swept under a protective stop.
link_radius = st.tuples(st.just('radius'), st.sampled_from(
    [2.2250738585072014e-308, 5e-324, 1e-300, 9.99e-5, 1e-4, 1e-3, 1.0, 1.0001, 1e300]))
# The controller manager's services with any names and values, and a forward controller's
# commands of any length and value (FORWARD, left inactive by the file, claimed by JTC).
FORWARD = FORWARD_CONTROLLER
CONTROLLERS = ['joint_trajectory_controller', 'joint_state_broadcaster', FORWARD]
controller_names = st.lists(st.one_of(st.sampled_from(CONTROLLERS), names), max_size=4)
manager_call = st.tuples(st.just('manager'), st.one_of(
    st.tuples(st.just('switch_controller'), st.fixed_dictionaries({
        'activate_controllers': controller_names, 'deactivate_controllers': controller_names,
        'strictness': st.integers(-2 ** 31, 2 ** 31 - 1), 'activate_asap': st.booleans()})),
    st.tuples(st.just('switch_controller'), st.fixed_dictionaries({
        'activate_controllers': st.just([f'c{k}' for k in range(3000)]), 'strictness':
        st.just(1)})),
    *[st.tuples(st.just(service), st.fixed_dictionaries({'name': st.one_of(
        st.sampled_from(CONTROLLERS), names, st.just('x' * 5000))}))
      for service in ('load_controller', 'configure_controller', 'unload_controller',
                      'cleanup_controller')],
    st.tuples(st.sampled_from(['list_controllers', 'list_controller_types',
                               'list_hardware_components', 'list_hardware_interfaces',
                               'reload_controller_libraries']), st.just({}))))
forward_commands = st.tuples(st.just('forward'), st.lists(numbers, max_size=8))
# The trajectory controller's query_state at any time a Time holds.
query_state = st.tuples(st.just('query'), st.tuples(st.integers(-2 ** 31, 2 ** 31 - 1),
                                                    st.integers(0, 2 ** 32 - 1)))
# Goals at the caps: 2,000 points x 6 joints with velocities and accelerations, with and
# without 12,000 path and 12,000 goal tolerances; and one past them.
caps_goal = st.tuples(st.just('caps goal'), st.sampled_from(['points', 'tolerances', 'past']))
actions = st.lists(st.one_of(set_parameter, repeated_preset, call_service, joint_command,
                             target_pose, trajectory, goal, goal_flood, cancel, obstacles,
                             obstacle_flood, raw_bytes, link_radius, manager_call,
                             forward_commands, caps_goal, query_state),
                   min_size=1, max_size=5)


def obstacle_markers(drawn):
    """Return visualization_msgs/Markers of what hypothesis drew for obstacles."""
    markers = []
    for kind, action, frame_id, ns, marker_id, values in drawn:
        marker = Marker(type=kind, action=action, ns=ns, id=marker_id)
        marker.header.frame_id = frame_id
        p, o, scale = marker.pose.position, marker.pose.orientation, marker.scale
        p.x, p.y, p.z, o.x, o.y, o.z, o.w, scale.x, scale.y, scale.z = values
        markers.append(marker)
    return markers


def cube_flood(count):
    """Return ``count`` distinct small cubes in world, out of the Puma's way."""
    markers = []
    for k in range(count):
        marker = Marker(type=Marker.CUBE, action=Marker.ADD, ns='flood', id=k)
        marker.header.frame_id = 'world'
        marker.pose.position.x, marker.pose.position.z = 5.0 + 0.01 * k, 5.0
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = marker.scale.z = 0.005
        markers.append(marker)
    return markers


@functools.lru_cache(maxsize=None)
def goal_at_caps(kind):
    """Return a goal at the caps (``points``, ``tolerances``) or one point past them."""
    names = [f'joint{k}' for k in range(1, 7)]
    count = MAX_TRAJECTORY_POINTS + (1 if kind == 'past' else 0)
    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = names
    for k in range(count):
        point = JointTrajectoryPoint(positions=[0.0001 * (k % 100)] * 6, velocities=[0.0] * 6,
                                     accelerations=[0.0] * 6)
        point.time_from_start.sec, point.time_from_start.nanosec = 1 + k // 1000, (
            k % 1000) * 1_000_000
        goal.trajectory.points.append(point)
    if kind == 'tolerances':
        goal.path_tolerance = [JointTolerance(name=names[k % 6], position=0.5)
                               for k in range(MAX_TRAJECTORY_VALUES)]
        goal.goal_tolerance = list(goal.path_tolerance)
    return goal


def hostile_goal(joint_names, points, path, goal, goal_time, stamp):
    """Return a FollowJointTrajectory goal of whatever hypothesis drew."""
    message = FollowJointTrajectory.Goal()
    message.trajectory.joint_names = joint_names
    message.trajectory.header.stamp.sec, message.trajectory.header.stamp.nanosec = stamp
    for (sec, nanosec), positions, velocities, accelerations in points:
        point = JointTrajectoryPoint(positions=positions, velocities=velocities,
                                     accelerations=accelerations)
        point.time_from_start.sec, point.time_from_start.nanosec = sec, nanosec
        message.trajectory.points.append(point)
    for field, drawn in (('path_tolerance', path), ('goal_tolerance', goal)):
        setattr(message, field, [JointTolerance(name=name, position=position, velocity=velocity)
                                 for name, position, velocity in drawn])
    message.goal_time_tolerance.sec, message.goal_time_tolerance.nanosec = goal_time
    return message


def urdf_limits(description):
    """Return {joint name: (lower, upper)} of the moving joints of a URDF."""
    limits = {}
    for joint in ElementTree.fromstring(description).iter('joint'):
        limit = joint.find('limit')
        if limit is not None:
            limits[joint.get('name')] = (float(limit.get('lower')), float(limit.get('upper')))
    return limits


class Peer(Probe):
    """A Probe that does whatever hypothesis drew, and checks everything heard."""

    def __init__(self, context):
        super().__init__(context)
        self.follow = FollowClient(name='hostile_follow', probe=self)
        self.cancels = self.node.create_client(CancelGoal, f'{FOLLOW}/_action/cancel_goal')
        self.obstacles = self.node.create_publisher(MarkerArray, 'obstacles', OBSTACLES)
        self.raw = {topic: self.obstacles if topic == 'obstacles' else
                    self.node.create_publisher(JointTrajectory, topic, 10)
                    for topic in RAW_TOPICS}
        self.parameters = self.node.create_client(SetParameters, 'dh_sim_node/set_parameters')
        self.atomically = self.node.create_client(SetParametersAtomically,
                                                  'dh_sim_node/set_parameters_atomically')
        self.checked = 0
        self.manager = {}
        self.forward = self.node.create_publisher(Float64MultiArray, f'{FORWARD}/commands', 10)
        self.query = self.node.create_client(QueryTrajectoryState,
                                             f'{CONTROLLERS[0]}/query_state')

    def call_manager(self, service, fields):
        """Call a controller_manager service with ``fields``; assert it answers."""
        if service not in self.manager:
            kind = MANAGER_SERVICES[service]
            self.manager[service] = self.node.create_client(kind,
                                                            f'controller_manager/{service}')
        client = self.manager[service]
        assert self.spin_until(client.service_is_ready), service
        future = client.call_async(client.srv_type.Request(**fields))
        assert self.spin_until(future.done, ANSWER_TIMEOUT), f'{service} unanswered'
        return future.result()

    def restore_controllers(self):
        """Put the trajectory controller and the broadcaster back, as a case began."""
        self.call_manager('switch_controller', {
            'activate_controllers': CONTROLLERS[:2], 'deactivate_controllers': [FORWARD],
            'strictness': 1})
        for name in CONTROLLERS[:2]:
            states = {c.name: c.state for c in self.call_manager(
                'list_controllers', {}).controller}
            if states.get(name) != 'active':  # unloaded or cleaned up: load it again
                for service in ('load_controller', 'configure_controller'):
                    self.call_manager(service, {'name': name})
                self.call_manager('switch_controller', {'activate_controllers': [name],
                                                        'strictness': 1})

    def act(self, kind, detail):
        if kind == 'caps goal':
            self.follow.send_all([goal_at_caps(detail)], ANSWER_TIMEOUT)
        elif kind == 'manager':
            self.call_manager(*detail)
        elif kind == 'forward':
            self.forward.publish(Float64MultiArray(data=detail))
        elif kind == 'query':
            assert self.spin_until(self.query.service_is_ready), 'query_state'
            future = self.query.call_async(QueryTrajectoryState.Request(time=Time(
                sec=detail[0], nanosec=detail[1])))
            assert self.spin_until(future.done, ANSWER_TIMEOUT), 'query_state unanswered'
        elif kind == 'parameters':
            request = SetParameters.Request(parameters=[
                ParameterMessage(name=name, value=value) for name, value in detail])
            assert self.spin_until(self.parameters.service_is_ready)
            future = self.parameters.call_async(request)
            assert self.spin_until(future.done, ANSWER_TIMEOUT), 'set_parameters unanswered'
            assert len(future.result().results) == len(detail)
        elif kind == 'atomic':
            request = SetParametersAtomically.Request(parameters=[ParameterMessage(
                name='preset', value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                    string_value=name)) for name in detail])
            assert self.spin_until(self.atomically.service_is_ready)
            future = self.atomically.call_async(request)
            assert self.spin_until(future.done, ANSWER_TIMEOUT), 'atomic set unanswered'
            assert future.result().result.successful == (  # only the last is loaded
                len(detail) <= MAX_REQUEST_NAMES and detail[-1] in PRESETS
                and all(len(name) <= MAX_TEXT for name in detail))
        elif kind in ('goal', 'flood'):
            goals = [hostile_goal(*detail)] if kind == 'goal' else [
                hostile_goal(['joint1'], [((1, 0), [0.1 * k], [], [])], [], [], (0, 0),
                             (0, 0)) for k in range(detail)]
            self.follow.send_all(goals, ANSWER_TIMEOUT)
        elif kind == 'cancel':
            request = CancelGoal.Request()
            request.goal_info.goal_id.uuid = list(detail)
            assert self.spin_until(self.cancels.service_is_ready)
            future = self.cancels.call_async(request)
            assert self.spin_until(future.done, ANSWER_TIMEOUT), 'cancel unanswered'
        elif kind in ('obstacles', 'obstacle flood'):
            self.obstacles.publish(MarkerArray(markers=obstacle_markers(detail)
                                               if kind == 'obstacles' else cube_flood(detail)))
        elif kind == 'raw':
            topic, serialized = detail
            self.raw[topic].publish(serialized)
        elif kind == 'radius':
            self.act('parameters', [('collision_check', ParameterValue(
                type=ParameterType.PARAMETER_STRING, string_value='stop')), (
                'link_radius', ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                              double_value=detail))])
            self.act('call', 'set')
            self.act('command', (['joint2', 'joint3'], [0.5, -0.5]))
        elif kind == 'call':
            future = self.call_async(detail)
            assert self.spin_until(future.done, 60.0), f'~/{detail} unanswered'
        elif kind == 'command':
            message = JointState(name=detail[0])
            message.position = detail[1]
            self.commands.publish(message)
        elif kind == 'target':
            message = PoseStamped()
            message.header.frame_id = detail[0]
            p, o = message.pose.position, message.pose.orientation
            p.x, p.y, p.z, o.x, o.y, o.z, o.w = detail[1]
            self.targets.publish(message)
        else:
            message = JointTrajectory(joint_names=detail[0])
            for seconds, positions, velocities in detail[1]:
                point = JointTrajectoryPoint(positions=positions, velocities=velocities)
                if math.isfinite(seconds) and 0 <= seconds < 1e6:
                    point.time_from_start.sec = int(seconds)
                message.points.append(point)
            self.trajectories.publish(message)

    def check_published(self):
        """
        Assert every state heard since the last check is finite and inside its limits.

        A state and the description of its robot travel on two topics, so a state is held
        to the limits of the robot described with exactly its joint names, the latest
        first, and passes if any such robot holds it.
        """
        for state in self.states[self.checked:]:
            position = np.array(state.position)
            assert np.all(np.isfinite(position)), state

            def described():  # the latched description may come after the first states
                return [limits for limits in map(urdf_limits, (
                    message.data for message in reversed(self.descriptions)))
                    if list(limits) == list(state.name)]
            self.spin_until(described, ANSWER_TIMEOUT)
            robots = described()
            assert robots, f'a state of joints no robot was described with: {state.name}'
            assert any(all(limits[name][0] <= value <= limits[name][1]
                           for name, value in zip(state.name, position))
                       for limits in robots), f'outside the limits: {state}'
        for pose in self.poses:
            p = pose.pose.position
            assert all(map(math.isfinite, (p.x, p.y, p.z))), pose
        self.poses.clear()
        self.checked = len(self.states)

    def close(self):
        """Destroy the FollowJointTrajectory client, then the probe."""
        self.follow.close()
        super().close()

    def good_command_is_answered(self):
        """
        Command the first joint to a value inside its limits other than its own.

        A protective stop may rightly hold the robot before an obstacle drawn here, so the
        check is made with collisions warned of, not stopped.
        """
        assert self.spin_until(lambda: self.states and self.descriptions)
        assert self.spin_until(self.parameters.service_is_ready)
        future = self.parameters.call_async(SetParameters.Request(parameters=[ParameterMessage(
            name='collision_check', value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                         string_value='warn'))]))
        assert self.spin_until(future.done, ANSWER_TIMEOUT), 'set_parameters unanswered'
        state = self.states[-1]
        limits = urdf_limits(self.descriptions[-1].data)
        name = state.name[0]
        lower, upper = limits[name]
        goal = lower + 0.25 * (upper - lower)
        if abs(goal - state.position[0]) < 1e-9:
            goal = lower + 0.75 * (upper - lower)
        if goal == state.position[0]:  # a joint whose limits are one value cannot move
            return
        self.command_and_wait([name], [goal], timeout=ANSWER_TIMEOUT)


@pytest.fixture(scope='module')
def peer(tmp_path_factory):
    """Yield a Peer of one dh_sim_node process, run in a folder (and HOME) of its own."""
    home = tmp_path_factory.mktemp('hostile')
    context = rclpy.Context()
    rclpy.init(context=context)
    controllers = home / 'ros2_controllers.yaml'
    controllers.write_text(PUMA_CONTROLLERS)
    simulator = Simulator('-p', 'preset:=puma560', '-p', 'workspace_samples:=2000',
                          '--params-file', str(controllers), cwd=str(home),
                          env={**os.environ, 'HOME': str(home)})
    peer = Peer(context)
    try:
        peer.wait_for_subscriber(timeout=30.0)
        peer.simulator = simulator
        yield peer
    finally:
        peer.close()
        code, err = simulator.stop()
        rclpy.try_shutdown(context=context)
    assert code == 0 and 'Traceback' not in err, err[-2000:]
    assert max(map(len, err.splitlines() or [''])) < 600, 'a log line without bound'


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(actions)
def test_no_peer_can_crash_stall_or_corrupt_the_node(peer, actions):
    for kind, detail in actions:
        peer.act(kind, detail)
    peer.spin_for(0.05)
    assert peer.simulator.process.poll() is None, peer.simulator.stderr()[-2000:]
    peer.check_published()
    peer.restore_controllers()
    peer.good_command_is_answered()
    peer.check_published()

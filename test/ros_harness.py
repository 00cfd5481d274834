"""
A probe node beside the simulator, the simulator as a subprocess, and what tests send it.

The probe (``Probe``) talks to a node over its topics and services; ``FollowClient`` is the
one FollowJointTrajectory client of the tests; ``Simulator`` and ``PanelProcess`` are the
programs as child processes (``processes.Child``, shared with bench/).
"""

import math
import os
import struct
import time

from builtin_interfaces.msg import Duration
from dh_robot_sim.ros.conversions import matrix_to_pose
from geometry_msgs.msg import PoseStamped
from hypothesis import strategies as st
import numpy as np
from processes import (Child, end_with_parent, executable, free_port,  # noqa: F401
                       NOT_INSTALLED)
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import MarkerArray

FOLLOW = 'joint_trajectory_controller/follow_joint_trajectory'
# Deep enough that a DELETEALL followed at once by an update is not squeezed out.
LATCHED = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class Probe:
    """Talk to a dh_sim_node under ``namespace`` from a node of our own."""

    def __init__(self, context, namespace='', extra_nodes=()):
        self.context = context
        self.node = Node('probe', namespace=namespace or '/', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        for extra in extra_nodes:
            self.executor.add_node(extra)
        self.states, self.poses, self.transforms = [], [], []
        self.markers, self.descriptions, self.workspaces = [], [], []
        self.manipulability = []
        prefix = namespace.rstrip('/') + '/' if namespace else ''
        self.prefix = prefix
        self.commands = self.node.create_publisher(JointState, prefix + 'joint_commands', 10)
        self.targets = self.node.create_publisher(PoseStamped, prefix + 'target_pose', 10)
        self.trajectories = self.node.create_publisher(JointTrajectory,
                                                       prefix + 'joint_trajectory', 10)
        self.node.create_subscription(Float64, prefix + 'manipulability',
                                      self.manipulability.append, 10)
        self.node.create_subscription(JointState, prefix + 'joint_states',
                                      self.states.append, 10)
        self.node.create_subscription(PoseStamped, prefix + 'end_effector_pose',
                                      self.poses.append, 10)
        self.node.create_subscription(Float64MultiArray, prefix + 'end_effector_transform',
                                      self.transforms.append, 10)
        self.node.create_subscription(MarkerArray, prefix + 'robot_markers',
                                      self.markers.append, LATCHED)
        self.node.create_subscription(String, prefix + 'robot_description',
                                      self.descriptions.append, LATCHED)
        self.node.create_subscription(MarkerArray, prefix + 'workspace_markers',
                                      self.workspaces.append, LATCHED)
        self._clients = {}

    def forget(self):
        """Forget every message heard so far: a test of a shared probe hears only its own."""
        for heard in (self.states, self.poses, self.transforms, self.markers,
                      self.descriptions, self.workspaces, self.manipulability):
            heard.clear()

    def reset(self, **parameters):
        """
        Set ``parameters`` back on the node, then forget what was heard: for a shared probe.

        What came while no test spun the probe is taken first (a tenth of a second), so
        that the next test hears only its own.
        """
        assert all(result.successful for result in self.set_parameters(**parameters))
        self.spin_for(0.1)
        self.forget()

    def spin_until(self, condition, timeout=10.0):
        """Spin until ``condition()`` is true; return whether it became true in time."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return condition()

    def spin_for(self, seconds):
        """Spin for ``seconds`` whatever arrives."""
        self.spin_until(lambda: False, timeout=seconds)

    def wait_for_subscriber(self, timeout=10.0):
        """
        Wait until the simulator subscribes to joint_commands and joint_trajectory.

        joint_trajectory is its helper node's, which a peer may discover later than the node.
        """
        assert self.spin_until(lambda: self.commands.get_subscription_count() > 0, timeout), \
            'the simulator never subscribed to joint_commands'
        assert self.spin_until(lambda: self.trajectories.get_subscription_count() > 0,
                               timeout), 'the simulator never subscribed to joint_trajectory'

    def send(self, names=(), positions=()):
        """Publish one JointState command."""
        message = JointState()
        message.name = list(names)
        message.position = [float(p) for p in positions]
        self.commands.publish(message)

    def command_and_wait(self, names=(), positions=(), timeout=10.0):
        """
        Publish a command; return the first joint_states after it that differs from before.

        Only a state stamped after the send counts, so a periodic state still on its way
        (or the first one, when none had come yet) is never taken for the answer.
        """
        self.spin_until(lambda: self.states, timeout)
        before = list(self.states[-1].position) if self.states else None
        sent = time.time()
        self.send(names, positions)

        def answered():
            if not self.states:
                return False
            stamp = self.states[-1].header.stamp
            return (stamp.sec + 1e-9 * stamp.nanosec >= sent - 0.001
                    and list(self.states[-1].position) != before)
        assert self.spin_until(answered, timeout), 'no joint_states reflecting the command'
        return self.states[-1]

    def call_async(self, service, timeout=10.0):
        """Call a std_srvs/Trigger service of the simulator; return the Future of its answer."""
        name = self.prefix + 'dh_sim_node/' + service
        if name not in self._clients:
            self._clients[name] = self.node.create_client(Trigger, name)
        client = self._clients[name]
        assert self.spin_until(client.service_is_ready, timeout), f'{name} not available'
        return client.call_async(Trigger.Request())

    def call(self, service, timeout=10.0):
        """Call a std_srvs/Trigger service of the simulator; return its response."""
        future = self.call_async(service, timeout)
        assert self.spin_until(future.done, timeout), f'{service} did not answer'
        return future.result()

    def set_parameters(self, timeout=10.0, node_name='dh_sim_node', **values):
        """Set ``node_name``'s parameters through its set_parameters, as ros2 param does."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        name = self.prefix + node_name + '/set_parameters'
        if name not in self._clients:
            self._clients[name] = self.node.create_client(SetParameters, name)
        client = self._clients[name]
        assert self.spin_until(client.service_is_ready, timeout), f'{name} not available'
        request = SetParameters.Request(parameters=[
            Parameter(key, value=value).to_parameter_msg() for key, value in values.items()])
        future = client.call_async(request)
        assert self.spin_until(future.done, timeout), f'{name} did not answer'
        return future.result().results

    def close(self):
        """Destroy the probe node and its executor."""
        self.executor.shutdown()
        self.node.destroy_node()


def duration(seconds):
    """Return a builtin_interfaces/Duration of ``seconds``."""
    whole = math.floor(seconds)
    return Duration(sec=int(whole), nanosec=int(round((seconds - whole) * 1e9)))


class FollowClient:
    """
    A FollowJointTrajectory client as moveit_simple_controller_manager is one.

    It sends a goal, awaits its acceptance, then its result; on a node of its own
    (``name``), which ``probe`` spins beside its own: a given probe, or one of its own in
    ``context``, closed with it. Feedback is kept in ``feedback``.
    """

    def __init__(self, context=None, name='follow_client', probe=None):
        from control_msgs.action import FollowJointTrajectory  # built by make build
        from rclpy.action import ActionClient
        self._own_probe = probe is None
        self.probe = Probe(context) if probe is None else probe
        probe = self.probe
        self.node = Node(name, namespace=probe.node.get_namespace(), context=probe.context)
        probe.executor.add_node(self.node)
        self.client = ActionClient(self.node, FollowJointTrajectory, FOLLOW)
        self.feedback = []

    def wait_for_server(self, timeout=20.0):
        """Return whether the action server is found within ``timeout`` s."""
        return self.probe.spin_until(self.client.server_is_ready, timeout)

    def send_all(self, goals, timeout=15.0):
        """Send ``goals`` at once; return their futures, once every one is answered."""
        assert self.probe.spin_until(self.client.server_is_ready)
        futures = [self.client.send_goal_async(
            goal, feedback_callback=lambda message: self.feedback.append(message.feedback))
            for goal in goals]
        assert self.probe.spin_until(lambda: all(f.done() for f in futures), timeout), \
            'FollowJointTrajectory goal unanswered'
        return futures

    def send(self, goal, timeout=15.0):
        """Send ``goal``; return its accepted handle."""
        handle = self.send_all([goal], timeout)[0].result()
        assert handle.accepted
        return handle

    def rejects(self, goal, timeout=15.0):
        """Send ``goal``; return whether the server rejected it."""
        return not self.send_all([goal], timeout)[0].result().accepted

    def result(self, handle, timeout=15.0):
        """Wait for the result of ``handle``; return (status, Result)."""
        future = handle.get_result_async()
        assert self.probe.spin_until(future.done, timeout)
        return future.result().status, future.result().result

    def run(self, goal, timeout=15.0):
        """Send ``goal`` and wait for its result; return (status, Result)."""
        return self.result(self.send(goal), timeout)

    def close(self):
        """Destroy the client and its node, and the probe if it is the client's own."""
        self.client.destroy()
        self.probe.executor.remove_node(self.node)
        self.node.destroy_node()
        if self._own_probe:
            self.probe.close()


def installed_program(name):
    """
    Return the path of an installed console script; skip the test where no install is sourced.

    make test-fast runs from the source tree, with no colcon build.
    """
    if not os.environ.get('AMENT_PREFIX_PATH'):
        pytest.skip(NOT_INSTALLED)
    return executable(name)


class Simulator(Child):
    """
    A dh_sim_node subprocess; stopped (and reaped) by the test that started it.

    Its output goes to files, not pipes, so a node that logs a lot never blocks on a full
    pipe; and it ends with SIGTERM if pytest itself is killed.
    """

    program = 'dh_sim_node'

    def __init__(self, *ros_args, cwd=None, env=None, options=()):
        super().__init__([executable(self.program), *options, '--ros-args', *ros_args],
                         cwd=cwd, env=env)


class PanelProcess(Simulator):
    """A dh_sim_panel subprocess serving 127.0.0.1:``port``."""

    program = 'dh_sim_panel'

    def __init__(self, port, *ros_args, host='127.0.0.1'):
        super().__init__(*(ros_args or ('--log-level', 'info')),
                         options=('--host', host, '--port', str(port)))
        self.url = f'http://{host}:{port}'

    @classmethod
    def on_host(cls, host, port):
        """Start a panel serving ``host``:``port``."""
        return cls(port, host=host)


class Cdr:
    """
    Little-endian CDR bytes written field by field, as a peer of another release writes them.

    ``put('i', ...)`` writes int32s, ``'I'`` uint32s, ``'f'`` float32s, ``'d'`` float64s,
    ``'?'`` booleans, each aligned to its size from after the 4-byte encapsulation, as rmw's
    serializer aligns them.
    """

    def __init__(self):
        self.data = bytearray(b'\x00\x01\x00\x00')

    def put(self, kind, *values):
        size = struct.calcsize(kind)
        for value in values:
            self.data += bytes(-(len(self.data) - 4) % size) + struct.pack(f'<{kind}', value)
        return self

    def string(self, *texts):
        for text in texts:
            encoded = text.encode() + b'\x00'
            self.put('I', len(encoded))
            self.data += encoded
        return self


def humble_cube_array(at=(0.4, 0.0, 0.2), edge=0.1, frame_id='world'):
    """
    Return the CDR of a MarkerArray of one CUBE as a Humble peer sends it.

    Humble's Marker has no texture_resource, texture, uv_coordinates or mesh_file, so in
    Jazzy's and Kilted's layout these bytes do not unpack.
    """
    cdr = Cdr().put('I', 1)  # one marker
    cdr.put('i', 0).put('I', 0).string(frame_id)  # header
    cdr.string('humble').put('i', 0, 1, 0)  # ns, id, type CUBE, action ADD
    cdr.put('d', *at, 0.0, 0.0, 0.0, 1.0, edge, edge, edge)  # pose, scale
    cdr.put('f', 1.0, 0.0, 0.0, 1.0).put('i', 0).put('I', 0).put('?', False)  # colour ...
    cdr.put('I', 0, 0).string('', '').put('?', False)  # points, colors, text, mesh ...
    return bytes(cdr.data)


# What the tests of dh_sim_node in process (test_node_*.py) share.
PUMA_NAMES = [f'joint{i}' for i in range(1, 7)]
QN = np.array([0.0, math.pi / 4, -math.pi, 0.0, math.pi / 4, 0.0])  # Corke's qn of the Puma
any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
joint_name = st.one_of(st.sampled_from([f'joint{i}' for i in range(1, 8)]),
                       st.text(max_size=8))


def take_trajectory(node, serialized):
    """Give ``node`` a serialized joint_trajectory, as its helper thread does, at once."""
    node._trajectories.topics.follow(node._trajectories.topics.unpack(serialized))


def spin_until_logged(probe, capfd, words, timeout=10.0):
    """Spin until the node has logged ``words`` on stderr; return all it logged meanwhile."""
    logged = []

    def seen():
        logged.append(capfd.readouterr().err)
        return words in ''.join(logged)
    assert probe.spin_until(seen, timeout), f'the node never logged {words!r}'
    return ''.join(logged)


def next_states(probe, count, timeout=10.0):
    """Spin until ``count`` more joint_states arrive (at rest: the periodic republish)."""
    start = len(probe.states)
    assert probe.spin_until(lambda: len(probe.states) >= start + count, timeout)
    return probe.states[start:]


def goal_of(names, points, **fields):
    """Return a Goal of ``points``: (time s, positions, velocities, accelerations) each."""
    from control_msgs.action import FollowJointTrajectory  # built by make build
    goal = FollowJointTrajectory.Goal(**fields)
    goal.trajectory.joint_names = list(names)
    goal.trajectory.points = [
        JointTrajectoryPoint(positions=list(p), velocities=list(v), accelerations=list(a),
                             time_from_start=duration(t)) for t, p, v, a in points]
    return goal


def controller_parameters(probe, names=None, node_name='joint_trajectory_controller'):
    """Return {name: value} of the controller node's parameters, as ros2 param get reads them."""
    from rcl_interfaces.srv import GetParameters, ListParameters
    from rclpy.parameter import parameter_value_to_python
    listing = probe.node.create_client(ListParameters, f'/{node_name}/list_parameters')
    getting = probe.node.create_client(GetParameters, f'/{node_name}/get_parameters')
    assert probe.spin_until(lambda: listing.service_is_ready() and getting.service_is_ready())
    if names is None:
        future = listing.call_async(ListParameters.Request())
        assert probe.spin_until(future.done)
        names = list(future.result().result.names)
    future = getting.call_async(GetParameters.Request(names=names))
    assert probe.spin_until(future.done)
    values = [parameter_value_to_python(v) for v in future.result().values]
    probe.node.destroy_client(listing)
    probe.node.destroy_client(getting)
    return dict(zip(names, values))


def pose_message(transform, frame_id='world'):
    """Return a PoseStamped of a 4x4 pose."""
    message = PoseStamped(pose=matrix_to_pose(transform))
    message.header.frame_id = frame_id
    return message


def trajectory_message(names, points):
    """Return a JointTrajectory of (seconds, positions, velocities) points."""
    message = JointTrajectory(joint_names=list(names))
    for seconds, positions, velocities in points:
        message.points.append(JointTrajectoryPoint(
            positions=list(positions), velocities=list(velocities),
            time_from_start=Duration(sec=int(seconds), nanosec=int(round(seconds % 1 * 1e9)))))
    return message


def assert_sane(node):
    """Assert the state is finite, inside the limits, and gives finite poses."""
    assert node.q.shape == (6,) and np.all(np.isfinite(node.q))
    assert np.all(node.q >= node.robot.lower) and np.all(node.q <= node.robot.upper)
    assert np.all(np.isfinite(node.robot.fk(node.q)))
    assert math.isfinite(node.robot.manipulability(node.q))

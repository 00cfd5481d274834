"""A probe node beside the simulator, and the simulator as a subprocess of the test."""

import ctypes
import os
import signal
import struct
import subprocess
import tempfile
import time

from ament_index_python.packages import get_package_prefix
from geometry_msgs.msg import PoseStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

EXECUTABLES = os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim')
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

    def set_parameters(self, timeout=10.0, **values):
        """Set simulator parameters through its set_parameters service, as ros2 param does."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        name = self.prefix + 'dh_sim_node/set_parameters'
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


def executable(name):
    """Return the path of an installed console script, as ros2 run finds it."""
    return os.path.join(EXECUTABLES, name)


_PR_SET_PDEATHSIG = 1


def end_with_parent():
    """
    In a child before exec: have Linux send it SIGTERM when the test process dies.

    SIGINT and SIGTERM are given their default actions, as a terminal's program has them;
    a test run started in the background would otherwise pass on SIGINT ignored.
    """
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, signal.SIG_DFL)
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


class Simulator:
    """
    A dh_sim_node subprocess; stopped (and reaped) by the test that started it.

    Its output goes to files, not pipes, so a node that logs a lot never blocks on a full
    pipe; and it ends with SIGTERM if pytest itself is killed.
    """

    program = 'dh_sim_node'

    def __init__(self, *ros_args, cwd=None, env=None, options=()):
        self._out = tempfile.TemporaryFile(mode='w+')
        self._err = tempfile.TemporaryFile(mode='w+')
        self.process = subprocess.Popen(
            [executable(self.program), *options, '--ros-args', *ros_args], cwd=cwd, env=env,
            stdout=self._out, stderr=self._err, text=True, preexec_fn=end_with_parent)

    def stdout(self):
        """Return what the process wrote on stdout so far."""
        self._out.seek(0)
        return self._out.read()

    def stderr(self):
        """Return what the node wrote on stderr so far."""
        self._err.seek(0)
        return self._err.read()

    def stop(self, sig=signal.SIGINT, timeout=15.0):
        """Send ``sig``; return (exit code, stderr)."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        return self.process.returncode, self.stderr()

    def kill(self):
        """End the process with SIGKILL if it still runs, and reap it."""
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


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


def free_port():
    """Return a TCP port on 127.0.0.1 that nothing listens on now."""
    import socket
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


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

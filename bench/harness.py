"""
What the bench scripts share: an isolated ROS domain, dh_sim_node subprocesses, /proc figures.

Every script gets a ROS domain of its own (1..100, never the one exported in the shell) on
localhost only, starts its nodes as subprocesses and ends exactly those, by pid; a child
also ends if the script itself is killed. The child processes are the tests' own
(test/processes.py), which this module imports.
"""

import os
import statistics
import sys
import time

# A bench script picks the domain; the drivers and nodes it starts inherit its choice.
if 'DH_ROBOT_SIM_BENCH_DOMAIN' not in os.environ:
    _EXPORTED = os.environ.get('ROS_DOMAIN_ID')
    _DOMAIN = 1 + (os.getpid() + 50) % 100  # apart from a test run's 1 + pid % 100
    os.environ['DH_ROBOT_SIM_BENCH_DOMAIN'] = str(
        _DOMAIN if str(_DOMAIN) != _EXPORTED else 1 + _DOMAIN % 100)
os.environ['ROS_DOMAIN_ID'] = os.environ['DH_ROBOT_SIM_BENCH_DOMAIN']
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

import rclpy  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402

# The child processes, their programs and ports: one implementation, test/processes.py.
sys.path.append(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, 'test'))
from processes import (Child, executable, FORWARD_CONTROLLER, free_port,  # noqa: E402, F401, I100
                       PUMA_CONTROLLERS)


class Process(Child):
    """
    A subprocess started by this script; ``stop`` ends it by its pid and reaps it.

    With ``capture`` its standard output is a pipe to read, and its standard input one to
    write to (``popen.stdout``, ``popen.stdin``).
    """

    def __init__(self, command, capture=False):
        super().__init__(command, pipes=capture)

    @property
    def popen(self):
        """Return the subprocess.Popen of the process."""
        return self.process

    @classmethod
    def simulator(cls, *ros_args):
        """Start dh_sim_node with ``ros_args``."""
        return cls([executable('dh_sim_node'), '--ros-args', *ros_args])

    def kill9(self):
        """End the process with SIGKILL, as a crash would, and reap it."""
        self.kill()


class Driver:
    """An rclpy node of the script's own, in a Context of its own, with a spin loop."""

    def __init__(self, name='bench_driver'):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, condition, timeout):
        """Spin until ``condition()``; return whether it became true within ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.005)
        return True

    def call(self, client, request, timeout=10.0):
        """Call a service; return its response, or None after ``timeout`` s."""
        if not self.spin_until(client.service_is_ready, timeout):
            return None
        future = client.call_async(request)
        return future.result() if self.spin_until(future.done, timeout) else None

    def close(self):
        """Destroy the node and shut its Context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def spin_node(name, setup):
    """Run a node ``name`` that ``setup(node)`` fills, until Ctrl-C or SIGTERM; a baseline."""
    rclpy.init()
    node = rclpy.create_node(name)
    setup(node)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def stream_commands(rate, message_at):
    """Publish ``message_at(k)`` on joint_commands at ``rate`` Hz, k = 1, 2, ..., until SIGTERM."""
    def setup(node):
        from sensor_msgs.msg import JointState
        publisher = node.create_publisher(JointState, 'joint_commands', 10)
        count = [0]

        def send():
            count[0] += 1
            publisher.publish(message_at(count[0]))
        node.create_timer(1.0 / rate, send)
    spin_node('bench_commander', setup)


def command_stream(script):
    """Start ``script --commander``: a bench script's command stream in a process of its own."""
    return Process([sys.executable, os.path.abspath(script), '--commander'])


def percentiles(values):
    """Return (median, p90, p99, max) of ``values``."""
    ordered = sorted(values)

    def at(fraction):
        return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]

    return statistics.median(ordered), at(0.90), at(0.99), ordered[-1]


def fail(message):
    """Print a failed check and exit with code 1."""
    print(f'FAILED: {message}', file=sys.stderr)
    sys.exit(1)

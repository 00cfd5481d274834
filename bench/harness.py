"""
What the bench scripts share: an isolated ROS domain, dh_sim_node subprocesses, /proc figures.

Every script gets a ROS domain of its own (1..100, never the one exported in the shell) on
localhost only, starts its nodes as subprocesses and ends exactly those, by pid; a child
also ends if the script itself is killed.
"""

import os
import signal
import statistics
import subprocess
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

from ament_index_python.packages import get_package_prefix  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402

CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
_PR_SET_PDEATHSIG = 1


def end_with_parent():
    """In a child before exec: have Linux send it SIGTERM when this script dies."""
    import ctypes
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def executable(name):
    """Return the path of an installed dh_robot_sim console script."""
    return os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim', name)


class Process:
    """
    A subprocess started by this script; ``stop`` ends it by its pid and reaps it.

    With ``capture`` its standard output is a pipe to read, and its standard input one to
    write to.
    """

    def __init__(self, command, capture=False):
        pipe_or_devnull = subprocess.PIPE if capture else subprocess.DEVNULL
        self.popen = subprocess.Popen(command, stdin=pipe_or_devnull, stdout=pipe_or_devnull,
                                      stderr=subprocess.PIPE, text=True,
                                      preexec_fn=end_with_parent)
        self.pid = self.popen.pid

    @classmethod
    def simulator(cls, *ros_args):
        """Start dh_sim_node with ``ros_args``."""
        return cls([executable('dh_sim_node'), '--ros-args', *ros_args])

    def alive(self):
        """Return whether the process still runs."""
        return self.popen.poll() is None

    def rss_mb(self):
        """Return the resident memory (MB), from /proc/<pid>/status."""
        with open(f'/proc/{self.pid}/status') as status:
            for line in status:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
        raise RuntimeError(f'no VmRSS for pid {self.pid}')

    def cpu_seconds(self):
        """Return the CPU time used so far (user + system, s), from /proc/<pid>/stat."""
        with open(f'/proc/{self.pid}/stat') as stat:
            fields = stat.read().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS

    def kill9(self):
        """End the process with SIGKILL, as a crash would, and reap it."""
        if self.popen.returncode is not None:
            return
        if self.alive():
            os.kill(self.pid, signal.SIGKILL)
        self.popen.communicate()

    def stop(self, timeout=15.0):
        """End the process with SIGINT (SIGKILL after ``timeout``); return (code, stderr)."""
        if self.popen.returncode is not None:
            return self.popen.returncode, ''
        if self.alive():
            self.popen.send_signal(signal.SIGINT)
        try:
            _, err = self.popen.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            _, err = self.popen.communicate()
        return self.popen.returncode, err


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


def free_port():
    """Return a TCP port on 127.0.0.1 that nothing listens on now."""
    import socket
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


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

"""
dh_robot_sim's programs as child processes, for the tests (test/) and the benches (bench/).

One implementation of each: the path of an installed console script, a free TCP port, and
a child process that ends with its parent and is ended by its pid. bench/harness.py puts
test/ on sys.path to import it; nothing here imports rclpy, and nothing asks the ament
index before a program's path is wanted, so a module that imports this one needs no
``colcon build`` to be imported.
"""

import ctypes
import os
import signal
import socket
import subprocess
import tempfile

_PR_SET_PDEATHSIG = 1
NOT_INSTALLED = 'needs dh_robot_sim installed: make build, then source install/setup.bash'
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
FORWARD_CONTROLLER = 'forward_position_controller'
# A ros2_controllers.yaml for the Puma 560, as a ros2_control demo writes one: the
# trajectory controller, the broadcaster, and a forward controller that claims the arm's
# interfaces too, so that it waits inactive until a switch.
PUMA_CONTROLLERS = f"""\
controller_manager:
  ros__parameters:
    update_rate: 100
    joint_trajectory_controller:
      type: joint_trajectory_controller/JointTrajectoryController
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
    {FORWARD_CONTROLLER}:
      type: forward_command_controller/ForwardCommandController
{FORWARD_CONTROLLER}:
  ros__parameters:
    joints: [joint1, joint2, joint3, joint4, joint5, joint6]
    interface_name: position
"""


def executable(name):
    """Return the path of an installed dh_robot_sim console script, as ros2 run finds it."""
    from ament_index_python.packages import get_package_prefix
    return os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim', name)


def end_with_parent():
    """
    In a child before exec: have Linux send it SIGTERM when the process that started it dies.

    SIGINT and SIGTERM are given their default actions, as a terminal's program has them;
    a run started in the background would otherwise pass on SIGINT ignored.
    """
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, signal.SIG_DFL)
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def free_port():
    """Return a TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


class Child:
    """
    A child process; whoever started it ends it by its pid, and reaps it.

    Its output goes to files, not pipes, so a child that logs a lot never blocks on a full
    pipe; with ``pipes`` its standard input and output are pipes to talk to it by instead.
    It ends with SIGTERM if its parent is killed.
    """

    def __init__(self, command, cwd=None, env=None, pipes=False):
        # bytes: the child may be writing a character's bytes when they are read
        self._out = tempfile.TemporaryFile(mode='w+b')
        self._err = tempfile.TemporaryFile(mode='w+b')
        self.process = subprocess.Popen(
            command, cwd=cwd, env=env, stdin=subprocess.PIPE if pipes else subprocess.DEVNULL,
            stdout=subprocess.PIPE if pipes else self._out, stderr=self._err, text=True,
            preexec_fn=end_with_parent)
        self.pid = self.process.pid

    def stdout(self):
        """Return what the process wrote on stdout so far (without ``pipes``)."""
        return _written(self._out)

    def stderr(self):
        """Return what the process wrote on stderr so far."""
        return _written(self._err)

    def alive(self):
        """Return whether the process still runs."""
        return self.process.poll() is None

    def _reap(self, timeout=None):
        if self.process.stdin or self.process.stdout:
            self.process.communicate(timeout=timeout)
        else:
            self.process.wait(timeout=timeout)

    def stop(self, sig=signal.SIGINT, timeout=15.0):
        """Send ``sig`` (SIGKILL after ``timeout`` s); return (exit code, stderr)."""
        if self.process.returncode is None:
            if self.alive():
                self.process.send_signal(sig)
            try:
                self._reap(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self._reap()
        return self.process.returncode, self.stderr()

    def kill(self):
        """End the process with SIGKILL, as a crash would, if it still runs; and reap it."""
        if self.process.returncode is None:
            if self.alive():
                self.process.kill()
            self._reap()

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


def _written(stream):
    """Return a child's output file as text; a character it is still writing shows as U+FFFD."""
    stream.seek(0)
    return stream.read().decode('utf-8', errors='replace')

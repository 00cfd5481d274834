"""
How long the heaviest things a peer can ask for hold up the command path, and signals.

    python bench/stall.py

A commander process streams joint_commands at 100 Hz to dh_sim_node; this driver asks for
each heavy operation in turn and reads the node's joint_states, each stamped when it was
published. The figure is the longest gap between two states while the operation runs,
against the longest gap in a quiet window of the same length, same run (the baseline):

- ~/set of the largest robot (100 joints), from the Puma 560;
- ~/workspace at its cap (200,000 samples) of that 100-joint arm;
- target_pose out of reach of the 100-joint arm (IK spends its whole budget);
- joint_trajectory at its size cap (1,000 points of 100 joints: 100,000 values).

Then SIGTERM at moments through a ~/workspace at the cap: the time to exit, and the code.
Goal: every gap at most about 50 ms; every exit within 1 s, code 0.
"""

import os
import signal
import sys
import tempfile
import time

import harness
import numpy as np

from dh_robot_sim import Robot  # noqa: I100 - after harness, which sets the ROS domain
from dh_robot_sim.motion import MAX_TRAJECTORY_POINTS, MAX_TRAJECTORY_VALUES
from dh_robot_sim.parameters import MAX_WORKSPACE_SAMPLES, robot_to_parameters
from dh_robot_sim.presets import write_parameters_file
from dh_robot_sim.robot import MAX_JOINTS
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

COMMAND_RATE = 100.0
QUIET = 1.0  # s of the baseline window
AFTER = 0.3  # s watched after an operation has answered
GOAL = 0.05


def largest_arm():
    """Return the 100-joint arm: every link 1 cm offset, 2 cm long, twisted 0.5 rad."""
    n = MAX_JOINTS
    return Robot(['revolute'] * n, [0.0] * n, [0.01] * n, [0.02] * n, [0.5] * n,
                 [-3.0] * n, [3.0] * n)


def commander():
    """Send joint1 back and forth at COMMAND_RATE until SIGTERM: the command stream."""
    harness.stream_commands(COMMAND_RATE, lambda k: JointState(
        name=['joint1'], position=[0.1 if k % 2 else 0.2]))


class Watcher(harness.Driver):
    """The driver: joint_states stamps, and the node's services and topics."""

    def __init__(self):
        super().__init__('bench_stall')
        self.stamps = []
        depth = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
        self.node.create_subscription(JointState, 'joint_states', self._on_state, depth)
        self.targets = self.node.create_publisher(PoseStamped, 'target_pose', 10)
        self.trajectories = self.node.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        self.parameters = self.node.create_client(SetParameters, 'dh_sim_node/set_parameters')
        self.triggers = {name: self.node.create_client(Trigger, f'dh_sim_node/{name}')
                         for name in ('set', 'workspace')}

    def _on_state(self, message):
        self.stamps.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)

    def longest_gap(self, start, end):
        """Return the longest gap (s) between states stamped in [start, end]."""
        inside = np.array([s for s in self.stamps if start <= s <= end])
        return float(np.max(np.diff(inside))) if len(inside) > 1 else end - start

    def watch(self, action, done):
        """Run ``action()``, spin until ``done()`` and AFTER more; return (gap, seconds)."""
        start = time.time()
        action()
        self.spin_until(done, 120.0)
        took = time.time() - start
        self.spin_until(lambda: False, AFTER)
        return self.longest_gap(start, time.time()), took

    def quiet(self):
        """Return the longest gap (s) in a window of QUIET s with nothing but commands."""
        start = time.time()
        self.spin_until(lambda: False, QUIET)
        return self.longest_gap(start, time.time())


def trigger(watcher, name):
    """Return (action, done) that call ~/<name> and see its answer."""
    future = []
    return (lambda: future.append(watcher.triggers[name].call_async(Trigger.Request())),
            lambda: bool(future) and future[0].done())


def window(seconds=2.0):
    """Return a done() for a topic: true ``seconds`` after its first call."""
    end = []
    return lambda: time.time() > (end or end.append(time.time() + seconds) or end)[0]


def unreachable_target():
    """Return a target_pose 3 m out along x: beyond the 100-joint arm's 2.2 m reach."""
    message = PoseStamped()
    message.header.frame_id = 'world'
    message.pose.position.x = 3.0
    message.pose.orientation.w = 1.0
    return message


def largest_trajectory(arm):
    """Return a joint_trajectory of every joint at the size cap (MAX_TRAJECTORY_VALUES)."""
    message = JointTrajectory(joint_names=list(arm.joint_names))
    for index in range(min(MAX_TRAJECTORY_POINTS, MAX_TRAJECTORY_VALUES // arm.dof)):
        point = JointTrajectoryPoint(positions=[0.001 * (index % 100)] * arm.dof)
        seconds = 1.0 + 0.001 * index
        point.time_from_start.sec = int(seconds)
        point.time_from_start.nanosec = int((seconds % 1.0) * 1e9)
        message.points.append(point)
    return message


def operations(watcher, arm):
    """Yield (name, gap s, seconds taken) of each heavy operation."""
    table = [Parameter(name, value=value).to_parameter_msg()
             for name, value in robot_to_parameters(arm).items()]
    answer = watcher.call(watcher.parameters, SetParameters.Request(parameters=table))
    if answer is None or not all(result.successful for result in answer.results):
        harness.fail('the 100-joint table was refused')
    yield ('~/set of the 100-joint arm', *watcher.watch(*trigger(watcher, 'set')))
    yield (f'~/workspace, {MAX_WORKSPACE_SAMPLES:,} samples',
           *watcher.watch(*trigger(watcher, 'workspace')))
    target = unreachable_target()
    yield ('target_pose out of reach', *watcher.watch(
        lambda: watcher.targets.publish(target), window()))
    trajectory = largest_trajectory(arm)
    yield (f'joint_trajectory, {len(trajectory.points):,} points x {arm.dof}',
           *watcher.watch(lambda: watcher.trajectories.publish(trajectory), window()))


def signal_times(params_file, delays):
    """Yield (delay, exit seconds, code, traceback?) of SIGTERM ``delay`` s into ~/workspace."""
    for delay in delays:
        simulator = harness.Process.simulator(
            '--params-file', params_file, '-p', f'workspace_samples:={MAX_WORKSPACE_SAMPLES}')
        watcher = Watcher()
        try:
            client = watcher.triggers['workspace']
            if not watcher.spin_until(client.service_is_ready, 30.0):
                harness.fail('~/workspace never appeared')
            client.call_async(Trigger.Request())
            watcher.spin_until(lambda: False, delay)
            start = time.monotonic()
            simulator.popen.send_signal(signal.SIGTERM)
            _, err = simulator.popen.communicate(timeout=10.0)
            seconds = time.monotonic() - start
            yield delay, seconds, simulator.popen.returncode, 'Traceback' in err
        finally:
            watcher.close()
            simulator.stop()


def main():
    """Print the longest joint_states gap of each operation, and the signal figures."""
    if sys.argv[1:] == ['--commander']:
        return commander()
    arm = largest_arm()
    simulator = harness.Process.simulator('-p', 'preset:=puma560',
                                          '-p', f'workspace_samples:={MAX_WORKSPACE_SAMPLES}')
    stream = harness.command_stream(__file__)
    watcher = Watcher()
    results, failed = [], []
    try:
        if not watcher.spin_until(lambda: len(watcher.stamps) > 50, 60.0):
            harness.fail('no joint_states under the 100 Hz command stream')
        baseline = watcher.quiet()
        for name, gap, took in operations(watcher, arm):
            results.append((name, gap, took))
        baseline_after = watcher.quiet()
    finally:
        watcher.close()
        stream.stop()
        simulator.stop()
    print(f'Longest joint_states gap under {COMMAND_RATE:.0f} Hz commands; quiet baseline '
          f'{1e3 * baseline:.1f} ms (puma560), {1e3 * baseline_after:.1f} ms (100 joints):')
    for name, gap, took in results:
        print(f'  {name:<40} {1e3 * gap:7.1f} ms ({gap / baseline_after:4.1f}x quiet; '
              f'the operation took {took:.2f} s)')
        if gap > GOAL:
            failed.append(name)
    with tempfile.TemporaryDirectory() as folder:
        path = write_parameters_file(arm, os.path.join(folder, 'arm.yaml'), node_name='/**')
        print('SIGTERM during ~/workspace at the cap (100 joints):')
        for delay, seconds, code, traceback in signal_times(path, (0.2, 0.8, 1.4, 2.0, 2.6)):
            print(f'  {delay:.1f} s in: exit code {code} after {seconds:.3f} s'
                  + (', with a traceback' if traceback else ''))
            if code != 0 or traceback or seconds > 1.0:
                failed.append(f'SIGTERM at {delay} s')
    print(f'goal: every gap <= {1e3 * GOAL:.0f} ms, every exit <= 1 s with code 0: '
          + ('met' if not failed else 'NOT met by ' + ', '.join(failed)))
    return 0


if __name__ == '__main__':
    sys.exit(main())

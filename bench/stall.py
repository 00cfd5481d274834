"""
How long the heaviest things a peer can ask for hold up the command path, and signals.

    python bench/stall.py [--goals]   (--goals: the goal, obstacle and memory rows only)

A commander process streams joint_commands at 100 Hz to dh_sim_node; this driver asks for
each heavy operation in turn and reads the node's joint_states, each stamped when it was
published. The figure is the longest gap between two states while the operation runs,
against the longest gap in a quiet window of the same length, same run (the baseline):

- of the Puma 560: joint_trajectory at its caps (2,000 points x 6 joints, with velocities),
  once and 20 a second, and with accelerations too; a FollowJointTrajectory goal at the
  caps, one of 10,000 points, and 10 goals at once 20 times a second; a joint_commands of
  8 MB; get_parameters and describe_parameters of 100,000 names, list_parameters of 100,000
  prefixes; set_parameters_atomically naming preset 3,000 times (30 times the cap, and
  unpacked by rclpy before the node can refuse it), and 100 times (the cap);
  preset:= an 875 kB file, and a 32 kB one (the cap); obstacles messages of 1,500 cubes
  and of 200 (the cap), and collision_check stop with the 100 held; a /parameter_events
  flood at 200 Hz naming the node's theta, beside 3 panels;
- ~/set of the largest robot (100 joints), from the Puma 560;
- ~/workspace at its cap (200,000 samples) of that 100-joint arm, and ~/set during it;
- target_pose out of reach of the 100-joint arm (IK spends its whole budget);
- joint_trajectory at its size cap, of the 100-joint arm;
- 8 FollowJointTrajectory goals at the caps at once; goals past them (200,000 points,
  1,000,000 names, 300,000 tolerances); 8 goals at the caps every 0.5 s for 20 s and a
  stream of 1,000,000-name goals, with the node's resident memory at its peak and 35 s
  after; 100 cubes moved on every message at 30 Hz; the controller manager's services
  flooded at 100 Hz, and a switch between a forward and the trajectory controller on every
  command, each command sent once the switch has answered (the node runs with a
  ros2_controllers.yaml of those two and the broadcaster).

Then SIGTERM at moments through each of: a ~/workspace at the cap, trajectories at 20 a
second, and get_parameters of 100,000 names back to back: the time to exit, and the code.
Goal: every gap at most about 50 ms; every exit within 1 s, code 0.
"""

import math
import os
import signal
import sys
import tempfile
import time

import harness
import numpy as np

from builtin_interfaces.msg import Duration  # noqa: I100 - after harness
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance
from controller_manager_msgs.srv import ListControllers, ListHardwareInterfaces, SwitchController
from dh_robot_sim import load_preset, Robot  # noqa: I100 - after harness (sets the domain)
from dh_robot_sim.motion import MAX_TRAJECTORY_POINTS, MAX_TRAJECTORY_VALUES
from dh_robot_sim.parameters import MAX_WORKSPACE_SAMPLES, robot_to_parameters
from dh_robot_sim.presets import MAX_FILE_BYTES, write_parameters_file
from dh_robot_sim.robot import MAX_JOINTS
from dh_robot_sim.ros.parameter_server import MAX_REQUEST_NAMES
from dh_robot_sim.ros.qos import OBSTACLES
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import ParameterEvent
from rcl_interfaces.srv import (DescribeParameters, GetParameters, ListParameters,
                                SetParameters, SetParametersAtomically)
from rclpy.action import ActionClient
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

COMMAND_RATE = 100.0
QUIET = 1.0  # s of the baseline window
AFTER = 0.3  # s watched after an operation has answered
GOAL = 0.05
# Unpacked by rclpy, in one call holding the interpreter's lock, before the node can look
# at them (doc/security.md's 'What is left'): {row name's start: its size, in the unit named}.
UNBOUNDED = {'joint_commands': (8.0, 'MB'),
             'set_parameters_atomically, preset 3,000': (3.0, '1,000 parameters')}
TRAJECTORY_CONTROLLER, FORWARD = 'joint_trajectory_controller', harness.FORWARD_CONTROLLER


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
        self.clients = {kind: self.node.create_client(kind, f'dh_sim_node/{name}')
                        for kind, name in ((GetParameters, 'get_parameters'),
                                           (DescribeParameters, 'describe_parameters'),
                                           (ListParameters, 'list_parameters'),
                                           (SetParametersAtomically,
                                            'set_parameters_atomically'))}
        self.commands = self.node.create_publisher(JointState, 'joint_commands', 10)
        self.events = self.node.create_publisher(ParameterEvent, '/parameter_events', 100)
        self.obstacles = self.node.create_publisher(MarkerArray, 'obstacles', OBSTACLES)
        self.triggers = {name: self.node.create_client(Trigger, f'dh_sim_node/{name}')
                         for name in ('set', 'workspace')}
        self.follow = ActionClient(self.node, FollowJointTrajectory,
                                   'joint_trajectory_controller/follow_joint_trajectory')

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


def call(client, message):
    """Return (action, done) that send ``message`` to ``client``'s service and see its answer."""
    future = []
    return (lambda: future.append(client.call_async(message)),
            lambda: bool(future) and future[0].done())


def trigger(watcher, name):
    """Return (action, done) that call ~/<name> and see its answer."""
    return call(watcher.triggers[name], Trigger.Request())


def request(watcher, kind, message):
    """Return (action, done) that send ``message`` to the ``kind`` service and see its answer."""
    return call(watcher.clients[kind], message)


def send_goals(watcher, goals):
    """Return (action, done) that send FollowJointTrajectory ``goals`` and see them answered."""
    futures = []
    return (lambda: futures.extend(watcher.follow.send_goal_async(goal) for goal in goals),
            lambda: bool(futures) and all(future.done() for future in futures))


def sustained(watcher, send, rate, seconds=3.0):
    """Return (action, done) that call ``send()`` ``rate`` times a second for ``seconds``."""
    timer, end = [], []

    def action():
        end.append(time.time() + seconds)
        timer.append(watcher.node.create_timer(1.0 / rate, send))

    def done():
        if time.time() < end[0]:
            return False
        if timer:
            watcher.node.destroy_timer(timer.pop())
        return True
    return action, done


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


def largest_trajectory(arm, velocities=False, accelerations=False, points=None):
    """Return a joint_trajectory of every joint at the size cap (MAX_TRAJECTORY_VALUES)."""
    message = JointTrajectory(joint_names=list(arm.joint_names))
    count = points or min(MAX_TRAJECTORY_POINTS, MAX_TRAJECTORY_VALUES // arm.dof)
    for index in range(count):
        point = JointTrajectoryPoint(positions=[0.001 * (index % 100)] * arm.dof,
                                     velocities=[0.0] * arm.dof if velocities else [],
                                     accelerations=[0.0] * arm.dof if accelerations else [])
        seconds = 1.0 + 0.001 * index
        point.time_from_start.sec = int(seconds)
        point.time_from_start.nanosec = int((seconds % 1.0) * 1e9)
        message.points.append(point)
    return message


def preset_file(folder, name, size):
    """Return the path of a .yaml preset of ``size`` bytes: the Puma 560, padded by comments."""
    puma = write_parameters_file(puma560(), os.path.join(folder, name), node_name='/**')
    with open(puma) as stream:
        text = stream.read()
    padding = size - len(text.encode())
    with open(puma, 'w') as stream:
        stream.write(text + ('#' * 99 + '\n') * (padding // 100) + '#' * (padding % 100))
    return puma


def puma560():
    """Return the Puma 560 preset."""
    return load_preset('puma560')


def flooded_panels(watcher, count=3):
    """Start ``count`` panels, wait until each is on the graph; return them."""
    panels = [harness.Process([harness.executable('dh_sim_panel'), '--host', '127.0.0.1',
                               '--port', str(harness.free_port())]) for _ in range(count)]
    if not watcher.spin_until(lambda: sum(
            name == 'dh_sim_panel' for name in watcher.node.get_node_names()) == count, 60.0):
        harness.fail('the panels never came up')
    watcher.spin_until(lambda: False, 3.0)  # each reads the table once
    return panels


def obstacle_ring(count, shift=0.0):
    """Return ``count`` 10 cm cubes on rings 1.0 to 1.3 m around the Puma, clear of its reach."""
    markers = []
    for k in range(count):
        angle, ring = 2.0 * math.pi * (k % 50) / 50 + shift, k // 50
        marker = Marker(type=Marker.CUBE, action=Marker.ADD, ns='ring', id=k)
        marker.header.frame_id = 'world'
        marker.pose.position.x = (1.0 + 0.15 * (ring % 3)) * math.cos(angle)
        marker.pose.position.y = (1.0 + 0.15 * (ring % 3)) * math.sin(angle)
        marker.pose.position.z = 0.2 * (ring // 3)
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = marker.scale.z = 0.1
        markers.append(marker)
    return MarkerArray(markers=markers)


def puma_operations(watcher, folder):
    """Yield (name, gap s, seconds taken) of each heavy operation on the Puma 560."""
    puma = puma560()
    trajectory = largest_trajectory(puma, velocities=True)
    points = f'{len(trajectory.points):,} points x {puma.dof} with velocities'
    yield (f'joint_trajectory at its cap, {points}',
           *watcher.watch(lambda: watcher.trajectories.publish(trajectory), window()))
    yield (f'joint_trajectory, {points}, 20 a second',
           *watcher.watch(*sustained(watcher, lambda: watcher.trajectories.publish(
               trajectory), 20.0)))
    full = largest_trajectory(puma, velocities=True, accelerations=True)
    yield (f'joint_trajectory at its cap, {points} and accelerations',
           *watcher.watch(lambda: watcher.trajectories.publish(full), window()))
    for label, goal_trajectory in (
            (f'{points} and accelerations', full),
            ('10,000 points x 6 with velocities (over the cap)',
             largest_trajectory(puma, velocities=True, points=10_000))):
        goal = FollowJointTrajectory.Goal(trajectory=goal_trajectory)
        yield (f'FollowJointTrajectory goal, {label}', *watcher.watch(*send_goals(
            watcher, [goal])))
    small = FollowJointTrajectory.Goal(trajectory=largest_trajectory(puma, points=3))
    yield ('FollowJointTrajectory, 10 goals at once, 20 times a second',
           *watcher.watch(*sustained(watcher, lambda: [
               watcher.follow.send_goal_async(small) for _ in range(10)], 20.0)))
    huge = JointState(name=['joint1'], position=[0.1] * 1_000_000)
    yield ('joint_commands of 8 MB (1,000,000 positions)',
           *watcher.watch(lambda: watcher.commands.publish(huge), window()))
    names = [f'name{k}' for k in range(100_000)]
    yield ('get_parameters, 100,000 names', *watcher.watch(*request(
        watcher, GetParameters, GetParameters.Request(names=names))))
    yield ('describe_parameters, 100,000 names', *watcher.watch(*request(
        watcher, DescribeParameters, DescribeParameters.Request(names=names))))
    yield ('list_parameters, 100,000 prefixes', *watcher.watch(*request(
        watcher, ListParameters, ListParameters.Request(prefixes=names))))
    for count in (3000, MAX_REQUEST_NAMES):
        presets = [Parameter('preset', value='puma560').to_parameter_msg()] * count
        yield (f'set_parameters_atomically, preset {count:,} times', *watcher.watch(*request(
            watcher, SetParametersAtomically, SetParametersAtomically.Request(
                parameters=presets))))
    for size, label in ((875_000, '875 kB'), (MAX_FILE_BYTES, f'{MAX_FILE_BYTES >> 10} kB')):
        path = preset_file(folder, f'preset_{size}.yaml', size)
        yield (f'preset:= a file of {label}', *watcher.watch(*request(
            watcher, SetParametersAtomically, SetParametersAtomically.Request(
                parameters=[Parameter('preset', value=path).to_parameter_msg()]))))
    for count, what in ((1500, 'refused unread: past 48 kB'), (200, 'the cap; 100 held')):
        ring = obstacle_ring(count)
        yield (f'obstacles: {count:,} cubes in one message ({what})',
               *watcher.watch(lambda: watcher.obstacles.publish(ring), window()))
    watcher.call(watcher.parameters, SetParameters.Request(parameters=[
        Parameter('collision_check', value='stop').to_parameter_msg()]))
    yield ('collision_check stop, 100 cubes around the Puma, for 3 s',
           *watcher.watch(lambda: None, window(3.0)))
    watcher.obstacles.publish(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))
    watcher.call(watcher.parameters, SetParameters.Request(parameters=[
        Parameter('collision_check', value='warn').to_parameter_msg()]))
    panels = flooded_panels(watcher)
    try:
        theta = Parameter('theta', value=[0.0] * puma.dof).to_parameter_msg()
        event = ParameterEvent(node='/dh_sim_node', changed_parameters=[theta])
        before = sum(panel.cpu_seconds() for panel in panels)
        gap, took = watcher.watch(*sustained(watcher, lambda: watcher.events.publish(event),
                                             200.0, 5.0))
        cpu = sum(panel.cpu_seconds() for panel in panels) - before
        yield (f'/parameter_events at 200 Hz, 3 panels ({cpu:.1f} s CPU in {took:.0f} s)',
               gap, took)
    finally:
        for panel in panels:
            panel.stop()


def resident_mb(pid):
    """Return the resident memory (MB) of process ``pid``."""
    with open(f'/proc/{pid}/status') as status:
        kb = next(line for line in status if line.startswith('VmRSS:')).split()[1]
    return int(kb) / 1024.0


def goal_operations(watcher, pid):
    """
    Yield (name, gap s, seconds) of goals at and past the caps, moving obstacles, and memory.

    The memory rows give the node's resident memory before, at its peak during, and 35 s
    after a stream, in the name; the gap is that of the stream.
    """
    puma = puma560()
    at_caps = FollowJointTrajectory.Goal(
        trajectory=largest_trajectory(puma, velocities=True, accelerations=True))
    yield ('FollowJointTrajectory, 8 goals at the caps at once',
           *watcher.watch(*send_goals(watcher, [at_caps] * 8)))
    small = largest_trajectory(puma, points=1)
    past = [('200,000 points', FollowJointTrajectory.Goal(
                trajectory=largest_trajectory(puma, points=200_000))),
            ('1,000,000 joint names', FollowJointTrajectory.Goal(trajectory=JointTrajectory(
                joint_names=[f'j{k}' for k in range(1_000_000)], points=small.points))),
            ('300,000 path tolerances', FollowJointTrajectory.Goal(
                trajectory=small, path_tolerance=[JointTolerance(name='joint1', position=0.1)]
                * 300_000))]
    for label, goal in past:
        yield (f'FollowJointTrajectory goal past the caps, {label}',
               *watcher.watch(*send_goals(watcher, [goal])))
    for label, goal, rate, seconds in (('8 goals at the caps every 0.5 s', at_caps, 2.0, 20.0),
                                       ('goals of 1,000,000 names, 2 a second', past[1][1],
                                        2.0, 10.0)):
        count = 8 if goal is at_caps else 1
        before, peak = resident_mb(pid), [0.0]

        def send(goal=goal, count=count):
            for _ in range(count):
                watcher.follow.send_goal_async(goal)
            peak[0] = max(peak[0], resident_mb(pid))
        gap, took = watcher.watch(*sustained(watcher, send, rate, seconds))
        watcher.spin_until(lambda: False, 35.0)
        yield (f'{label} for {seconds:.0f} s: resident {before:.0f} MB, peak {peak[0]:.0f}, '
               f'{resident_mb(pid):.0f} 35 s after', gap, took)
    manager = [(watcher.node.create_client(kind, f'controller_manager/{name}'), request)
               for kind, name, request in (
                   (ListControllers, 'list_controllers', ListControllers.Request()),
                   (ListHardwareInterfaces, 'list_hardware_interfaces',
                    ListHardwareInterfaces.Request()),
                   (SwitchController, 'switch_controller', SwitchController.Request(
                       activate_controllers=['joint_trajectory_controller'], strictness=1)))]
    watcher.spin_until(lambda: all(client.service_is_ready() for client, _ in manager), 20.0)
    yield ('controller_manager: list, interfaces and switch, each 100 times a second, 3 s',
           *watcher.watch(*sustained(watcher, lambda: [
               client.call_async(request) for client, request in manager], 100.0)))
    send, answers = switching_commands(watcher)
    gap, took = watcher.watch(*sustained(watcher, send, 20.0))
    yield (f'controller_manager: forward <-> trajectory on every command, 20/s '
           f'({sum(answers)} of {len(answers)} switches ok)', gap, took)
    restore = watcher.node.create_client(SwitchController, 'controller_manager/switch_controller')
    watcher.call(restore, SwitchController.Request(
        activate_controllers=[TRAJECTORY_CONTROLLER], deactivate_controllers=[FORWARD],
        strictness=SwitchController.Request.BEST_EFFORT))
    watcher.node.destroy_client(restore)
    rings = [obstacle_ring(100, shift=0.01 * (k % 10)) for k in range(10)]
    moved = [0]

    def move():
        watcher.obstacles.publish(rings[moved[0] % 10])
        moved[0] += 1
    yield ('obstacles: 100 cubes, each moved on every message, 30 a second for 3 s',
           *watcher.watch(*sustained(watcher, move, 30.0)))
    watcher.obstacles.publish(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))


def switching_commands(watcher):
    """
    Return (send, answers): a send() that switches, then commands; each switch's ``ok``.

    In turn: the forward controller in, and a command on its topic; the trajectory
    controller back, and a 0.05 s trajectory on its topic. Each command goes once its
    switch has answered.
    """
    switch = watcher.node.create_client(SwitchController, 'controller_manager/switch_controller')
    watcher.spin_until(switch.service_is_ready, 20.0)
    forward = watcher.node.create_publisher(Float64MultiArray, f'{FORWARD}/commands', 10)
    arm = watcher.node.create_publisher(JointTrajectory,
                                        f'{TRAJECTORY_CONTROLLER}/joint_trajectory', 10)
    names = list(puma560().joint_names)
    sent, answers = [0], []

    def send():
        k, sent[0] = sent[0], sent[0] + 1
        values = [0.1 if k % 4 < 2 else 0.2] * len(names)
        if k % 2 == 0:
            active, inactive = FORWARD, TRAJECTORY_CONTROLLER
            publish = lambda: forward.publish(Float64MultiArray(data=values))  # noqa: E731
        else:
            active, inactive = TRAJECTORY_CONTROLLER, FORWARD
            point = JointTrajectoryPoint(positions=values,
                                         time_from_start=Duration(nanosec=50_000_000))
            publish = lambda: arm.publish(  # noqa: E731
                JointTrajectory(joint_names=names, points=[point]))

        def command(future):
            answers.append(future.result().ok)
            publish()
        switch.call_async(SwitchController.Request(
            activate_controllers=[active], deactivate_controllers=[inactive],
            strictness=SwitchController.Request.STRICT)).add_done_callback(command)
    return send, answers


def operations(watcher, arm):
    """Yield (name, gap s, seconds taken) of each heavy operation of the 100-joint arm."""
    table = [Parameter(name, value=value).to_parameter_msg()
             for name, value in robot_to_parameters(arm).items()]
    answer = watcher.call(watcher.parameters, SetParameters.Request(parameters=table))
    if answer is None or not all(result.successful for result in answer.results):
        harness.fail('the 100-joint table was refused')
    yield ('~/set of the 100-joint arm', *watcher.watch(*trigger(watcher, 'set')))
    yield (f'~/workspace, {MAX_WORKSPACE_SAMPLES:,} samples',
           *watcher.watch(*trigger(watcher, 'workspace')))
    times = []  # when ~/set was asked, when it answered

    def set_during_workspace():
        watcher.triggers['workspace'].call_async(Trigger.Request())
        watcher.spin_until(lambda: False, 0.3)
        times.append(time.time())
        watcher.triggers['set'].call_async(Trigger.Request()).add_done_callback(
            lambda _: times.append(time.time()))
    gap, _ = watcher.watch(set_during_workspace, lambda: len(times) == 2)
    yield ('~/set 0.3 s into that ~/workspace (its answer took)', gap, times[1] - times[0])
    target = unreachable_target()
    yield ('target_pose out of reach', *watcher.watch(
        lambda: watcher.targets.publish(target), window()))
    trajectory = largest_trajectory(arm)
    yield (f'joint_trajectory, {len(trajectory.points):,} points x {arm.dof}',
           *watcher.watch(lambda: watcher.trajectories.publish(trajectory), window()))


def start_workspace(watcher, arm):
    watcher.triggers['workspace'].call_async(Trigger.Request())


def start_trajectories(watcher, arm):
    trajectory = largest_trajectory(arm)
    watcher.node.create_timer(0.05, lambda: watcher.trajectories.publish(trajectory))


def start_parameter_reads(watcher, arm):
    names = GetParameters.Request(names=[f'name{k}' for k in range(100_000)])
    watcher.node.create_timer(0.05, lambda: watcher.clients[GetParameters].call_async(names))


LOADS = ((f'a ~/workspace at its cap ({MAX_WORKSPACE_SAMPLES:,} samples)', start_workspace),
         ('joint_trajectory at its cap, 20 a second', start_trajectories),
         ('get_parameters of 100,000 names, 20 a second', start_parameter_reads))


def sigterm_after_huge_goal(names=2_000_000, delay=0.05):
    """Return (exit seconds, code) of SIGTERM ``delay`` s after a goal of ``names`` names."""
    simulator = harness.Process.simulator('-p', 'preset:=puma560')
    watcher = Watcher()
    try:
        if not watcher.spin_until(watcher.follow.server_is_ready, 30.0):
            harness.fail('the FollowJointTrajectory server never appeared')
        goal = FollowJointTrajectory.Goal(trajectory=JointTrajectory(
            joint_names=[f'j{k}' for k in range(names)]))
        watcher.follow.send_goal_async(goal)
        watcher.spin_until(lambda: False, delay)
        start = time.monotonic()
        simulator.popen.send_signal(signal.SIGTERM)
        simulator.popen.wait(timeout=10.0)
        return time.monotonic() - start, simulator.popen.returncode
    finally:
        watcher.close()
        simulator.stop()


def signal_times(params_file, arm, start_load, delays):
    """Yield (delay, exit seconds, code, traceback?) of SIGTERM ``delay`` s into a load."""
    for delay in delays:
        simulator = harness.Process.simulator(
            '--params-file', params_file, '-p', f'workspace_samples:={MAX_WORKSPACE_SAMPLES}')
        watcher = Watcher()
        try:
            client = watcher.triggers['workspace']
            if not watcher.spin_until(client.service_is_ready, 30.0):
                harness.fail('~/workspace never appeared')
            start_load(watcher, arm)
            watcher.spin_until(lambda: False, delay)
            start = time.monotonic()
            simulator.popen.send_signal(signal.SIGTERM)
            simulator.popen.wait(timeout=10.0)
            seconds = time.monotonic() - start
            yield delay, seconds, simulator.popen.returncode, 'Traceback' in simulator.stderr()
        finally:
            watcher.close()
            simulator.stop()


def main():
    """Print the longest joint_states gap of each operation, and the signal figures."""
    if sys.argv[1:] == ['--commander']:
        return commander()
    only_goals = sys.argv[1:] == ['--goals']
    arm = largest_arm()
    controllers = tempfile.NamedTemporaryFile('w', suffix='.yaml')
    controllers.write(harness.PUMA_CONTROLLERS)
    controllers.flush()
    simulator = harness.Process.simulator('-p', 'preset:=puma560',
                                          '-p', f'workspace_samples:={MAX_WORKSPACE_SAMPLES}',
                                          '--params-file', controllers.name)
    stream = harness.command_stream(__file__)
    watcher = Watcher()
    results, failed = [], []
    try:
        if not watcher.spin_until(lambda: len(watcher.stamps) > 50, 60.0):
            harness.fail('no joint_states under the 100 Hz command stream')
        baseline = watcher.quiet()
        results.extend(goal_operations(watcher, simulator.popen.pid))
        if only_goals:
            baseline_after = watcher.quiet()
        else:
            with tempfile.TemporaryDirectory() as folder:
                results.extend(puma_operations(watcher, folder))
            results.extend(operations(watcher, arm))
            baseline_after = watcher.quiet()
    finally:
        watcher.close()
        stream.stop()
        simulator.stop()
    print(f'Longest joint_states gap under {COMMAND_RATE:.0f} Hz commands; quiet baseline '
          f'{1e3 * baseline:.1f} ms (puma560), {1e3 * baseline_after:.1f} ms (100 joints):')
    for name, gap, took in results:
        print(f'  {name:<64} {1e3 * gap:7.1f} ms ({gap / baseline:4.1f}x quiet; '
              f'{took:.2f} s)')
        unbounded = [size for start, size in UNBOUNDED.items() if name.startswith(start)]
        if unbounded:
            (size, unit), = unbounded
            print(f'    (unpacked by rclpy first, not bounded by the node: '
                  f'{1e3 * (gap - baseline) / size:.1f} ms per {unit} over the quiet gap)')
        elif gap > GOAL:
            failed.append(name)
    with tempfile.TemporaryDirectory() as folder:
        path = write_parameters_file(arm, os.path.join(folder, 'arm.yaml'), node_name='/**')
        for load, start_load in () if only_goals else LOADS:
            print(f'SIGTERM during {load} (100 joints):')
            for delay, seconds, code, traceback in signal_times(path, arm, start_load,
                                                                (0.2, 0.8, 1.4, 2.0)):
                print(f'  {delay:.1f} s in: exit code {code} after {seconds:.3f} s'
                      + (', with a traceback' if traceback else ''))
                if code != 0 or traceback or seconds > 1.0:
                    failed.append(f'SIGTERM at {delay} s during {load}')
    seconds, code = sigterm_after_huge_goal()
    print(f'SIGTERM 0.05 s after a goal of 2,000,000 names: exit code {code} after '
          f'{seconds:.3f} s')
    if code != 0 or seconds > 1.0:
        failed.append('SIGTERM after a goal of 2,000,000 names')
    print(f'goal: every gap <= {1e3 * GOAL:.0f} ms, every exit <= 1 s with code 0: '
          + ('met' if not failed else 'NOT met by ' + ', '.join(failed)))
    return 0


if __name__ == '__main__':
    sys.exit(main())

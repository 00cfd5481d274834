"""dh_sim_node as users run it: the colcon-installed executable, over DDS, and signals."""

import os
import re
import signal
import subprocess
import time

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.parameters import MAX_WORKSPACE_SAMPLES
from dh_robot_sim.presets import write_parameters_file
from dh_robot_sim.robot import MAX_JOINTS
import numpy as np
import pytest
from ros_harness import executable, Probe, Simulator

pytestmark = pytest.mark.ros


def test_commanded_over_dds_then_sigint_exits_0(simulators, context):
    simulator = simulators('-p', 'preset:=puma560')
    probe = Probe(context)
    try:
        probe.wait_for_subscriber(timeout=20.0)
        q = np.radians([150, -45, 30, 45, 0, 90])
        state = probe.command_and_wait([], q)
        np.testing.assert_allclose(state.position, q)
        assert probe.spin_until(lambda: probe.poses and np.isclose(
            probe.poses[-1].pose.position.x, load_preset('puma560').fk(q)[0, 3]))
        assert probe.spin_until(lambda: probe.markers and probe.descriptions)
        assert probe.call('random').success
    finally:
        probe.close()
    code, err = simulator.stop(signal.SIGINT)
    assert code == 0, err
    assert 'Traceback' not in err, err[-3000:]


def test_two_namespaced_robots_do_not_interfere_and_sigterm_exits_0(simulators, context):
    arm1 = simulators('-r', '__ns:=/arm1', '-p', 'preset:=puma560')
    arm2 = simulators('-r', '__ns:=/arm2', '-p', 'preset:=scara')
    probe1, probe2 = Probe(context, '/arm1'), Probe(context, '/arm2')
    try:
        probe1.wait_for_subscriber(timeout=20.0)
        probe2.wait_for_subscriber(timeout=20.0)
        assert probe2.spin_until(lambda: probe2.states)
        state = probe1.command_and_wait(['joint1', 'joint2'], [0.5, 0.25])
        np.testing.assert_allclose(state.position, [0.5, 0.25, 0, 0, 0, 0])
        # arm2 goes on repeating its own state, untouched by arm1's command
        start = len(probe2.states)
        assert probe2.spin_until(lambda: len(probe2.states) >= start + 3, timeout=20.0)
        assert all(len(s.position) == 4 and np.allclose(s.position, 0.0) for s in probe2.states)
        state = probe2.command_and_wait(['joint3'], [0.1])
        np.testing.assert_allclose(state.position, [0, 0, 0.1, 0])
        assert probe1.call('home').success
        assert probe1.spin_until(lambda: np.allclose(probe1.states[-1].position, 0.0))
        assert np.allclose(probe2.states[-1].position, [0, 0, 0.1, 0])
        # latched: each probe waits for its own robot's description
        assert probe1.spin_until(lambda: probe1.descriptions, timeout=20.0)
        assert probe2.spin_until(lambda: probe2.descriptions, timeout=20.0)
        assert 'prismatic' in probe2.descriptions[-1].data
        assert 'prismatic' not in probe1.descriptions[-1].data
    finally:
        probe1.close()
        probe2.close()
    for simulator in (arm1, arm2):
        code, err = simulator.stop(signal.SIGTERM)
        assert code == 0, err
        assert 'Traceback' not in err, err[-3000:]


@pytest.mark.parametrize('ros_args, words', [
    (['-p', 'joint_types:=[revolute, prismatic]', '-p', 'theta:=[0.0, 0.0]',
      '-p', 'd:=[0.0, 0.5]', '-p', 'a:=[1, 0]', '-p', 'alpha:=[0.0, 0.0]',
      '-p', 'joint_min:=[-1.0, 0.0]', '-p', 'joint_max:=[1.0, 0.2]'],
     ["joint 2 ('joint2')", 'home d (0.5) is outside the limits [0, 0.2]']),
    (['-p', 'preset:=no_such_robot'], ["unknown preset 'no_such_robot'"]),
    (['-p', 'joint_types:=[revolute]', '-p', 'theta:=[0.0, 1.0]'], ['theta: 2 values']),
    # bounds (a tiny rate used to crash the timer with a traceback), frames, files
    (['-p', 'publish_rate:=1e-12'], ['publish_rate must be a positive number of Hz, from 0.1']),
    (['-p', 'sim_rate:=1e12'], ['sim_rate must be a positive number of Hz, from 1 to 1000']),
    (['-p', 'frame_id:=link0'], ["frame_id 'link0' is the name of one of the robot's own"]),
    (['-p', "frame_id:=''"], ["frame_id '' is not a frame name"]),
    (['-p', 'frame_id:=' + 'f' * 100000], ['frame_id must be a string of at most 4096']),
    (['-p', 'robot_name:=../../etc/x'], ['robot_name', 'must name a file, not a path']),
    (['-p', 'preset:=/dev/stdin'], ["unknown preset '/dev/stdin', expected a .yaml or .yml"]),
    (['-p', 'workspace_samples:=100000000'], ['at most 200,000']),
    # the trajectory controller's own parameters, on its node
    (['-p', 'joint_trajectory_controller:joints:=[joint1, jointX]'],
     ['joint_trajectory_controller: joints: jointX: not a joint of the robot']),
    (['-p', 'joint_trajectory_controller:action_monitor_rate:=0.0'],
     ['action_monitor_rate: 0.0: a rate is more than 0 and at most 100 Hz']),
    (['-p', 'joint_trajectory_controller:constraints.joint1.goal:=-1.0'],
     ['constraints.joint1.goal: -1.0: a tolerance is from 0 (not checked)']),
    (['-p', 'controller_manager:update_rate:=0'],
     ['controller_manager: update_rate must be a number of Hz from 1 to 1000, got 0']),
])
def test_bad_startup_table_one_error_line_exit_1(ros_args, words):
    result = subprocess.run([executable('dh_sim_node'), '--ros-args', *ros_args],
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert '[ERROR]' in lines[0] and len(lines[0]) < 500
    for word in words:
        assert word in lines[0]
    assert 'Traceback' not in result.stdout + result.stderr, result.stderr[-3000:]


def test_integers_from_the_command_line_are_accepted(simulators, context):
    simulator = simulators('-p', 'joint_types:=[revolute, revolute]', '-p', 'theta:=[0, 0]',
                           '-p', 'd:=[0, 0]', '-p', 'a:=[1, 1]', '-p', 'alpha:=[0, 0]',
                           '-p', 'joint_min:=[-3, -3]', '-p', 'joint_max:=[3, 3]')
    probe = Probe(context)
    try:
        probe.wait_for_subscriber(timeout=20.0)
        assert probe.spin_until(lambda: probe.poses)
        assert probe.poses[-1].pose.position.x == pytest.approx(2.0)
    finally:
        probe.close()
    code, err = simulator.stop()
    assert code == 0, err


def test_parameters_are_served_over_dds_as_ros2_param_sets_them(simulators, context):
    simulator = simulators('-r', '__ns:=/param', '-p', 'preset:=puma560')
    probe = Probe(context, '/param')
    try:
        probe.wait_for_subscriber(timeout=20.0)
        results = probe.set_parameters(preset='scara', max_joint_velocity=0.0)
        assert all(result.successful for result in results)
        refused = probe.set_parameters(theta=['x'])[0]
        assert not refused.successful and 'theta must be a list of numbers' in refused.reason
        assert probe.call('set').success
        assert probe.spin_until(lambda: probe.states and len(probe.states[-1].position) == 4)
    finally:
        probe.close()
    code, err = simulator.stop()
    assert code == 0, err


def test_arguments_rcl_cannot_parse_give_no_traceback_and_exit_1():
    result = subprocess.run([executable('dh_sim_node'), '--ros-args', '-p', 'frame_id:='],
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 1
    assert 'Traceback' not in result.stdout + result.stderr, result.stderr[-3000:]
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    # rcl logs its own line first; ours says what could not be parsed
    assert len(lines) <= 2 and 'bad command-line arguments' in lines[-1]


def test_commands_flow_during_a_dense_workspace_and_sigterm_ends_it_exit_0(
        simulators, context, tmp_path):
    arm = Robot(['revolute'] * MAX_JOINTS, [0.0] * MAX_JOINTS, [0.01] * MAX_JOINTS,
                [0.02] * MAX_JOINTS, [0.5] * MAX_JOINTS, [-3.0] * MAX_JOINTS,
                [3.0] * MAX_JOINTS)
    path = write_parameters_file(arm, tmp_path / 'arm.yaml', node_name='/**')
    simulator = simulators('--params-file', path,
                           '-p', f'workspace_samples:={MAX_WORKSPACE_SAMPLES}')
    probe = Probe(context)
    try:
        probe.wait_for_subscriber(timeout=20.0)
        sampling = probe.call_async('workspace', timeout=20.0)
        # the cloud is made in a process of its own
        assert probe.spin_until(lambda: workspace_workers(simulator.process.pid), 20.0)
        # the densest cloud of the largest arm takes seconds; the commands do not wait for it
        for position in (0.1, 0.2, 0.3):
            state = probe.command_and_wait(['joint1'], [position])
            assert state.position[0] == position
        assert not sampling.done()
    finally:
        probe.close()
    workers = workspace_workers(simulator.process.pid)
    assert len(workers) == 1
    code, err = simulator.stop(signal.SIGTERM)
    assert code == 0, err
    assert 'Traceback' not in err and 'Error' not in err, err[-3000:]
    assert not any(os.path.exists(f'/proc/{pid}') for pid in workers)


def workspace_workers(node_pid):
    """Return the pids of the ~/workspace worker processes of the node of ``node_pid``."""
    found = []
    for entry in os.listdir('/proc'):
        try:
            with open(f'/proc/{entry}/cmdline', 'rb') as cmdline:
                argv = cmdline.read().split(b'\0')
        except OSError:  # not a process, or one gone meanwhile
            continue
        if any(b'workspace_worker' in arg for arg in argv) and str(node_pid).encode() in argv:
            found.append(int(entry))
    return found


def test_sim_time_from_start_up_refuses_a_negative_or_backward_clock(simulators, context):
    from rosgraph_msgs.msg import Clock
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    simulator = simulators('-r', '__ns:=/sim', '-p', 'preset:=scara', '-p', 'use_sim_time:=true')
    probe = Probe(context, '/sim')
    clock = probe.node.create_publisher(Clock, '/clock', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))

    def tick(sec, nanosec=0):
        message = Clock()
        message.clock.sec, message.clock.nanosec = sec, nanosec
        clock.publish(message)
        probe.spin_for(0.1)
    try:
        probe.wait_for_subscriber(timeout=20.0)
        assert probe.spin_until(lambda: clock.get_subscription_count() > 0)
        # rclpy's own callback ended the node with a traceback here
        assert probe.spin_until(lambda: tick(-5) or '/clock refused: -5 s' in simulator.stderr())

        def stamp_of_command(position):
            probe.send(['joint1'], [position])
            assert probe.spin_until(
                lambda: probe.states and probe.states[-1].position[0] == position)
            stamp = probe.states[-1].header.stamp
            return stamp.sec, stamp.nanosec
        # /clock is best effort, depth 1: a tick is sent again until the node has taken it
        assert probe.spin_until(lambda: tick(7, 250) or stamp_of_command(0.2) == (7, 250))
        for _ in range(5):  # so that one of each is taken, however busy the node is
            tick(3)  # back in time: refused, the clock stays at 7 s
            tick(0, 2_000_000_000)
        assert stamp_of_command(0.4) == (7, 250)
        results = probe.set_parameters(use_sim_time=False)
        assert not results[0].successful and 'start-up only' in results[0].reason
        assert simulator.process.poll() is None
    finally:
        probe.close()
    code, err = simulator.stop()
    assert code == 0 and 'Traceback' not in err, err[-3000:]
    assert '/clock refused: -5 s 0 ns is not a time' in err and err.count('/clock refused') < 20


# From the exec to Python's own handler a signal still ends the process the kernel's way;
# once the launcher's main() has set its handlers, the launcher, and then rclpy, make it an
# ending with code 0. In between (a few ms: Python compiling the launcher and importing
# the few modules it needs first; more on a loaded machine) a Ctrl-C is Python's own
# KeyboardInterrupt, before any of the program's code has run.
SIGNAL_DELAYS = (0.05, 0.15, 0.25, 0.35, 0.5, 0.7, 1.0, 1.5, 2.5)  # s after the start
PROGRAMS_OWN = re.compile(r', in main\b|site-packages/dh_robot_sim/')


def ended_before_the_program_began(sig, code, err):
    """Return whether a signal ended the node before its launcher's main() ran."""
    if code != -sig:
        return False
    return err == '' or (sig == signal.SIGINT and err.startswith('Traceback (most recent ')
                         and err.endswith('\nKeyboardInterrupt\n')
                         and PROGRAMS_OWN.search(err) is None)


def test_a_controllers_file_for_real_hardware_runs_and_says_what_it_ignores(simulators):
    simulator = simulators('-p', 'preset:=puma560', '-p',
                           'joint_trajectory_controller:state_interfaces:=[position, effort]',
                           '-p', 'joint_trajectory_controller:interpolation_method:=none')
    deadline = time.monotonic() + 30.0
    while 'commands on /joint_commands' not in simulator.stderr():
        assert time.monotonic() < deadline and simulator.alive(), simulator.stderr()[-3000:]
        time.sleep(0.1)
    code, err = simulator.stop()
    assert code == 0 and 'Traceback' not in err, err[-3000:]
    ignored = [line for line in err.splitlines() if 'the simulator goes on as it can' in line]
    assert len(ignored) == 2, err
    assert 'state_interfaces: effort: the simulator offers position, velocity only' in err
    assert "interpolation_method: 'none': this controller interpolates by splines" in err


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_at_any_moment_of_start_up_or_run_ends_the_node_cleanly(simulators, sig):
    """Ctrl-C or SIGTERM while modules load, while the node is built, or while it runs."""
    for delay in SIGNAL_DELAYS:
        simulator = simulators('-p', 'preset:=puma560')
        time.sleep(delay)
        code, err = simulator.stop(sig, timeout=5.0)
        if ended_before_the_program_began(sig, code, err):
            continue
        assert code == 0, (delay, code, err[-3000:])
        assert 'Traceback' not in err and 'terminate' not in err, (delay, err[-3000:])


def test_without_control_msgs_and_tf2_msgs_the_node_says_so_in_one_line_and_runs(
        tmp_path, context):
    for package in ('control_msgs', 'tf2_msgs'):  # found before the venv's: a bare route
        (tmp_path / package).mkdir()
        (tmp_path / package / '__init__.py').write_text("raise ImportError('hidden')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        filter(None, [str(tmp_path), os.environ.get('PYTHONPATH')])))
    simulator = Simulator('-p', 'preset:=puma560', '-r', '__ns:=/bare', env=env)
    probe = Probe(context, '/bare')
    try:
        probe.wait_for_subscriber(timeout=20.0)
        q = np.radians([10, -20, 30, 0, 45, 0])
        np.testing.assert_allclose(probe.command_and_wait([], q).position, q)
        nodes = ('dh_sim_node', '_dh_sim_node_trajectories')
        # a graph query names only nodes discovered: both, first
        assert probe.spin_until(lambda: {(node, '/bare') for node in nodes} <= set(
            probe.node.get_node_names_and_namespaces()), 20.0)
        published = {name for node in nodes
                     for name, _ in probe.node.get_publisher_names_and_types_by_node(
                         node, '/bare')}
        assert '/bare/joint_states' in published
        assert not [name for name in published if name == '/tf' or 'controller' in name]
    finally:
        probe.close()
        code, err = simulator.stop()
    assert code == 0 and 'Traceback' not in err, err[-3000:]
    lines = [line for line in err.splitlines() if 'not installed' in line]
    assert len(lines) == 1, err
    assert 'control_msgs and tf2_msgs not installed: no FollowJointTrajectory, no /tf' in \
        lines[0] and 'make build' in lines[0]

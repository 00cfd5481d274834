"""dh_sim_node in-process: the node class in its own Context, over real DDS to a probe."""

import io
import math
import os
import re
import time

from builtin_interfaces.msg import Duration
from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.motion import MAX_TRAJECTORY_BYTES
from dh_robot_sim.parameters import (parameter_problem, PARAMETERS, robot_from_parameters,
                                     ROBOT_PARAMETERS, robot_to_parameters)
from dh_robot_sim.presets import write_parameters_file
from dh_robot_sim.ros import conversions as conversions_module
from dh_robot_sim.ros import node as node_module
from dh_robot_sim.ros.conversions import matrix_to_pose, pose_to_matrix
from dh_robot_sim.ros.lifecycle import StartupError
from dh_robot_sim.ros.node import DhSimNode
from dh_robot_sim.urdf import robot_to_urdf
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from ros_harness import Probe
from sensor_msgs.msg import JointState
from strategies import robots
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker
import yourdfpy

pytestmark = pytest.mark.ros


def take_trajectory(node, serialized):
    """Give ``node`` a serialized joint_trajectory, as its helper thread does, at once."""
    node._trajectories.follow(node._trajectories.unpack(serialized))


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


@pytest.mark.parametrize('preset', PRESETS)
def test_each_preset_loads_and_fills_the_table(sim, preset):
    node, probe = sim(preset=preset)
    robot = load_preset(preset)
    assert node.robot == robot
    assert list(node.get_parameter('joint_types').value) == list(robot.joint_types)
    np.testing.assert_allclose(node.get_parameter('joint_max').value, robot.upper)
    assert node.get_parameter('convention').value == robot.convention
    assert probe.spin_until(lambda: probe.states and probe.poses)
    np.testing.assert_allclose(probe.states[-1].position, robot.home)


def test_named_partial_and_unnamed_commands(sim):
    node, probe = sim(preset='puma560')
    state = probe.command_and_wait(['joint2', 'joint5'], [0.5, -0.25])
    expected = np.array([0.0, 0.5, 0.0, 0.0, -0.25, 0.0])
    np.testing.assert_allclose(state.position, expected)
    assert list(state.name) == [f'joint{i}' for i in range(1, 7)]
    q = np.radians([-60, 30, -10, -20, 90, -180])
    state = probe.command_and_wait([], q)
    np.testing.assert_allclose(state.position, q)
    # pose and transform come from the same callback, for the same q
    assert probe.spin_until(lambda: len(probe.transforms) and np.allclose(
        np.reshape(probe.transforms[-1].data, (4, 4)), load_preset('puma560').fk(q)))
    np.testing.assert_allclose(pose_to_matrix(probe.poses[-1].pose), load_preset('puma560').fk(q),
                               atol=1e-9)
    assert probe.poses[-1].header.frame_id == 'world'
    layout = probe.transforms[-1].layout.dim
    assert [(d.label, d.size, d.stride) for d in layout] == [('rows', 4, 16), ('cols', 4, 4)]


def test_out_of_limit_values_are_clamped_with_a_warning(sim, capfd):
    node, probe = sim(preset='puma560')
    state = probe.command_and_wait(['joint1'], [4.0])
    assert state.position[0] == pytest.approx(math.radians(160))
    err = capfd.readouterr().err
    assert 'joint1' in err and 'clamped' in err
    assert f'{4.0 - math.radians(160):.6g}' in err


def test_unknown_names_are_skipped_and_named(sim, capfd):
    node, probe = sim(preset='puma560')
    state = probe.command_and_wait(['elbow_typo', 'joint3'], [1.0, -0.5])
    np.testing.assert_allclose(state.position, [0, 0, -0.5, 0, 0, 0])
    assert 'elbow_typo' in capfd.readouterr().err


@pytest.mark.parametrize('names, positions, words', [
    ([], [], 'empty'),
    (['joint1'], [float('nan')], 'nan'),
    ([], [0.0, 0.0, float('inf'), 0.0, 0.0, 0.0], 'inf'),
    (['joint1', 'joint2'], [0.1], '2 names but 1 positions'),
    (['joint1', 'joint1'], [0.1, 0.2], 'more than once: joint1'),
    ([], [0.1, 0.2], '2 positions without names, expected 6'),
    (['nobody'], [0.3], "no known joint among 'nobody'"),
])
def test_bad_commands_move_nothing_and_say_why(sim, capfd, names, positions, words):
    node, probe = sim(preset='puma560')
    probe.command_and_wait(['joint4'], [0.3])
    before = node.q.copy()
    count = len(probe.states)
    probe.send(names, positions)
    # commands are applied in order: once the next one shows, the bad one was handled
    state = probe.command_and_wait(['joint4'], [0.4])  # still alive and obeying
    assert state.position[3] == pytest.approx(0.4)
    assert all(np.allclose(s.position, before) for s in probe.states[count:-1])
    assert words in capfd.readouterr().err


def test_home_random_and_their_answers(sim):
    node, probe = sim(preset='stanford')
    robot = load_preset('stanford')
    probe.command_and_wait(['joint1'], [1.0])
    answer = probe.call('random')
    assert answer.success and 'joint3=' in answer.message
    commanded = [1.0, 0, 0.5, 0, 0, 0]
    assert probe.spin_until(lambda: not np.allclose(probe.states[-1].position, commanded))
    q = np.array(probe.states[-1].position)
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
    answer = probe.call('home')
    assert answer.success and 'home' in answer.message
    assert probe.spin_until(lambda: np.allclose(probe.states[-1].position, robot.home))


def test_set_builds_the_robot_from_parameters(sim):
    node, probe = sim(preset='puma560')
    assert probe.spin_until(lambda: probe.markers and probe.descriptions)
    node.set_parameters([Parameter('preset', value='scara')])
    answer = probe.call('set')
    assert answer.success, answer.message
    assert node.robot == load_preset('scara')
    assert probe.spin_until(lambda: len(probe.states[-1].position) == 4)
    assert probe.spin_until(lambda: any(m.markers and m.markers[0].action == Marker.DELETEALL
                                        for m in probe.markers[1:]))
    assert probe.spin_until(lambda: len(probe.descriptions) >= 2)
    assert 'prismatic' in probe.descriptions[-1].data


def test_table_parameters_take_effect_on_set_only(sim):
    node, probe = sim(preset='planar_3r')
    node.set_parameters_atomically([Parameter('a', value=[0.5, 0.5, 0.5])])
    assert node.robot == load_preset('planar_3r')
    assert probe.call('set').success
    np.testing.assert_allclose(node.robot.a, [0.5, 0.5, 0.5])
    np.testing.assert_allclose(node.robot.fk(node.robot.home)[:3, 3], [1.5, 0, 0], atol=1e-12)
    # one at a time: inconsistent in between, consistent on set; integers accepted
    node.set_parameters([Parameter('joint_types', value=['revolute', 'prismatic'])])
    for name, value in (('joint_names', ['turn', 'slide']), ('theta', [0, 0]),
                        ('d', [0.0, 0.2]), ('a', [0.3, 0.0]), ('alpha', [0, 0]),
                        ('joint_min', [-1, 0]), ('joint_max', [1.0, 0.5])):
        assert node.set_parameters([Parameter(name, value=value)])[0].successful
    assert probe.call('set').success
    assert node.robot.joint_names == ('turn', 'slide')
    np.testing.assert_allclose(node.robot.home, [0.0, 0.2])


def test_a_refused_set_keeps_the_running_robot(sim):
    node, probe = sim(preset='puma560')
    probe.command_and_wait(['joint2'], [0.7])
    running, q = node.robot, node.q.copy()
    node.set_parameters([Parameter('joint_min', value=[0.0, 0.0, 0.0, 0.0, 0.0, 9.0])])
    answer = probe.call('set')
    assert not answer.success
    assert "joint 6 ('joint6')" in answer.message and 'joint_min' in answer.message
    assert node.robot is running
    np.testing.assert_array_equal(node.q, q)
    node.set_parameters([Parameter('d', value=[0.0])])
    answer = probe.call('set')
    assert not answer.success and 'd: 1 values for 6 joints' in answer.message


def test_wrong_parameter_types_and_unknown_presets_are_refused(sim):
    node, probe = sim()
    result = node.set_parameters([Parameter('theta', value=['a'])])[0]
    assert not result.successful and 'theta' in result.reason
    result = node.set_parameters([Parameter('preset', value='no_such_robot')])[0]
    assert not result.successful and 'no_such_robot' in result.reason
    assert node.get_parameter('preset').value == 'default'


def test_the_node_declares_exactly_the_parameter_table(sim):
    node, probe = sim(preset='puma560')
    declared = node.list_parameters([], 0).names
    assert set(declared) - {'use_sim_time', 'start_type_description_service'} == \
        {spec.name for spec in PARAMETERS}
    for spec in PARAMETERS:
        descriptor = node.describe_parameter(spec.name)
        assert descriptor.description == spec.description, spec.name
        assert descriptor.read_only == spec.read_only, spec.name
        assert descriptor.dynamic_typing == spec.dynamic_typing, spec.name
        if spec.name not in ROBOT_PARAMETERS + ('preset',):
            assert node.get_parameter(spec.name).value == spec.default, spec.name
    # the table's check refuses at run time with its own reason
    for name, value in (('publish_rate', 0.0), ('workspace_samples', 0), ('joint_names', [1])):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful
        assert result.reason == parameter_problem(name, value) or 'read-only' in result.reason


def test_a_table_parameter_given_beside_the_preset_keeps_its_value(sim):
    node, probe = sim(preset='scara', base_xyz=[1.5, 0.0, 0.0], joint_max=[2.0, 2.0, 0.1, 3.0])
    scara = load_preset('scara')
    np.testing.assert_allclose(node.robot.base[:3, 3], [1.5, 0.0, 0.0])
    np.testing.assert_allclose(node.robot.upper, [2.0, 2.0, 0.1, 3.0])
    np.testing.assert_allclose(node.robot.lower, scara.lower)  # the rest is the preset's
    assert probe.set_parameters(preset='puma560')[0].successful  # at run time it fills all
    assert probe.spin_until(lambda: node.get_parameter('base_xyz').value == [0.0, 0.0, 0.0]
                            and len(node.get_parameter('joint_max').value) == 6)


def test_robot_description_gives_the_same_pose_as_fk(sim):
    for preset in ('puma560', 'puma560_modified', 'stanford'):
        node, probe = sim(namespace=f'/{preset}', preset=preset, base_xyz=[0.1, 0.2, 0.3],
                          tool_xyz=[0.0, 0.0, 0.05], tool_rpy=[0.0, 0.3, 0.0])
        assert probe.spin_until(lambda: probe.descriptions)
        urdf = yourdfpy.URDF.load(io.StringIO(probe.descriptions[-1].data),
                                  build_scene_graph=True, load_meshes=False)
        assert [j.name for j in urdf.robot.joints if j.type != 'fixed'] == \
            list(node.robot.joint_names)
        rng = np.random.default_rng(5)
        for _ in range(5):
            q = node.robot.random(rng)
            urdf.update_cfg(dict(zip(node.robot.joint_names, q)))
            np.testing.assert_allclose(urdf.get_transform('tool', 'world'), node.robot.fk(q),
                                       atol=1e-9)


def test_markers_are_latched_with_deleteall_first(sim):
    node, probe = sim(preset='example2')
    assert probe.spin_until(lambda: probe.markers)  # latched: a late joiner gets them
    count = len(probe.markers)
    assert probe.call('set').success
    rebuilt = [m.markers for m in probe.markers[count:] if m.markers[0].action == Marker.DELETEALL]
    assert probe.spin_until(lambda: rebuilt or rebuilt.extend(
        m.markers for m in probe.markers[count:] if m.markers[0].action == Marker.DELETEALL))
    first = rebuilt[0]
    for marker in first[1:]:
        assert marker.ns and marker.header.frame_id == 'world'
        assert min(marker.scale.x, marker.scale.y, marker.scale.z) > 0 and marker.color.a > 0
        o = marker.pose.orientation
        assert math.isclose(o.x ** 2 + o.y ** 2 + o.z ** 2 + o.w ** 2, 1.0, rel_tol=1e-9)
    # a move updates poses only: same markers, no DELETEALL
    probe.command_and_wait(['joint1'], [1.0])
    count = len(probe.markers)
    assert probe.spin_until(lambda: len(probe.markers) > count)
    moved = probe.markers[-1].markers
    keys = [(m.ns, m.id) for m in first[1:]]
    moving = [key for key in keys if key[0] not in ('room', 'base')]
    # only what moves, unless this was the whole refresh of each second
    assert [(m.ns, m.id) for m in moved] in (moving, keys)
    links = next(m for m in moved if m.ns == 'links')
    bodies = BodyModel(node.robot).segments(node.robot.frames(node.q)).reshape(-1, 3)
    np.testing.assert_allclose([(p.x, p.y, p.z) for p in links.points], bodies, atol=1e-12)
    red = next(m for m in moved if m.ns == 'projection' and m.id == 0)
    np.testing.assert_allclose([red.pose.position.x, red.pose.position.y, red.pose.position.z],
                               node.robot.fk(node.q)[:3, 3], atol=1e-12)


def test_a_late_joiner_after_moves_has_the_whole_robot_within_a_second(sim, context):
    node, probe = sim(preset='puma560')
    for value in (0.2, 0.4, 0.6):
        probe.command_and_wait(['joint1'], [value])
    # the moves left a partial array latched: no room, which a move never resends
    assert probe.spin_until(lambda: probe.markers[-1].markers[0].action != Marker.DELETEALL
                            and all(m.ns != 'room' for m in probe.markers[-1].markers))
    late = Probe(context, extra_nodes=[node])  # it spins the simulator too: the refresh
    try:
        assert late.spin_until(lambda: any(m.ns == 'room' for a in late.markers
                                           for m in a.markers), timeout=10.0)
        standing = {(m.ns, m.id) for a in late.markers for m in a.markers}
        assert {('base', 0), ('room', 0), ('links', 0), ('projection', 0)} <= standing
    finally:
        late.close()


def test_bad_startup_table_raises_one_line(context):
    overrides = [Parameter('joint_types', value=['revolute']), Parameter('theta', value=[0.0]),
                 Parameter('d', value=[0.0]), Parameter('a', value=[1.0]),
                 Parameter('alpha', value=[0.0]), Parameter('joint_min', value=[0.5]),
                 Parameter('joint_max', value=[1.0])]
    with pytest.raises(StartupError) as error:
        DhSimNode(context=context, parameter_overrides=overrides)
    assert str(error.value) == "joint 1 ('joint1'): home theta (0) is outside the limits [0.5, 1]"


@pytest.mark.parametrize('preset', ['default', 'puma560', 'example1', 'example2', 'example3'])
def test_params_file_through_rcl_gives_exactly_the_preset(preset):
    path = os.path.join(os.path.dirname(__file__), '..', 'config', f'{preset}.yaml')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['dh_sim_node', '--ros-args', '--params-file', path])
    try:
        node = DhSimNode(context=ctx)
        assert node.robot == load_preset(preset)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_markers_refresh_when_idle_and_are_rate_limited_under_commands(sim):
    node, probe = sim(preset='planar_3r', marker_rate=5.0)
    assert probe.spin_until(lambda: probe.markers)
    count = len(probe.markers)
    # with nothing moving, the whole array comes again (once a second)
    assert probe.spin_until(lambda: len(probe.markers) >= count + 2, timeout=15.0)
    count, start = len(probe.markers), time.monotonic()
    for k in range(100):
        probe.send(['joint1'], [0.01 * k])
        probe.spin_for(0.01)
    assert probe.spin_until(lambda: probe.states[-1].position[0] == pytest.approx(0.99))
    tip = load_preset('planar_3r').fk([0.99, 0.0, 0.0])[:3, 3]
    assert probe.spin_until(lambda: any(  # the markers follow to the last command
        m.ns == 'projection' and m.id == 0 and np.allclose(
            (m.pose.position.x, m.pose.position.y), tip[:2], atol=1e-9)
        for m in probe.markers[-1].markers))
    elapsed = time.monotonic() - start
    published = len(probe.markers) - count
    assert published <= 5.0 * elapsed + 2  # a timer at marker_rate, not one per command


def test_a_burst_of_commands_is_applied_in_order_in_one_wake_up(sim):
    node, probe = sim(preset='planar_3r')
    states = []
    probe.node.create_subscription(JointState, 'joint_states',
                                   lambda state: states.append(state.position[0]), 200)
    assert probe.spin_until(lambda: node._state.joint_states.get_subscription_count() >= 2)
    burst = [round(0.01 * k, 2) for k in range(1, 61)]  # more than rclpy's usual depth of 10
    # a reader of our own beside the node's, in a context the test does not spin with it
    witness_context = rclpy.Context()
    rclpy.init(context=witness_context)
    witness = rclpy.create_node('witness', context=witness_context)
    seen = []
    witness.create_subscription(JointState, 'joint_commands', seen.append, 200)
    executor = rclpy.executors.SingleThreadedExecutor(context=witness_context)
    executor.add_node(witness)
    # a writer that keeps the whole burst: one of depth 10 may overwrite unacknowledged ones
    commands = probe.node.create_publisher(JointState, 'joint_commands', len(burst))
    try:
        deadline = time.monotonic() + 10.0
        while commands.get_subscription_count() < 2 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for value in burst:
            commands.publish(JointState(name=['joint1'], position=[value]))
        while len(seen) < len(burst) and time.monotonic() < deadline + 20.0:
            executor.spin_once(timeout_sec=0.05)
        assert len(seen) == len(burst)
        time.sleep(0.2)  # DDS has delivered to every reader by now; a margin for the other
    finally:
        executor.shutdown()
        witness.destroy_node()
        rclpy.try_shutdown(context=witness_context)
    node._on_command(JointState(name=['joint1'], position=[0.0]))
    assert node.q[0] == burst[-1]  # one callback took the whole queue
    assert probe.spin_until(lambda: burst[-1] in states)
    applied = [value for value in states if value in burst]
    assert applied == burst  # each one applied and published, in order


def test_periodic_states_wait_while_commands_publish_faster(sim):
    # the mechanism, not a rate (bench/throughput.py measures rates): at rest the state
    # repeats on a publish_rate timer, and every applied command restarts that timer
    node, probe = sim(preset='planar_3r', publish_rate=4.0)
    assert node._state_timer.timer_period_ns == 250_000_000
    probe.command_and_wait(['joint1'], [0.3])
    assert all(s.position[0] == 0.3 for s in next_states(probe, 3))  # at rest: repeats
    for value in (0.1, 0.2, 0.3):
        # let the timer run down (nothing spins the node here), then command
        deadline = time.monotonic() + 10.0
        while node._state_timer.time_until_next_call() > 125_000_000:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        node._on_command(JointState(name=['joint1'], position=[value]))
        assert node._state_timer.time_until_next_call() > 0.9 * 250_000_000  # restarted


def test_unwatched_markers_are_not_republished_and_a_late_joiner_gets_them_current(context):
    node = DhSimNode(context=context, parameter_overrides=[Parameter('preset', value='puma560')])
    published = []
    marker_pub = node._markers.publisher
    marker_pub.publish = lambda array, publish=marker_pub.publish: (
        published.append(array), publish(array))
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    late = None
    try:
        deadline = time.monotonic() + 2.0
        while not published and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert len(published) == 1  # the robot's markers, latched once installed
        node._on_command(JointState(name=['joint1'], position=[0.7]))
        deadline = time.monotonic() + 2.5
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert len(published) == 1  # nothing each second for no one
        late = Probe(context, extra_nodes=[node])
        assert late.spin_until(lambda: any(m.ns == 'room' and m.action == Marker.ADD
                                           for a in late.markers[1:] for m in a.markers),
                               timeout=3.0)
        current = next(m for m in late.markers[-1].markers if m.ns == 'links')
        bodies = BodyModel(node.robot).segments(node.robot.frames(node.q)).reshape(-1, 3)
        np.testing.assert_allclose([(p.x, p.y, p.z) for p in current.points], bodies,
                                   atol=1e-12)
    finally:
        if late is not None:
            late.close()
        executor.shutdown()
        node.destroy_node()


def test_workspace_service_publishes_the_latched_cloud_and_its_box(sim, context):
    node, probe = sim(preset='cylindrical', workspace_samples=3000)
    answer = probe.call('workspace')
    assert answer.success
    assert answer.message.startswith('workspace: 3000 samples; bounding box (m): ')
    box = {axis: (float(lo), float(hi)) for axis, lo, hi in re.findall(
        r'([xyz]) \[(-?[\d.]+), (-?[\d.]+)\]', answer.message)}
    # Spong's RPP arm reaches a hollow cylinder: radius 0.2..0.8 m, z 0.5..1.1 m.
    assert box['x'] == pytest.approx((-0.8, 0.8), abs=0.03)
    assert box['z'] == pytest.approx((0.5, 1.1), abs=0.02)
    assert probe.spin_until(lambda: probe.workspaces)
    delete_all, cloud = probe.workspaces[-1].markers
    assert delete_all.action == Marker.DELETEALL
    assert (cloud.ns, cloud.type, cloud.header.frame_id) == ('workspace', Marker.POINTS, 'world')
    assert len(cloud.points) == len(cloud.colors) == 3000
    assert min(cloud.scale.x, cloud.scale.y) > 0 and cloud.color.a > 0
    points = np.array([(p.x, p.y, p.z) for p in cloud.points])
    radius = np.hypot(points[:, 0], points[:, 1])
    assert radius.min() >= 0.2 - 1e-9 and radius.max() <= 0.8 + 1e-9
    assert (points[:, 2].min(), points[:, 2].max()) == pytest.approx(box['z'], abs=6e-4)

    late = Probe(context, extra_nodes=[])
    try:
        assert late.spin_until(lambda: late.workspaces)
        assert len(late.workspaces[-1].markers[1].points) == 3000
    finally:
        late.close()

    assert probe.call('set').success
    assert probe.spin_until(lambda: len(probe.workspaces[-1].markers) == 1)
    assert probe.workspaces[-1].markers[0].action == Marker.DELETEALL


def test_destroying_the_node_ends_its_workspace_worker(context):
    node = DhSimNode(context=context, parameter_overrides=[
        Parameter('preset', value='scara'), Parameter('workspace_samples', value=100)])
    probe = Probe(context, extra_nodes=[node])
    try:
        assert probe.call('workspace').success
        pid = node._workspace._worker._process.pid
        assert os.path.exists(f'/proc/{pid}')
    finally:
        probe.close()
        node.destroy_node()
    assert not os.path.exists(f'/proc/{pid}')  # killed and reaped


def test_a_cloud_sampled_for_the_robot_set_away_meanwhile_is_discarded(sim):
    arm = Robot(['revolute'] * 100, [0.0] * 100, [0.01] * 100, [0.02] * 100, [0.5] * 100,
                [-3.0] * 100, [3.0] * 100)
    node, probe = sim(workspace_samples=200000, **robot_to_parameters(arm))
    sampling = probe.call_async('workspace')
    probe.spin_for(0.5)  # the helper is sampling: 200,000 poses of 100 joints take seconds
    assert not sampling.done()
    node.set_parameters([Parameter('preset', value='puma560')])
    assert probe.call('set').success
    assert probe.spin_until(sampling.done, timeout=60.0)
    answer = sampling.result()
    assert not answer.success and answer.message.startswith('workspace discarded: another robot')
    assert not any(len(array.markers) > 1 for array in probe.workspaces)  # no cloud went out


@pytest.mark.parametrize('value', [0, -3, 2.5, 'many'])
def test_bad_workspace_samples_are_refused(sim, value):
    node, _ = sim()
    result = node.set_parameters([Parameter('workspace_samples', value=value)])[0]
    assert not result.successful
    assert result.reason == 'workspace_samples must be an integer of at least 1, at most 200,000'
    assert node.get_parameter('workspace_samples').value == 20000


# ----------------------------------------------------------------------------- beyond the seed
QN = np.array([0.0, math.pi / 4, -math.pi, 0.0, math.pi / 4, 0.0])


def pose_message(transform, frame_id='world'):
    """Return a PoseStamped of a 4x4 pose."""
    message = PoseStamped(pose=matrix_to_pose(transform))
    message.header.frame_id = frame_id
    return message


def test_manipulability_is_published_with_each_pose(sim):
    node, probe = sim(preset='puma560')
    probe.command_and_wait([], QN)
    assert probe.spin_until(lambda: probe.manipulability and abs(
        probe.manipulability[-1].data - 0.0786) < 5e-5)  # Corke's maniplty(p560, qn)


def test_target_pose_moves_the_end_effector_there(sim):
    node, probe = sim(preset='puma560')
    puma = load_preset('puma560')
    goal = np.radians([-60, 30, -10, -20, 90, -180])
    probe.spin_until(lambda: probe.states)
    probe.targets.publish(pose_message(puma.fk(goal)))
    assert probe.spin_until(lambda: probe.states and np.allclose(
        puma.fk(probe.states[-1].position), puma.fk(goal), atol=1e-9))
    q = np.array(probe.states[-1].position)
    assert np.all(q >= puma.lower) and np.all(q <= puma.upper)
    assert probe.spin_until(lambda: np.allclose(
        pose_to_matrix(probe.poses[-1].pose), puma.fk(goal), atol=1e-6))


def test_target_pose_in_a_planar_arm_matches_the_position(sim):
    node, probe = sim(preset='planar_3r')
    probe.spin_until(lambda: probe.states)
    target = np.eye(4)
    target[:3, 3] = (0.3, 0.5, 0.0)
    probe.targets.publish(pose_message(target, frame_id=''))
    assert probe.spin_until(lambda: probe.poses and np.allclose(
        [probe.poses[-1].pose.position.x, probe.poses[-1].pose.position.y], [0.3, 0.5],
        atol=1e-9))


@pytest.mark.parametrize('frame, position, words', [
    ('world', (3.0, 0.0, 0.5), 'target_pose unreachable, the robot stays where it is: residual'),
    ('map', (0.3, 0.1, 0.2), "target_pose refused: frame 'map' is not frame_id 'world'"),
    ('world', (math.nan, 0.0, 0.0), 'target_pose refused: a NaN'),
])
def test_bad_target_poses_leave_the_robot_where_it_is(sim, capfd, frame, position, words):
    node, probe = sim(preset='puma560')
    start = probe.command_and_wait([], QN).position
    target = np.eye(4)
    target[:3, 3] = position
    probe.targets.publish(pose_message(target, frame))
    spin_until_logged(probe, capfd, words)
    assert all(np.allclose(s.position, start) for s in next_states(probe, 2))


def test_max_joint_velocity_moves_toward_commands_at_that_speed(sim):
    node, probe = sim(preset='puma560', max_joint_velocity=[1.0, 0.5, 0.0, 0.0, 0.0, 0.0])
    probe.spin_until(lambda: probe.states)
    probe.states.clear()
    probe.send(['joint1', 'joint2', 'joint3'], [0.6, -0.2, 0.3])
    assert probe.spin_until(lambda: probe.states and np.allclose(
        probe.states[-1].position[:3], [0.6, -0.2, 0.3]), timeout=10.0)
    moving = [s for s in probe.states if not np.allclose(s.position[:2], 0.0)]
    times = np.array([s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec for s in moving])
    positions = np.array([s.position for s in moving])
    assert len(moving) > 20  # published along the way, at about sim_rate
    assert times[-1] - times[0] > 0.5  # 0.6 rad at 1 rad/s, 0.2 at 0.5 rad/s: never faster
    # Over any span, no faster than the limit. A stamp is taken after its step, by a delay
    # the machine's load sets, so allow 50 ms of it per span; the exact per-step law is
    # tested on Motion itself (test_motion.py).
    for lag in (1, 10):
        travel = np.abs(positions[lag:, :2] - positions[:-lag, :2])
        allowed = (times[lag:] - times[:-lag] + 0.05)[:, None] * np.array([1.0, 0.5])
        assert np.all(travel <= allowed * 1.05)
    assert positions[0, 2] == pytest.approx(0.3)  # 0 = instantaneous


def test_max_joint_velocity_is_checked_against_the_robot(sim):
    node, probe = sim(preset='puma560')
    for value, words in (([1.0, 2.0], 'max_joint_velocity: 2 values for 6 joints'),
                         (-1.0, 'is not a speed >= 0'), (['fast'], 'a number or a list')):
        result = node.set_parameters([Parameter('max_joint_velocity', value=value)])[0]
        assert not result.successful and words in result.reason
    assert node.set_parameters([Parameter('max_joint_velocity', value=[0.5] * 6)])[0].successful
    node.set_parameters([Parameter('preset', value='scara')])
    answer = probe.call('set')
    assert not answer.success and '6 values for 4 joints' in answer.message
    assert node.robot == load_preset('puma560')


def test_bad_max_joint_velocity_at_start_up_is_one_line(context):
    with pytest.raises(StartupError) as error:
        DhSimNode(context=context, parameter_overrides=[
            Parameter('preset', value='scara'), Parameter('max_joint_velocity', value=[1.0, 2.0])])
    assert str(error.value) == ('max_joint_velocity: 2 values for 4 joints '
                                '(give one for all, or one per joint)')


def trajectory_message(names, points):
    """Return a JointTrajectory of (seconds, positions, velocities) points."""
    message = JointTrajectory(joint_names=list(names))
    for seconds, positions, velocities in points:
        message.points.append(JointTrajectoryPoint(
            positions=list(positions), velocities=list(velocities),
            time_from_start=Duration(sec=int(seconds), nanosec=int(round(seconds % 1 * 1e9)))))
    return message


def test_joint_trajectory_is_followed_in_time(sim):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    probe.states.clear()
    sent = time.monotonic()
    probe.trajectories.publish(trajectory_message(['joint2', 'joint1'], [
        (0.4, [0.2, -0.4], []), (0.8, [0.4, 0.4], [])]))
    assert probe.spin_until(lambda: probe.states and np.allclose(
        probe.states[-1].position[:2], [0.4, 0.4]), timeout=10.0)
    assert time.monotonic() - sent > 0.7
    states = np.array([s.position for s in probe.states])
    # it passed through point 0 (joint1 -0.4, joint2 0.2) on its way
    assert np.min(states[:, 0]) == pytest.approx(-0.4, abs=0.05)
    assert np.max(np.abs(states[:, 2:])) == 0.0  # the other joints hold


def test_a_new_trajectory_replaces_the_old_and_an_empty_one_stops(sim):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    probe.trajectories.publish(trajectory_message(['joint1'], [(5.0, [1.0], [])]))
    assert probe.spin_until(lambda: probe.states[-1].position[0] > 0.05)
    probe.trajectories.publish(trajectory_message(['joint1'], [(0.3, [-0.2], [0.0])]))
    assert probe.spin_until(lambda: np.isclose(probe.states[-1].position[0], -0.2))
    assert all(np.isclose(s.position[0], -0.2) for s in next_states(probe, 3))  # it ended
    probe.trajectories.publish(trajectory_message(['joint1'], [(5.0, [1.0], [])]))
    assert probe.spin_until(lambda: probe.states[-1].position[0] > 0.0)
    probe.trajectories.publish(trajectory_message(['joint1'], []))
    assert probe.spin_until(lambda: node._motion_timer is None)  # stopped
    held = node.q[0]
    assert all(s.position[0] == held for s in next_states(probe, 3)) and held < 0.5


def test_malformed_trajectory_is_refused_and_nothing_moves(sim, capfd):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    probe.trajectories.publish(trajectory_message(['joint1', 'wrist'], [(1.0, [0.5, 0.5], [])]))
    spin_until_logged(probe, capfd, 'joint_trajectory refused: unknown joint(s) wrist')
    assert all(np.allclose(s.position, 0.0) for s in next_states(probe, 2))


def test_a_trajectory_of_too_many_points_is_refused_before_it_is_unpacked(sim, capfd,
                                                                          monkeypatch):
    node, probe = sim(preset='puma560')
    probe.spin_until(lambda: probe.states)
    unpacked = []
    real = conversions_module.deserialize_message
    monkeypatch.setattr(conversions_module, 'deserialize_message',
                        lambda *args: unpacked.append(1) or real(*args))
    # 2001 empty points: far under the byte bound, so only the count can refuse it
    many = trajectory_message(['joint1'], [(k + 1.0, [], []) for k in range(2001)])
    assert len(serialize_message(many)) < MAX_TRAJECTORY_BYTES
    logged = []

    def refused():  # sent again until heard: a reader just matched may miss the first
        if not len(logged) % 20:
            probe.trajectories.publish(many)
        logged.append(capfd.readouterr().err)
        return ('joint_trajectory refused: 2,001 points, more than the 2,000 a trajectory '
                'may have') in ''.join(logged)
    assert probe.spin_until(refused, 20.0)
    assert unpacked == []
    probe.trajectories.publish(trajectory_message(['joint1'], [(0.2, [0.5], [])]))
    assert probe.spin_until(lambda: probe.states[-1].position[0] == 0.5)
    assert unpacked == [1]


@pytest.mark.parametrize('preset, summary', [('stanford', 'Robot(6 joints RRPRRR, standard D-H)'),
                                             ('gen3', 'Robot(7 joints RRRRRRR, standard D-H)')])
def test_save_writes_a_params_file_that_loads_back_to_the_identical_robot(sim, tmp_path,
                                                                          preset, summary):
    path = tmp_path / 'saved' / 'arm.yaml'
    path.parent.mkdir()
    node, probe = sim(preset=preset, base_rpy=[0.1, -0.2, 0.3], base_xyz=[1.0, 2.0, 0.5],
                      tool_rpy=[0.0, 0.4, 0.0], save_path=str(path))
    answer = probe.call('save')
    assert answer.success and answer.message == str(path)
    text = path.read_text()
    assert text.startswith(f'# {preset}: {summary}, saved by')
    assert 'joint_offset: [' in text  # written out whole, zeros too
    assert os.listdir(path.parent) == ['arm.yaml']  # no temporary left
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['dh_sim_node', '--ros-args', '--params-file', str(path)])
    try:
        loaded = DhSimNode(context=ctx)
        assert loaded.robot == node.robot  # bit for bit, base and tool included
        loaded.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    assert load_preset(str(path)) == node.robot  # as preset:=FILE loads it


def test_save_defaults_to_ros_home_by_robot_name_and_reports_failure(sim, tmp_path,
                                                                     monkeypatch):
    monkeypatch.setenv('HOME', str(tmp_path))
    node, probe = sim(preset='scara', robot_name='cobra')
    answer = probe.call('save')
    expected = tmp_path / '.ros' / 'dh_robot_sim' / 'cobra.yaml'
    assert answer.success and answer.message == str(expected) and expected.exists()
    node.set_parameters([Parameter('robot_name', value=''), Parameter('save_path', value='')])
    assert probe.call('save').message == str(tmp_path / '.ros' / 'dh_robot_sim' / 'scara.yaml')
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    node.set_parameters([Parameter('save_path', value=str(blocker / 'robot.yaml'))])
    answer = probe.call('save')
    assert not answer.success
    assert answer.message == (f'save refused: {blocker}: no such folder (~/save makes only '
                              'its default folder, ~/.ros/dh_robot_sim)')
    node.set_parameters([Parameter('save_path', value=str(tmp_path / 'new' / 'robot.yaml'))])
    assert not probe.call('save').success and not (tmp_path / 'new').exists()
    node.set_parameters([Parameter('save_path', value=str(tmp_path / ('x' * 300 + '.yaml')))])
    answer = probe.call('save')
    assert not answer.success and answer.message.startswith('save failed: ')


def test_save_never_writes_over_a_file_it_did_not_write(sim, tmp_path):
    notes = tmp_path / 'notes.txt'
    notes.write_text('my notes\n')
    node, probe = sim(preset='puma560', save_path=str(notes))
    answer = probe.call('save')
    assert not answer.success
    assert answer.message.startswith(f'save refused: {notes} exists and is not a robot saved')
    assert notes.read_text() == 'my notes\n' and os.listdir(tmp_path) == ['notes.txt']
    ours = tmp_path / 'arm.yaml'
    node.set_parameters([Parameter('save_path', value=str(ours))])
    assert probe.call('save').success and probe.call('save').success
    assert sorted(os.listdir(tmp_path)) == ['arm.yaml', 'arm.yaml.bak', 'notes.txt']


# ----------------------------------------------------------------------------- fuzzing
@pytest.fixture(scope='module')
def fuzz_node():
    """Yield one puma560 node in a Context of its own, for many hypothesis examples."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = DhSimNode(context=ctx, parameter_overrides=[Parameter('preset', value='puma560')])
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
joint_name = st.one_of(st.sampled_from([f'joint{i}' for i in range(1, 8)]),
                       st.text(max_size=8))
PUMA_NAMES = [f'joint{i}' for i in range(1, 7)]


def assert_sane(node):
    """Assert the state is finite, inside the limits, and gives finite poses."""
    assert node.q.shape == (6,) and np.all(np.isfinite(node.q))
    assert np.all(node.q >= node.robot.lower) and np.all(node.q <= node.robot.upper)
    assert np.all(np.isfinite(node.robot.fk(node.q)))
    assert math.isfinite(node.robot.manipulability(node.q))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(PUMA_NAMES), min_size=1, max_size=6, unique=True), st.data())
def test_fuzzed_good_joint_commands_move_exactly_the_named_joints(fuzz_node, names, data):
    values = data.draw(st.lists(st.floats(-10.0, 10.0), min_size=len(names),
                                max_size=len(names)))
    before = fuzz_node.q.copy()
    fuzz_node._on_command(JointState(name=names, position=values))
    expected = before.copy()
    for name, value in zip(names, values):  # by hand: put in, clip to that joint's limits
        i = PUMA_NAMES.index(name)
        expected[i] = min(max(value, fuzz_node.robot.lower[i]), fuzz_node.robot.upper[i])
    np.testing.assert_array_equal(fuzz_node.q, expected)
    assert_sane(fuzz_node)


@settings(max_examples=200, deadline=None)
@given(st.lists(joint_name, max_size=8), st.lists(any_float, max_size=8))
def test_fuzzed_joint_commands_are_applied_or_refused_never_worse(fuzz_node, names, positions):
    before = fuzz_node.q.copy()
    fuzz_node._on_command(JointState(name=names, position=positions))
    assert_sane(fuzz_node)
    unknown_only = names and not set(names) & set(PUMA_NAMES)
    if unknown_only or any(not math.isfinite(v) for v in positions) or not positions:
        np.testing.assert_array_equal(fuzz_node.q, before)  # refused whole


@st.composite
def good_trajectories(draw):
    """
    Draw a trajectory that must be taken, as (names, points).

    Known names once each, increasing times (some from 0 s), finite positions (some past the
    limits), and velocities on every point or none.
    """
    names = draw(st.lists(st.sampled_from(PUMA_NAMES), min_size=1, max_size=6, unique=True))
    gaps = draw(st.lists(st.floats(0.01, 2.0), min_size=1, max_size=5))
    first = draw(st.sampled_from([0.0, 0.05, 0.5]))
    times = [first + sum(gaps[:k]) for k in range(len(gaps))]
    cubic = draw(st.booleans())
    points = []
    for t in times:
        positions = draw(st.lists(st.floats(-6.0, 6.0), min_size=len(names),
                                  max_size=len(names)))
        velocities = draw(st.lists(st.floats(-3.0, 3.0), min_size=len(names),
                                   max_size=len(names))) if cubic else []
        points.append((t, positions, velocities))
    return names, points


@settings(max_examples=150, deadline=None)
@given(good_trajectories())
def test_fuzzed_good_trajectories_are_taken_and_end_at_the_clamped_last_point(
        fuzz_node, trajectory):
    names, points = trajectory
    fuzz_node.simulator.motion.stop()
    take_trajectory(fuzz_node, serialize_message(trajectory_message(names, points)))
    taken = fuzz_node.simulator.motion.trajectory
    assert taken is not None  # every one of these is valid
    robot = fuzz_node.robot
    start = fuzz_node.simulator.motion.start
    q = fuzz_node.q
    for elapsed in list(np.linspace(0.0, taken.duration, 7)) + [taken.duration + 0.01]:
        q, done = fuzz_node.simulator.motion.step(q, start + elapsed, robot.lower, robot.upper)
        assert np.all(np.isfinite(q)) and np.all(q >= robot.lower) and np.all(q <= robot.upper)
    indices = [PUMA_NAMES.index(n) for n in names]
    last = np.clip(points[-1][1], robot.lower[indices], robot.upper[indices])
    np.testing.assert_allclose(q[indices], last, atol=1e-12)
    assert done
    if fuzz_node._motion_timer is not None:
        fuzz_node.destroy_timer(fuzz_node._motion_timer)
        fuzz_node._motion_timer = None


@settings(max_examples=150, deadline=None)
@given(st.lists(joint_name, max_size=4),
       st.lists(st.tuples(any_float, st.lists(any_float, max_size=4),
                          st.lists(any_float, max_size=4)), max_size=4))
def test_fuzzed_trajectories_are_taken_or_refused(fuzz_node, names, points):
    message = JointTrajectory(joint_names=names)
    for seconds, positions, velocities in points:
        finite = seconds if math.isfinite(seconds) else 0.0
        whole = int(max(-2 ** 31, min(2 ** 31 - 1, math.floor(finite))))
        message.points.append(JointTrajectoryPoint(
            positions=positions, velocities=velocities,
            time_from_start=Duration(sec=whole, nanosec=int((finite - math.floor(finite)) * 1e9)
                                     % 10 ** 9)))
    take_trajectory(fuzz_node, serialize_message(message))
    if fuzz_node.simulator.motion.trajectory is not None:
        trajectory = fuzz_node.simulator.motion.trajectory
        assert np.all(np.isfinite(trajectory.positions))
        for elapsed in (0.0, 0.5 * trajectory.duration, trajectory.duration + 1.0):
            values = trajectory.setpoint(elapsed, fuzz_node.q[trajectory.joints])
            assert np.all(np.isfinite(values))
        fuzz_node._on_motion_timer()
    fuzz_node.simulator.motion.stop()
    assert_sane(fuzz_node)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-0.98, 0.98), min_size=6, max_size=6), st.sampled_from(['', 'world']))
def test_fuzzed_reachable_target_poses_are_reached_exactly(fuzz_node, fractions, frame):
    # inside the limits: for a pose whose only configurations lie on joint limits the IK
    # may stall short of it (a known weakness of the numerical search)
    robot = fuzz_node.robot
    q = robot.lower + (np.array(fractions) + 1.0) / 2.0 * (robot.upper - robot.lower)
    target = robot.fk(q)  # reachable by construction
    # Without the 40 ms budget (its own promise, tested in test_ik): near the limits some
    # reachable poses take 25 to 41 ms of CPU here (26 to 32 attempts), more on a busy
    # machine, and the node then refuses them as unreachable.
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(node_module, 'IK_TIME_BUDGET', None)
        fuzz_node._on_target_pose(pose_message(target, frame))
    assert_sane(fuzz_node)
    reached = robot.fk(fuzz_node.q)
    np.testing.assert_allclose(reached[:3, 3], target[:3, 3], atol=1e-9)
    np.testing.assert_allclose(reached[:3, :3], target[:3, :3], atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(any_float, min_size=7, max_size=7), st.sampled_from(['', 'world', 'map']))
def test_fuzzed_target_poses_move_exactly_or_not_at_all(fuzz_node, values, frame):
    before = fuzz_node.q.copy()
    message = PoseStamped()
    message.header.frame_id = frame
    p, o = message.pose.position, message.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = values
    fuzz_node._on_target_pose(message)
    assert_sane(fuzz_node)
    if not np.array_equal(fuzz_node.q, before):
        reached = fuzz_node.robot.fk(fuzz_node.q)[:3, 3]
        np.testing.assert_allclose(reached, values[:3], atol=1e-9)


# ----------------------------------------------------------------------------- hostile peers
def test_an_oversized_trajectory_is_refused_before_it_is_unpacked(sim, capfd):
    node, probe = sim(preset='puma560')
    points = MAX_TRAJECTORY_BYTES // (8 * 6) + 1  # past the byte bound on positions alone
    message = trajectory_message(PUMA_NAMES, [(1.0 + k, [0.1] * 6, []) for k in range(points)])
    probe.trajectories.publish(message)
    logged = spin_until_logged(probe, capfd, 'joint_trajectory refused: ')
    size = re.search(r'refused: ([\d,]+) bytes, more than the ([\d,]+) a trajectory', logged)
    assert int(size[1].replace(',', '')) > MAX_TRAJECTORY_BYTES
    assert int(size[2].replace(',', '')) == MAX_TRAJECTORY_BYTES
    probe.spin_for(0.3)
    assert np.all(np.array(probe.states[-1].position) == 0.0)  # nothing moved


def test_warnings_are_throttled_by_kind_so_one_never_hides_another(sim, capfd):
    node, probe = sim(preset='puma560')
    for position in (10.0, 11.0, 12.0):  # clamped, three times within the second
        node._apply_command(JointState(name=['joint1'], position=[position]))
    node._apply_command(JointState(name=['nobody', 'joint2'], position=[0.0, 0.1]))
    node._apply_command(JointState(name=['joint1', 'joint1'], position=[0.0, 0.1]))
    probe.spin_for(0.2)
    logged = capfd.readouterr().err
    assert logged.count('joint_commands clamped to the limits: joint1') == 1
    assert logged.count('joint_commands: skipped unknown joint(s) nobody') == 1
    assert logged.count('joint_commands refused: ') == 1


def test_a_warning_about_100000_unknown_names_is_one_short_line(sim, capfd):
    node, probe = sim(preset='puma560')
    names = [f'nobody_{k}' for k in range(100000)] + ['joint2']
    node._on_command(JointState(name=names, position=[0.0] * 100000 + [0.3]))
    assert node.q[1] == 0.3
    err = capfd.readouterr().err
    warning = next(line for line in err.splitlines() if 'skipped unknown joint' in line)
    assert len(warning) < 500 and 'more)' in warning  # cut, saying how much was left out


def test_bad_names_frames_and_files_are_refused_at_run_time_with_the_reason(sim):
    node, probe = sim(preset='planar_3r')
    result = node.set_parameters([Parameter('robot_name', value='../../notes')])[0]
    assert not result.successful and 'must name a file, not a path' in result.reason
    result = node.set_parameters([Parameter('workspace_samples', value=10 ** 9)])[0]
    assert not result.successful and 'at most 200,000' in result.reason
    node.set_parameters([Parameter('joint_names', value=['tool_joint', 'b', 'c'])])
    answer = probe.call('set')
    assert not answer.success and 'gives its own fixed joints' in answer.message
    node.set_parameters([Parameter('joint_names', value=['a', 'b', 'c'])])
    assert probe.call('set').success and node.robot.joint_names == ('a', 'b', 'c')


# ----------------------------------------------------------------------------- doc/ claims
def test_with_speed_limits_a_partial_command_applies_to_the_target(sim):
    node, probe = sim(preset='puma560', max_joint_velocity=0.5)
    node._on_command(JointState(name=['joint1'], position=[0.3]))
    np.testing.assert_array_equal(node.q, np.zeros(6))  # not there yet: it steps
    node._on_command(JointState(name=['joint2'], position=[0.2]))
    # joint1 goes on
    np.testing.assert_array_equal(node.simulator.motion.goal, [0.3, 0.2, 0, 0, 0, 0])
    assert probe.spin_until(lambda: probe.states and np.allclose(
        probe.states[-1].position, [0.3, 0.2, 0, 0, 0, 0]), timeout=60.0)


@pytest.mark.parametrize('interrupt', ['command', 'home', 'target'])
def test_any_command_cancels_a_running_trajectory(sim, interrupt):
    node, probe = sim(preset='puma560')
    take_trajectory(node, serialize_message(
        trajectory_message(['joint1'], [(30.0, [1.0], [])])))
    assert node.simulator.motion.trajectory is not None
    if interrupt == 'command':
        node._on_command(JointState(name=['joint3'], position=[0.2]))
    elif interrupt == 'home':
        assert probe.call('home').success
    else:
        node._on_target_pose(pose_message(node.robot.fk(np.full(6, 0.1))))
    assert node.simulator.motion.trajectory is None
    position = node.q[0]
    assert all(s.position[0] == position for s in next_states(probe, 3))  # joint1 stays


def test_trajectory_timing_follows_the_header_stamp(sim):
    node, probe = sim(preset='puma560')
    now = node.get_clock().now().nanoseconds * 1e-9
    message = trajectory_message(['joint1'], [(0.5, [0.8], [])])
    message.header.stamp.sec, message.header.stamp.nanosec = int(now) + 3, 250_000_000
    take_trajectory(node, serialize_message(message))
    assert node.simulator.motion.start == pytest.approx(int(now) + 3.25, abs=1e-9)
    motion, robot = node.simulator.motion, node.robot
    q, done = motion.step(node.q, int(now) + 3.0, robot.lower, robot.upper)
    assert q[0] == 0.0 and not done  # before its stamp it holds
    q, done = motion.step(q, int(now) + 3.5, robot.lower, robot.upper)
    assert q[0] == pytest.approx(0.4)  # half way, a quarter second after the stamp
    take_trajectory(node, serialize_message(trajectory_message(['joint1'], [(0.5, [0.8], [])])))
    assert abs(node.simulator.motion.start - node.get_clock().now().nanoseconds * 1e-9) < 5.0


def test_read_only_parameters_are_refused_at_run_time(sim):
    node, probe = sim(preset='planar_3r')
    for name, value in (('frame_id', 'map'), ('publish_rate', 5.0), ('marker_rate', 5.0),
                        ('sim_rate', 50.0)):
        results = probe.set_parameters(**{name: value})
        assert not results[0].successful and 'read-only' in results[0].reason, name


def test_a_frame_id_other_than_world_is_used_everywhere(sim):
    node, probe = sim(namespace='/mapped', preset='planar_3r', frame_id='map')
    assert probe.spin_until(lambda: probe.poses and probe.markers and probe.descriptions)
    assert probe.poses[-1].header.frame_id == 'map'
    assert all(m.header.frame_id == 'map' for m in probe.markers[-1].markers)
    urdf = yourdfpy.URDF.load(io.StringIO(probe.descriptions[-1].data), load_meshes=False)
    assert urdf.base_link == 'map'
    target = node.robot.fk([0.3, 0.2, 0.1])
    node._on_target_pose(pose_message(target, frame_id='world'))
    assert np.allclose(node.q, 0.0)  # refused: not frame_id
    node._on_target_pose(pose_message(target, frame_id='map'))
    np.testing.assert_allclose(node.robot.fk(node.q)[:3, 3], target[:3, 3], atol=1e-9)


def test_a_saved_robot_loads_back_under_another_name_and_namespace(sim, tmp_path):
    path = tmp_path / 'arm.yaml'
    node, probe = sim(preset='gen3', save_path=str(path))
    assert probe.call('save').success
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['dh_sim_node', '--ros-args', '--params-file', str(path),
                                  '-r', '__node:=elsewhere_sim', '-r', '__ns:=/cell4'])
    try:
        loaded = DhSimNode(context=ctx)
        assert loaded.get_fully_qualified_name() == '/cell4/elsewhere_sim'
        assert loaded.robot == node.robot
        loaded.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


TRICKY_NAMES = ['y', 'yes', 'on', 'off', 'inf', 'nan', 'null', 'true', 'False', 'NO', '_1e5']


@settings(max_examples=25, deadline=None)
@given(robots(max_dof=6), st.data())
def test_any_saved_robot_loads_back_through_rcl_to_the_same_description(tmp_path_factory,
                                                                        robot, data):
    names = data.draw(st.lists(st.sampled_from(TRICKY_NAMES + [f'j{k}' for k in range(6)]),
                               min_size=robot.dof, max_size=robot.dof, unique=True))
    robot = Robot(robot.joint_types, robot.theta, robot.d, robot.a, robot.alpha, robot.lower,
                  robot.upper, names, robot.convention, robot.base, robot.tool,
                  joint_offset=robot.joint_offset)
    path = tmp_path_factory.mktemp('rcl') / 'robot.yaml'
    write_parameters_file(robot, path, node_name='/**')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['dh_sim_node', '--ros-args', '--params-file', str(path)])
    try:
        loaded = DhSimNode(context=ctx)  # rcl's own parser read the file
        try:
            assert loaded.robot.joint_names == robot.joint_names
            assert robot_to_urdf(loaded.robot) == robot_to_urdf(
                robot_from_parameters(robot_to_parameters(robot)))
        finally:
            loaded.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_the_ik_start_table_is_sampled_after_set_not_by_the_first_target_pose(sim):
    node, probe = sim(preset='puma560')
    node.set_parameters([Parameter('preset', value='stanford')])
    assert probe.call('set').success
    # sampled in a turn of its own after ~/set, with no target_pose asked for
    assert probe.spin_until(lambda: node.robot._ik_starts is not None)
    starts = node.robot._ik_starts
    goal = node.robot.random(np.random.default_rng(5))
    target = PoseStamped()
    target.header.frame_id = 'world'
    target.pose = matrix_to_pose(node.robot.fk(goal))
    probe.targets.publish(target)
    assert probe.spin_until(lambda: np.allclose(node.robot.fk(node.q), node.robot.fk(goal),
                                                atol=1e-6))
    assert node.robot._ik_starts is starts  # the same table, reused

"""
dh_sim_node in process: what it publishes, over real DDS to a probe.

joint_states at rest and after commands, manipulability beside each pose, the latched
robot_description (its URDF gives fk's pose) and robot_markers: DELETEALL first, moves as
updates, a whole refresh for late joiners, nothing republished for no one.
"""

import io
import math
import time

from dh_robot_sim import load_preset
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.ros.node import DhSimNode
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from ros_harness import next_states, Probe, QN
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker
import yourdfpy

pytestmark = pytest.mark.ros


def test_manipulability_is_published_with_each_pose(sim):
    node, probe = sim(preset='puma560')
    probe.command_and_wait([], QN)
    assert probe.spin_until(lambda: probe.manipulability and abs(
        probe.manipulability[-1].data - 0.0786) < 5e-5)  # Corke's maniplty(p560, qn)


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

"""
dh_sim_node in process: its Trigger services ~/home, ~/random, ~/set, ~/workspace and ~/save.

Each answers with what it did: ~/set builds the robot from the parameters or keeps the
running one, ~/workspace publishes a latched cloud made by a worker process, ~/save writes
a params file that loads back to the same robot.
"""

import os
import re

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.parameters import robot_to_parameters
from dh_robot_sim.ros.node import DhSimNode
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from ros_harness import Probe
from visualization_msgs.msg import Marker

pytestmark = pytest.mark.ros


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
        # as launch_ros renames the node: the controller manager and the controller keep
        # their names, in its namespace
        names = {n.get_fully_qualified_name() for n in (
            loaded._controllers.manager_node.node, loaded._trajectories._helper.node)}
        assert names == {'/cell4/controller_manager', '/cell4/joint_trajectory_controller'}
        loaded.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)

"""
dh_sim_node in process: its parameters, the presets and params files, and start-up.

The node declares exactly the parameter table; a preset fills it; a value of the wrong type
or out of its bounds is refused with the reason, at start-up in one line; params files
(the presets', and any a robot is saved to) load back through rcl to the same robot.
"""

import io
import os

from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.parameters import (parameter_problem, PARAMETERS, robot_from_parameters,
                                     ROBOT_PARAMETERS, robot_to_parameters)
from dh_robot_sim.presets import write_parameters_file
from dh_robot_sim.ros.lifecycle import StartupError
from dh_robot_sim.ros.node import DhSimNode
from dh_robot_sim.urdf import robot_to_urdf
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from ros_harness import pose_message
from strategies import robots
import yourdfpy

pytestmark = pytest.mark.ros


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


def test_wrong_parameter_types_and_unknown_presets_are_refused(sim):
    node, probe = sim()
    result = node.set_parameters([Parameter('theta', value=['a'])])[0]
    assert not result.successful and 'theta' in result.reason
    result = node.set_parameters([Parameter('preset', value='no_such_robot')])[0]
    assert not result.successful and 'no_such_robot' in result.reason
    assert node.get_parameter('preset').value == 'default'


def test_a_table_parameter_given_beside_the_preset_keeps_its_value(sim):
    node, probe = sim(preset='scara', base_xyz=[1.5, 0.0, 0.0], joint_max=[2.0, 2.0, 0.1, 3.0])
    scara = load_preset('scara')
    np.testing.assert_allclose(node.robot.base[:3, 3], [1.5, 0.0, 0.0])
    np.testing.assert_allclose(node.robot.upper, [2.0, 2.0, 0.1, 3.0])
    np.testing.assert_allclose(node.robot.lower, scara.lower)  # the rest is the preset's
    assert probe.set_parameters(preset='puma560')[0].successful  # at run time it fills all
    assert probe.spin_until(lambda: node.get_parameter('base_xyz').value == [0.0, 0.0, 0.0]
                            and len(node.get_parameter('joint_max').value) == 6)


def test_read_only_parameters_are_refused_at_run_time(sim):
    node, probe = sim(preset='planar_3r')
    for name, value in (('frame_id', 'map'), ('publish_rate', 5.0), ('marker_rate', 5.0),
                        ('sim_rate', 50.0)):
        results = probe.set_parameters(**{name: value})
        assert not results[0].successful and 'read-only' in results[0].reason, name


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


@pytest.mark.parametrize('value', [0, -3, 2.5, 'many'])
def test_bad_workspace_samples_are_refused(sim, value):
    node, _ = sim()
    result = node.set_parameters([Parameter('workspace_samples', value=value)])[0]
    assert not result.successful
    assert result.reason == 'workspace_samples must be an integer of at least 1, at most 200,000'
    assert node.get_parameter('workspace_samples').value == 20000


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


def test_bad_startup_table_raises_one_line(context):
    overrides = [Parameter('joint_types', value=['revolute']), Parameter('theta', value=[0.0]),
                 Parameter('d', value=[0.0]), Parameter('a', value=[1.0]),
                 Parameter('alpha', value=[0.0]), Parameter('joint_min', value=[0.5]),
                 Parameter('joint_max', value=[1.0])]
    with pytest.raises(StartupError) as error:
        DhSimNode(context=context, parameter_overrides=overrides)
    assert str(error.value) == "joint 1 ('joint1'): home theta (0) is outside the limits [0.5, 1]"


def test_bad_max_joint_velocity_at_start_up_is_one_line(context):
    with pytest.raises(StartupError) as error:
        DhSimNode(context=context, parameter_overrides=[
            Parameter('preset', value='scara'), Parameter('max_joint_velocity', value=[1.0, 2.0])])
    assert str(error.value) == ('max_joint_velocity: 2 values for 4 joints '
                                '(give one for all, or one per joint)')


def test_a_build_that_fails_after_its_helpers_were_made_leaves_none_in_the_graph():
    # the trajectory controller's node is made, then refuses its constraint: the node's
    # build raises with that node and its parameter services' made and not yet started
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['dh_sim_node', '--ros-args', '-p',
                                  'joint_trajectory_controller:constraints.goal_time:=-1.0'])
    try:
        witness = rclpy.create_node('witness', context=ctx)
        with pytest.raises(StartupError) as error:
            DhSimNode(context=ctx)
        assert 'joint_trajectory_controller: constraints.goal_time' in str(error.value)
        names = witness.get_node_names()
        assert names == ['witness'], names
        witness.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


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

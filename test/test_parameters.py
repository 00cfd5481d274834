"""The parameter table the node declares from, and the parameter set that describes a robot."""

import math
import os
import re

from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.kinematics import xyz_rpy_to_transform
from dh_robot_sim.parameters import (COLLISION_CHECKS, collision_mode, parameter_problem,
                                     PARAMETER_SPECS, parameter_table, PARAMETERS,
                                     parameters_markdown, robot_from_parameters,
                                     ROBOT_PARAMETERS, robot_to_parameters, saved_parameters,
                                     to_radians)
from dh_robot_sim.presets import preset_parameters
import numpy as np
import pytest
import yaml

# the page that holds the generated parameter table (doc/generate.py writes it)
INTERFACE = os.path.join(os.path.dirname(__file__), '..', 'doc', 'interface.md')


def fresh_problem(name, value):
    """Return parameter_problem's answer from a table built now, not at import."""
    return {spec.name: spec for spec in parameter_table()}[name].problem(value)


def test_every_default_passes_its_own_check_and_names_are_unique():
    assert len(PARAMETER_SPECS) == len(PARAMETERS)
    for spec in parameter_table():
        assert spec.problem(spec.default) is None, spec.name
        assert spec.description and spec.type and spec.shown_default
        # numbers and lists take any type, so [0, 0.43], [] or 2.5 meet the check's words
        # rather than rclpy's type refusal; strings and flags keep theirs
        assert spec.dynamic_typing == (spec.type not in ('string', 'bool')), spec.name


def test_the_table_holds_every_robot_parameter():
    assert set(ROBOT_PARAMETERS) <= set(PARAMETER_SPECS)


def test_the_interface_pages_parameter_table_is_the_generated_one():
    with open(INTERFACE, encoding='utf-8') as stream:
        page = stream.read()
    assert parameters_markdown() in page
    assert parameters_markdown(parameter_table()) == parameters_markdown()
    rows = re.findall(r'^\| `(\w+)` \|', parameters_markdown(), flags=re.MULTILINE)
    assert rows == [spec.name for spec in PARAMETERS]


@pytest.mark.parametrize('name, good, bad, words', [
    ('publish_rate', [0.5, 10, 1000.0], [0, -1.0, math.nan, math.inf, True, 'fast'],
     'positive number of Hz'),
    ('sim_rate', [100.0], [0.0], 'positive number of Hz'),
    ('workspace_samples', [1, 20000], [0, -5, 1.5, True], 'integer of at least 1'),
    ('theta', [[], [0, 0.5], (1.0,)], ['abc', [True], ['x'], 3.0], 'list of numbers'),
    ('joint_names', [[], ['a', 'b']], [[1], 'ab'], 'list of strings'),
    ('max_joint_velocity', [0.0, 2, [1.0, 0.5]], [-1.0, ['fast'], [math.nan]],
     'max_joint_velocity'),
    ('show_frames', [True, False], [1, 'yes'], 'true or false'),
    ('frame_id', ['world', 'map'], [3], 'must be a string'),
])
def test_each_check_takes_the_good_and_names_the_bad(name, good, bad, words):
    for value in good:
        assert parameter_problem(name, value) is None and fresh_problem(name, value) is None
    for value in bad:
        assert fresh_problem(name, value) == parameter_problem(name, value)
        problem = parameter_problem(name, value)
        assert problem is not None and words in problem and name in problem, value


def test_read_only_parameters_are_the_timers_the_frames_and_the_interfaces():
    assert {s.name for s in PARAMETERS if s.read_only} == {
        'frame_id', 'publish_rate', 'marker_rate', 'sim_rate', 'frame_prefix', 'publish_tf',
        'controller_name', 'inactive_controllers'}


@pytest.mark.parametrize('name', PRESETS)
def test_robot_to_parameters_rebuilds_every_preset(name):
    robot = load_preset(name)
    again = robot_from_parameters(robot_to_parameters(robot))
    assert again.joint_names == robot.joint_names and again.joint_types == robot.joint_types
    assert again.convention == robot.convention
    for field in ('theta', 'd', 'a', 'alpha', 'lower', 'upper', 'joint_offset'):
        np.testing.assert_array_equal(getattr(again, field), getattr(robot, field))
    np.testing.assert_allclose(again.base, robot.base, atol=1e-15)
    np.testing.assert_allclose(again.tool, robot.tool, atol=1e-15)


def test_to_radians_turns_a_degree_preset_into_radians():
    degrees = preset_parameters('puma560')
    assert degrees['angle_unit'] == 'degree'
    radians = to_radians(degrees)
    assert 'angle_unit' not in radians
    np.testing.assert_allclose(radians['joint_max'], np.radians([160, 225, 45, 170, 100, 266]))
    np.testing.assert_allclose(radians['alpha'], np.radians([90, 0, -90, 90, -90, 0]))
    np.testing.assert_array_equal(radians['d'], degrees['d'])  # meters stay meters


def test_integers_are_accepted_in_parameter_sets():
    robot = robot_from_parameters({'joint_types': ['revolute'], 'theta': [0], 'd': [1],
                                   'a': [0], 'alpha': [0], 'joint_min': [-1], 'joint_max': [1]})
    np.testing.assert_allclose(robot.fk([0])[:3, 3], [0, 0, 1])


ONE_JOINT = {'joint_types': ['revolute'], 'theta': [0.0], 'd': [0.0], 'a': [0.0],
             'alpha': [0.0], 'joint_min': [-1.0], 'joint_max': [1.0]}


@pytest.mark.parametrize('params, words', [
    ({}, 'joint_types: missing'),
    ({**ONE_JOINT, 'base_xyz': [0.0, 1.0]}, 'base_xyz: expected three'),
    ({**ONE_JOINT, 'angle_unit': 'grad'}, 'angle_unit'),
])
def test_bad_parameter_sets(params, words):
    with pytest.raises(ValueError, match=words):
        robot_from_parameters(params)


@pytest.mark.parametrize('name, good, bad, words', [
    ('publish_rate', [0.1, 1000.0, 10],
     [1e-12, 0.09, 1001.0, 1e300, math.nan, math.inf, '10', True, None], 'from 0.1 to 1000'),
    ('marker_rate', [0.1, 100.0], [1e-12, 100.5], 'from 0.1 to 100'),
    ('sim_rate', [1.0, 1000.0], [0.5, 1e9], 'from 1 to 1000'),
    ('workspace_samples', [1, 200000], [200001, 10 ** 12, 0, 2.5, True, '7', None],
     'at most 200,000'),
    ('max_joint_velocity', [1e-6, 1e6, [0.0, 2.0]], [5e-324, 1e-9, 2e6, [1.0] * 1001],
     'max_joint_velocity'),
    ('theta', [[0.0] * 100, [1e-300]], [[0.0] * 101], 'more than 100'),
    ('d', [[0.0, 2.3e-308]], [[5e-324], [0.0, -1e-310]], 'subnormal'),
    ('joint_names', [['a' * 64], [f'j{k}' for k in range(100)]], [['a' * 65], ['j'] * 101],
     'list of strings'),
    ('frame_id', ['world', 'arm1/world', 'base_link'],
     ['', '1st', 'a b', 'a<b', '/world', 'world/', 'x' * 2 ** 21], 'frame'),
    ('robot_name', ['', 'puma', 'my-arm.v2', '2arms'],
     ['../etc', '/tmp/x', 'a/b', '.hidden', 'a\nb', 'x' * 65], 'robot_name'),
    ('save_path', ['', '~/robots/arm.yaml', 'x' * 4096], ['x' * 4097], 'at most 4096'),
    ('preset', ['puma560'], ['p' * 4097], 'at most 4096'),
    ('link_radius', [0.0, 0, 1e-4, 0.05, 1.0, 1],
     [5e-5, 1e-9, -0.1, 1.0001, 2.0, math.nan, math.inf, '0.05', True, None], 'link_radius'),
    ('frame_prefix', ['', 'arm1/', 'left_', 'a/b/c/'], ['x' * 4097], 'at most 4096'),
    ('controller_name', ['', 'arm_controller', 'arm/follower'], ['c' * 4097], 'at most 4096'),
])
def test_every_parameter_is_bounded(name, good, bad, words):
    for value in good:
        assert parameter_problem(name, value) is None and fresh_problem(name, value) is None
    for value in bad:
        assert fresh_problem(name, value) == parameter_problem(name, value)
        problem = parameter_problem(name, value)
        assert problem is not None and words in problem, (str(value)[:40], problem)
        assert len(problem) < 300  # a 2 MB value is never echoed whole


def test_an_unknown_parameter_has_no_problem_here():
    assert parameter_problem('not_a_parameter', object()) is None


def test_the_smallest_normal_number_itself_can_be_saved():
    assert parameter_problem('d', [2.2250738585072014e-308]) is None
    assert fresh_problem('d', [2.2250738585072014e-308]) is None


def test_one_name_is_kept_and_no_names_mean_the_default_ones():
    assert robot_from_parameters({**ONE_JOINT, 'joint_names': ['shoulder']}).joint_names == (
        'shoulder',)
    assert robot_from_parameters({**ONE_JOINT, 'joint_names': []}).joint_names == ('joint1',)


def test_saved_numbers_are_all_floats_and_the_words_stay_words():
    given = {**ONE_JOINT, 'joint_names': ['shoulder'], 'theta': [0], 'joint_max': [1],
             'base_xyz': [0, 0, 1]}
    saved = saved_parameters(given)
    for name, value in saved.items():
        if name in ('joint_names', 'joint_types', 'convention'):
            assert value == given.get(name, value), name
        else:
            assert all(type(v) is float for v in value), name
    assert saved['base_xyz'] == [0.0, 0.0, 1.0] and saved['joint_offset'] == [0.0]


def test_to_radians_of_a_set_already_in_radians_changes_no_number():
    out = to_radians({**ONE_JOINT, 'theta': [0.5], 'joint_min': [-1], 'joint_max': [1]})
    assert 'angle_unit' not in out and out['theta'] == [0.5] and out['joint_max'] == [1.0]


def test_an_angle_too_small_to_save_is_written_as_zero():
    tiny = Robot(['revolute'], [0.0], [0.0], [0.0], [0.0], [-1.0], [1.0],
                 base=xyz_rpy_to_transform([0.0, 0.0, 0.0], [1e-310, 0.0, 0.0]))
    assert tiny.base[2, 1] != 0.0  # the rotation holds it
    params = robot_to_parameters(tiny)
    assert params['base_rpy'] == [0.0, 0.0, 0.0]
    assert parameter_problem('base_rpy', params['base_rpy']) is None


def test_every_default_is_the_one_the_readme_shows():
    # shown defaults that stand for a value the node works out: an empty declaration
    derived = {'joint1..jointN', 'from preset', "the preset's name",
               '`~/.ros/dh_robot_sim/<robot_name>.yaml`'}
    for spec in parameter_table():
        shown = spec.shown_default
        if shown in derived:
            assert spec.default in ([], ''), spec.name
        elif shown == 'zeros':
            assert spec.default in ([], [0.0, 0.0, 0.0]), spec.name
        else:
            assert spec.default == yaml.safe_load(shown.strip('`')), spec.name
            assert type(spec.default) is type(yaml.safe_load(shown.strip('`'))) or \
                isinstance(spec.default, float), spec.name


def test_a_pose_triple_is_zeros_when_empty_and_three_finite_numbers_otherwise():
    robot = robot_from_parameters({**ONE_JOINT, 'base_xyz': [], 'tool_rpy': None})
    np.testing.assert_array_equal(robot.base, np.eye(4))
    np.testing.assert_array_equal(robot.tool, np.eye(4))
    for value in ([1.0], [1.0, 2.0], 'abc', [[1.0, 2.0, 3.0]], ['x', 'y', 'z'], [1.0, None, 2.0]):
        with pytest.raises(ValueError, match=r'^base_xyz: expected three numbers, got '):
            robot_from_parameters({**ONE_JOINT, 'base_xyz': value})
    with pytest.raises(ValueError, match=r'^tool_rpy: contains NaN or inf$'):
        robot_from_parameters({**ONE_JOINT, 'tool_rpy': [0.0, math.inf, 0.0]})


@pytest.mark.parametrize('name, value', [
    ('robot_name', 5), ('robot_name', 'a/b'), ('frame_id', '1st'), ('frame_id', 7),
    ('save_path', 3), ('preset', None), ('theta', 'abc'), ('publish_rate', 0.0),
    ('workspace_samples', 0), ('show_frames', 1), ('joint_names', [1]), ('frame_prefix', 3),
    ('controller_name', 3), ('base_xyz', ['x', 'y', 'z']), ('joint_types', [1])])
def test_every_refusal_begins_with_the_parameter_it_refuses(name, value):
    assert fresh_problem(name, value).startswith(f'{name} ')


@pytest.mark.parametrize('name, value, words', [
    ('convention', 'Standard', "convention must be 'standard' or 'modified' (lower case), not "
                               "'Standard'"),
    ('joint_types', ['revolute', 'Revolute'], "joint_types must be a list of 'revolute' or "
                                              "'prismatic' (lower case), not 'Revolute'"),
    ('base_xyz', [0.0, 1.0], 'base_xyz must be three numbers (or empty for zeros), not 2'),
    ('tool_rpy', [0.0] * 4, 'tool_rpy must be three numbers (or empty for zeros), not 4')])
def test_values_the_panel_cannot_show_are_refused_when_set(name, value, words):
    assert parameter_problem(name, value) == words


@pytest.mark.parametrize('name, value', [('convention', 'modified'), ('base_xyz', []),
                                         ('joint_types', ['prismatic']), ('tool_xyz', [1, 2, 3])])
def test_their_sound_values_are_taken(name, value):
    assert parameter_problem(name, value) is None


@pytest.mark.parametrize('value, shown', [('Warn', "'Warn'"), ('on', "'on'"), (0, 'int'),
                                          (True, 'bool'), (None, 'NoneType'),
                                          ('w' * 100, repr('w' * 64))])
def test_collision_check_names_its_three_modes_and_what_it_got(value, shown):
    assert fresh_problem('collision_check', value) == (
        f"collision_check must be 'off', 'warn' or 'stop' (lower case), not {shown}")


def test_collision_check_takes_its_modes_and_false_as_off():
    for value in COLLISION_CHECKS + (False,):
        assert fresh_problem('collision_check', value) is None, value
        assert collision_mode(value) in COLLISION_CHECKS
    assert collision_mode(False) == 'off'
    assert [collision_mode(mode) for mode in COLLISION_CHECKS] == list(COLLISION_CHECKS)


@pytest.mark.parametrize('name, value, words', [
    ('frame_prefix', '1arm/', "frame_prefix '1arm/' cannot begin a frame name (letters, digits "
                              'and _, not starting with a digit, parts joined by /, as in arm1/)'),
    ('controller_name', '2nd', "controller_name '2nd' is not a relative ROS name (letters, "
                               'digits and _, not starting with a digit, up to four parts '
                               'joined by /)')])
def test_a_name_the_node_cannot_use_is_refused_with_the_rule(name, value, words):
    assert fresh_problem(name, value) == words


def test_a_frame_prefix_leaves_room_for_the_link_name():
    # a TF frame name has at most four parts of at most 64 characters: the prefix and link0
    for prefix in ('x' * 59, 'arm1/' + 'x' * 59, 'a/b/c/'):
        assert fresh_problem('frame_prefix', prefix) is None, prefix
    for prefix in ('x' * 60, 'a/b/c/d/', '/arm1/', 'arm 1/', 'arm1//'):
        assert 'cannot begin a frame name' in fresh_problem('frame_prefix', prefix), prefix


def test_controller_names_are_relative_ros_names_of_up_to_four_parts():
    assert fresh_problem('controller_name', 'a/b/c/d') is None
    for value in ('/arm_controller', 'a/b/c/d/e', 'arm-controller', 'arm/'):
        assert 'is not a relative ROS name' in fresh_problem('controller_name', value), value


def test_the_smallest_normal_angle_itself_is_saved():
    smallest = 2.2250738585072014e-308
    robot = Robot(['revolute'], [0.0], [0.0], [0.0], [0.0], [-1.0], [1.0],
                  base=xyz_rpy_to_transform([0.0, 0.0, 0.0], [smallest, 0.0, 0.0]),
                  tool=xyz_rpy_to_transform([0.0, 0.0, 0.0], [smallest, 0.0, 0.0]))
    params = robot_to_parameters(robot)
    assert params['base_rpy'] == params['tool_rpy'] == [smallest, 0.0, 0.0]
    assert parameter_problem('base_rpy', params['base_rpy']) is None

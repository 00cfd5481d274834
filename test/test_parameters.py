"""The parameter table the node declares from, and the parameter set that describes a robot."""

import math
import os
import re

from dh_robot_sim import load_preset, PRESETS
from dh_robot_sim.parameters import (parameter_problem, PARAMETER_SPECS, PARAMETERS,
                                     parameters_markdown, robot_from_parameters,
                                     ROBOT_PARAMETERS, robot_to_parameters, to_radians)
from dh_robot_sim.presets import preset_parameters
import numpy as np
import pytest

README = os.path.join(os.path.dirname(__file__), '..', 'README.md')


def test_every_default_passes_its_own_check_and_names_are_unique():
    assert len(PARAMETER_SPECS) == len(PARAMETERS)
    for spec in PARAMETERS:
        assert spec.problem(spec.default) is None, spec.name
        assert spec.description and spec.type and spec.shown_default


def test_the_table_holds_every_robot_parameter():
    assert set(ROBOT_PARAMETERS) <= set(PARAMETER_SPECS)


def test_the_readme_parameter_table_is_the_generated_one():
    with open(README, encoding='utf-8') as stream:
        readme = stream.read()
    assert parameters_markdown() in readme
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
        assert parameter_problem(name, value) is None, value
    for value in bad:
        problem = parameter_problem(name, value)
        assert problem is not None and words in problem and name in problem, value


def test_read_only_parameters_are_the_timers_and_the_frame():
    assert {s.name for s in PARAMETERS if s.read_only} == {
        'frame_id', 'publish_rate', 'marker_rate', 'sim_rate'}


@pytest.mark.parametrize('name', PRESETS)
def test_robot_to_parameters_rebuilds_every_preset(name):
    robot = load_preset(name)
    again = robot_from_parameters(robot_to_parameters(robot))
    assert again.joint_names == robot.joint_names
    for field in ('theta', 'd', 'a', 'alpha', 'lower', 'upper'):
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
])
def test_every_parameter_is_bounded(name, good, bad, words):
    for value in good:
        assert parameter_problem(name, value) is None, value
    for value in bad:
        problem = parameter_problem(name, value)
        assert problem is not None and words in problem, (str(value)[:40], problem)
        assert len(problem) < 300  # a 2 MB value is never echoed whole

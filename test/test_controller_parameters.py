"""The controllers' parameters (dh_robot_sim.controller_parameters), without ROS."""

import math

from dh_robot_sim import load_preset
from dh_robot_sim.controller_manager import (FORWARD_COMMAND, JOINT_GROUP_POSITION,
                                             JOINT_STATE_BROADCASTER)
from dh_robot_sim.controller_parameters import (goal_settings, own_parameter_problem,
                                                OWN_PARAMETERS, parameter_problem, READ_ONLY,
                                                trajectory_controller_parameters)
from dh_robot_sim.simulator import prepare_goal
from dh_robot_sim.tolerances import NO_CHECK
import pytest

JOINTS = ['joint1', 'joint2', 'joint3']
# joint_trajectory_controller_parameters.yaml (Jazzy): the names this controller declares
JTC_NAMES = {'joints', 'command_interfaces', 'state_interfaces', 'allow_partial_joints_goal',
             'allow_nonzero_velocity_at_trajectory_end', 'open_loop_control',
             'interpolation_method', 'action_monitor_rate',
             'constraints.stopped_velocity_tolerance', 'constraints.goal_time'}


@pytest.fixture
def three_joints():
    """Return the default preset: three revolute joints, joint1 to joint3."""
    return load_preset('default')


def defaults(joints=JOINTS):
    return {p.name: p.default for p in trajectory_controller_parameters(joints)}


def test_the_names_defaults_and_read_only_ones_are_jtcs():
    values = defaults()
    assert set(values) == JTC_NAMES | {f'constraints.{j}.{kind}' for j in JOINTS
                                       for kind in ('trajectory', 'goal')}
    assert values['joints'] == JOINTS
    assert values['command_interfaces'] == ['position']
    assert values['state_interfaces'] == ['position', 'velocity']
    assert values['allow_nonzero_velocity_at_trajectory_end'] is False
    assert values['interpolation_method'] == 'splines'
    assert values['action_monitor_rate'] == 20.0
    assert values['constraints.stopped_velocity_tolerance'] == 0.01
    assert values['constraints.goal_time'] == 0.0
    assert all(values[f'constraints.{j}.goal'] == 0.0 for j in JOINTS)
    assert READ_ONLY == {'joints', 'command_interfaces', 'state_interfaces',
                         'open_loop_control', 'interpolation_method', 'action_monitor_rate'}
    assert all(parameter_problem(name, value, JOINTS) is None for name, value in values.items())


@pytest.mark.parametrize('name, value, words', [
    ('joints', [], 'no joints'),
    ('joints', ['joint1', 'jointX'], 'jointX: not a joint of the robot'),
    ('joints', ['joint1', 'joint1'], 'joint1 named twice'),
    ('command_interfaces', ['position', 'velocity'], 'velocity: the simulator offers position'),
    ('state_interfaces', ['velocity'], 'position is needed'),
    ('state_interfaces', ['position', 'effort'], 'effort: the simulator offers position, '
     'velocity only'),
    ('interpolation_method', 'none', "'none': this controller interpolates by splines"),
    ('action_monitor_rate', 0.0, 'more than 0 and at most 100 Hz'),
    ('action_monitor_rate', 1e3, 'more than 0 and at most 100 Hz'),
    ('constraints.goal_time', -1.0, 'from 0 (not checked) to 1e+06'),
    ('constraints.joint1.goal', math.nan, 'from 0 (not checked)'),
    ('constraints.joint1.trajectory', math.inf, 'from 0 (not checked)'),
    ('constraints.joint1.trajectory', True, 'from 0 (not checked)'),
])
def test_a_value_the_controller_cannot_take_is_refused_naming_why(name, value, words):
    assert words in parameter_problem(name, value, JOINTS)


def test_the_settings_give_each_joint_its_constraint_and_zero_means_not_checked(three_joints):
    values = defaults()
    values.update({'constraints.joint2.goal': 0.05, 'constraints.joint3.trajectory': 0.2,
                   'constraints.goal_time': 2, 'allow_partial_joints_goal': True})
    settings = goal_settings(values.__getitem__)
    assert settings.joints == tuple(JOINTS) and settings.allow_partial_joints_goal
    goal = prepare_goal(three_joints, (JOINTS, [1.0], [[0.1, 0.2, 0.3]], [[]], [[]]), ([], []),
                        0.0, settings)
    tolerances = goal.tolerances
    assert list(tolerances.goal_position) == [NO_CHECK, 0.05, NO_CHECK]
    assert list(tolerances.path_position) == [NO_CHECK, NO_CHECK, 0.2]
    assert list(tolerances.goal_velocity) == [0.01] * 3
    assert tolerances.goal_time == 2.0 and isinstance(tolerances.goal_time, float)


def test_a_goal_may_name_only_the_controllers_joints(three_joints):
    values = defaults()
    values.update({'joints': ['joint1', 'joint2'], 'allow_partial_joints_goal': True})
    del values['constraints.joint3.goal'], values['constraints.joint3.trajectory']
    with pytest.raises(ValueError, match='unknown joint.*joint3'):
        prepare_goal(three_joints, (['joint3'], [1.0], [[0.1]], [[]], [[]]), ([], []), 0.0,
                     goal_settings(values.__getitem__))


def test_bad_tolerances_of_a_goal_give_way_to_the_defaults_with_a_note(three_joints):
    values = defaults()
    values['constraints.joint1.goal'] = 0.02
    goal = prepare_goal(three_joints, (JOINTS, [1.0], [[0.1, 0.2, 0.3]], [[]], [[]]),
                        ([('joint1', math.nan, 0.0)], [('joint1', 0.5, 0.0)]), 0.0,
                        goal_settings(values.__getitem__))
    assert list(goal.tolerances.goal_position) == [0.02, NO_CHECK, NO_CHECK]  # not 0.5
    (kind, words), = goal.notes
    assert kind == 'FollowJointTrajectory tolerances ignored'
    assert words == "path_tolerance position of joint1 is nan; the controller's defaults are used"


def test_a_last_point_that_moves_is_refused_unless_allowed(three_joints):
    values = defaults()
    arrays = (JOINTS, [1.0], [[0.1, 0.2, 0.3]], [[0.0, 0.5, 0.0]], [[]])
    with pytest.raises(ValueError, match='last point has a velocity for joint2'):
        prepare_goal(three_joints, arrays, ([], []), 0.0, goal_settings(values.__getitem__))
    values['allow_nonzero_velocity_at_trajectory_end'] = True
    assert prepare_goal(three_joints, arrays, ([], []), 0.0, goal_settings(values.__getitem__))


# forward_command_controller_parameters.yaml and joint_state_broadcaster_parameters.yaml
# (Jazzy): every parameter each declares, with its default; all read-only, as there
REAL_DEFAULTS = {
    FORWARD_COMMAND: {'joints': [], 'interface_name': ''},
    JOINT_STATE_BROADCASTER: {'use_local_topics': False, 'joints': [], 'extra_joints': [],
                              'interfaces': [], 'use_urdf_to_filter': True,
                              'frame_id': 'base_link', 'publish_dynamic_joint_states': True}}


@pytest.mark.parametrize('kind', [FORWARD_COMMAND, JOINT_GROUP_POSITION, JOINT_STATE_BROADCASTER])
def test_the_forward_controllers_and_the_broadcasters_parameters_are_the_real_ones(kind):
    real = REAL_DEFAULTS[JOINT_STATE_BROADCASTER if kind == JOINT_STATE_BROADCASTER
                         else FORWARD_COMMAND]
    assert {p.name: p.default for p in OWN_PARAMETERS[kind]} == real
    assert all(p.read_only for p in OWN_PARAMETERS[kind])
    assert all(own_parameter_problem(kind, name, value) is None for name, value in real.items())


@pytest.mark.parametrize('kind, name, value, words', [
    (FORWARD_COMMAND, 'joints', 'joint1', "'joint1' is not a list of names"),
    (FORWARD_COMMAND, 'joints', [1, 2], '[1, 2] is not a list of names'),
    (FORWARD_COMMAND, 'interface_name', 3, '3 is not a string'),
    (JOINT_STATE_BROADCASTER, 'use_local_topics', 'yes', "'yes' is not true or false"),
    (JOINT_STATE_BROADCASTER, 'joints', ['joint1'], "['joint1']: the simulator publishes "
     "every joint's position and velocity, in the robot's namespace"),
    (JOINT_STATE_BROADCASTER, 'use_local_topics', True, 'True: the simulator publishes'),
    (JOINT_STATE_BROADCASTER, 'frame_id', 'world', "'world': joint_states carry no frame_id"),
    (JOINT_STATE_BROADCASTER, 'publish_dynamic_joint_states', False,
     'False: dynamic_joint_states goes out while it is read'),
])
def test_a_value_the_simulator_does_not_follow_is_named(kind, name, value, words):
    assert own_parameter_problem(kind, name, value).startswith(words)


def test_a_forward_controllers_joints_and_the_urdf_filter_are_followed():
    assert own_parameter_problem(FORWARD_COMMAND, 'joints', ('joint1', 'joint2')) is None
    assert own_parameter_problem(JOINT_STATE_BROADCASTER, 'use_urdf_to_filter', False) is None

"""The controller manager's rules without ROS: lifecycle, claims and switches."""

import math

from dh_robot_sim.controller_manager import (ACTIVE, BEST_EFFORT, ControllerManager,
                                             ControllerRefused, FORWARD_COMMAND, Hardware,
                                             INACTIVE, JOINT_GROUP_POSITION,
                                             JOINT_STATE_BROADCASTER, JOINT_TRAJECTORY,
                                             MAX_NAMES, STRICT, UNCONFIGURED)
from dh_robot_sim.controller_manager import (controllers_in, forward_command_problem,
                                             node_sections, params_files)
from hypothesis import given, settings, strategies as st
import pytest
import yaml

JOINTS = tuple(f'joint{k}' for k in range(1, 7))
JTC = {'joints': list(JOINTS), 'command_interfaces': ['position'],
       'state_interfaces': ['position', 'velocity']}
FORWARD = {'joints': list(JOINTS), 'interface_name': 'position'}


def manager(*loaded):
    """Return a ControllerManager of the Puma's joints with ``loaded`` (name, type, settings)."""
    made = ControllerManager(Hardware('dh_robot_sim', JOINTS))
    for name, kind, configured in loaded:
        made.load(name, kind)
        made.configure(name, configured)
    return made


def test_the_hardware_offers_position_commands_and_position_and_velocity_states():
    hardware = Hardware('dh_robot_sim', ('joint1', 'joint2'))
    assert hardware.command_interfaces == ('joint1/position', 'joint2/position')
    assert hardware.state_interfaces == ('joint1/position', 'joint1/velocity',
                                         'joint2/position', 'joint2/velocity')


def test_a_controller_goes_through_its_lifecycle_and_claims_only_while_active():
    cm = manager()
    cm.load('joint_trajectory_controller', JOINT_TRAJECTORY)
    controller = cm.controller('joint_trajectory_controller')
    assert controller.state == UNCONFIGURED and controller.claimed == ()
    cm.configure('joint_trajectory_controller', JTC)
    assert controller.state == INACTIVE
    assert controller.command_interfaces == tuple(f'{j}/position' for j in JOINTS)
    assert controller.state_interfaces[:2] == ('joint1/position', 'joint1/velocity')
    assert cm.switch(['joint_trajectory_controller'], [], STRICT).ok
    assert controller.state == ACTIVE and cm.claimant('joint3/position') is controller
    with pytest.raises(ControllerRefused, match='is active: deactivate it before'):
        cm.unload('joint_trajectory_controller')
    assert cm.switch([], ['joint_trajectory_controller'], STRICT).ok
    assert controller.claimed == () and cm.claimant('joint3/position') is None
    cm.cleanup('joint_trajectory_controller')
    assert controller.state == UNCONFIGURED
    cm.unload('joint_trajectory_controller')
    assert cm.controllers == {}


def test_a_second_claimant_is_refused_and_the_refusal_names_the_first():
    cm = manager(('arm', JOINT_TRAJECTORY, JTC), ('forward', FORWARD_COMMAND, FORWARD))
    assert cm.switch(['arm'], [], STRICT).ok
    refused = cm.switch(['forward'], [], STRICT)
    assert not refused.ok and cm.controller('forward').state == INACTIVE
    assert refused.message == ("could not activate controller 'forward': joint1/position is "
                               "claimed by 'arm'")
    # in one switch, the first hands its interfaces to the second
    assert cm.switch(['forward'], ['arm'], STRICT).ok
    assert cm.controller('forward').state == ACTIVE and cm.controller('arm').state == INACTIVE


def test_two_claimants_activated_at_once_are_refused_the_second():
    group = {'joints': ['joint3']}
    cm = manager(('arm', JOINT_TRAJECTORY, JTC), ('group', JOINT_GROUP_POSITION, group))
    strict = cm.switch(['arm', 'group'], [], STRICT)
    assert not strict.ok and cm.controller('arm').state == INACTIVE  # nothing changed
    best = cm.switch(['arm', 'group'], [], BEST_EFFORT)
    assert best.ok and best.message == ("could not activate controller 'group': "
                                        "joint3/position is claimed by 'arm'")
    assert cm.controller('arm').state == ACTIVE and cm.controller('group').state == INACTIVE


def test_a_broadcaster_claims_nothing_and_reads_every_state_interface():
    cm = manager(('joint_state_broadcaster', JOINT_STATE_BROADCASTER, {}),
                 ('arm', JOINT_TRAJECTORY, JTC))
    assert cm.switch(['joint_state_broadcaster', 'arm'], [], STRICT).ok
    broadcaster = cm.controller('joint_state_broadcaster')
    assert broadcaster.claimed == () and len(broadcaster.state_interfaces) == 12


def test_strict_switches_change_nothing_when_anything_is_wrong_best_effort_skips_it():
    cm = manager(('arm', JOINT_TRAJECTORY, JTC))
    strict = cm.switch(['arm', 'gripper'], [], STRICT)
    assert not strict.ok and cm.controller('arm').state == INACTIVE
    assert strict.message == ("could not activate controller 'gripper': no controller with "
                              'this name is loaded')
    best = cm.switch(['arm', 'gripper'], [], BEST_EFFORT)
    assert best.ok and cm.controller('arm').state == ACTIVE
    unspecified = cm.switch([], ['arm'], 0)  # 0: controller_manager's default, best effort
    assert unspecified.ok and cm.controller('arm').state == INACTIVE
    nothing_to_do = cm.switch(['gripper'], [], BEST_EFFORT)
    assert not nothing_to_do.ok  # every named controller failed: false, as upstream says


@pytest.mark.parametrize('activate, deactivate, strictness, words', [
    (['arm'], ['arm'], STRICT, 'controller(s) arm both to activate and to deactivate'),
    (['arm'], [], 7, 'strictness 7 is not BEST_EFFORT (1), STRICT (2), AUTO (3) or '
                     'FORCE_AUTO (4)'),
    ([f'c{k}' for k in range(MAX_NAMES + 1)], [], STRICT,
     '101 controllers named, more than the 100 a switch may name'),
    ([], ['arm'], STRICT, "could not deactivate controller 'arm': it is inactive"),
])
def test_bad_switch_requests_are_refused_with_the_reason_and_change_nothing(
        activate, deactivate, strictness, words):
    cm = manager(('arm', JOINT_TRAJECTORY, JTC))
    switched = cm.switch(activate, deactivate, strictness)
    assert not switched.ok and switched.message == words
    assert cm.controller('arm').state == INACTIVE


@pytest.mark.parametrize('kind, configured, words', [
    (JOINT_TRAJECTORY, dict(JTC, joints=['joint1', 'wrist']),
     'joint(s) wrist are not joints of the hardware dh_robot_sim'),
    (JOINT_TRAJECTORY, dict(JTC, command_interfaces=['effort']),
     'command_interfaces: effort not offered; the hardware has position'),
    (JOINT_TRAJECTORY, dict(JTC, state_interfaces=[]),
     "'command_interfaces' and 'state_interfaces' must each name one interface"),
    (FORWARD_COMMAND, {'joints': [], 'interface_name': 'position'}, "'joints' is empty"),
    (JOINT_GROUP_POSITION, {'joints': ['joint1', 'joint1']}, "'joints' names a joint twice"),
    (JOINT_STATE_BROADCASTER, {'interfaces': ['effort']},
     'interfaces: effort not offered; the hardware has position, velocity'),
])
def test_a_controller_whose_parameters_do_not_fit_the_hardware_stays_unconfigured(
        kind, configured, words):
    cm = manager()
    cm.load('c', kind)
    with pytest.raises(ControllerRefused) as refused:
        cm.configure('c', configured)
    assert str(refused.value).startswith(f"controller 'c' cannot be configured: {words}")
    assert cm.controller('c').state == UNCONFIGURED


def test_loading_an_unknown_type_or_a_name_twice_is_refused():
    cm = manager(('arm', JOINT_TRAJECTORY, JTC))
    with pytest.raises(ControllerRefused, match='already loaded'):
        cm.load('arm', JOINT_TRAJECTORY)
    with pytest.raises(ControllerRefused, match="type 'position_controllers/GripperActionCon"):
        cm.load('gripper', 'position_controllers/GripperActionController')
    with pytest.raises(ControllerRefused, match="no controller named 'ghost' is loaded"):
        cm.cleanup('ghost')
    assert list(cm.controllers) == ['arm']


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.lists(st.sampled_from(['a', 'b', 'c', 'x']), max_size=3),
                          st.lists(st.sampled_from(['a', 'b', 'c', 'x']), max_size=3),
                          st.sampled_from([0, BEST_EFFORT, STRICT])), max_size=8))
def test_no_switch_ever_leaves_an_interface_with_two_claimants(switches):
    cm = manager(('a', JOINT_TRAJECTORY, JTC), ('b', FORWARD_COMMAND, FORWARD),
                 ('c', JOINT_GROUP_POSITION, {'joints': ['joint2', 'joint5']}))
    for activate, deactivate, strictness in switches:
        cm.switch(activate, deactivate, strictness)
        claims = [i for c in cm.controllers.values() for i in c.claimed]
        assert len(claims) == len(set(claims))


# The shape MoveIt Setup Assistant and the ros2_control demos write: types under the
# manager, a controller whose type this simulator lacks, and a section with a type of its own.
CONTROLLERS_YAML = """
controller_manager:
  ros__parameters:
    update_rate: 100  # Hz
    arm_controller:
      type: joint_trajectory_controller/JointTrajectoryController
    hand_controller:
      type: position_controllers/GripperActionController
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
arm_controller:
  ros__parameters:
    command_interfaces: [position]
    state_interfaces: [position, velocity]
    joints: [joint1, joint2, joint3, joint4, joint5, joint6]
    allow_nonzero_velocity_at_trajectory_end: true
hand_controller:
  ros__parameters:
    joint: finger_joint1
/**/forward_position_controller:
  ros__parameters:
    type: forward_command_controller/ForwardCommandController
    joints: [joint1, joint2]
    interface_name: position
"""


def test_a_ros2_controllers_yaml_names_its_controllers_in_the_files_order():
    document = yaml.safe_load(CONTROLLERS_YAML)
    assert controllers_in(document) == [
        ('arm_controller', JOINT_TRAJECTORY),
        ('hand_controller', 'position_controllers/GripperActionController'),
        ('joint_state_broadcaster', JOINT_STATE_BROADCASTER),
        ('forward_position_controller', FORWARD_COMMAND)]
    assert node_sections(document, 'controller_manager')['update_rate'] == 100
    assert node_sections(document, 'arm_controller')['joints'][-1] == 'joint6'
    assert node_sections(document, 'nobody') == {}
    assert controllers_in(None) == [] and controllers_in({'x': 3}) == []


def test_params_files_are_read_from_the_ros_arguments_only_in_order():
    argv = ['dh_sim_node', '--params-file', 'not_ros.yaml', '--ros-args', '-p', 'a:=1',
            '--params-file', 'first.yaml', '-r', '__ns:=/arm', '--params-file', 'second.yaml',
            '--', '--params-file', 'after.yaml', '--ros-args', '--params-file']
    assert params_files(argv) == ['first.yaml', 'second.yaml']
    assert params_files(['dh_sim_node']) == []


@pytest.mark.parametrize('values, words', [
    ([0.0] * 5, '5 values for 6 joints (joint1, joint2, joint3, joint4, joint5, joint6)'),
    ([0.0] * 7, '7 values for 6 joints (joint1, joint2, joint3, joint4, joint5, joint6)'),
    ([0.0, math.nan, 0.0, math.inf, 0.0, 0.0], 'joint2 is nan, joint4 is inf'),
])
def test_a_forward_command_of_the_wrong_length_or_not_finite_is_refused(values, words):
    joints = [f'joint{k}' for k in range(1, 7)]
    assert forward_command_problem(joints, values) == words
    assert forward_command_problem(joints, [0.5] * 6) is None

"""A ros2_controllers.yaml, unchanged, configures a dh_sim_node's controllers (over DDS)."""

import textwrap

from control_msgs.action import FollowJointTrajectory
from control_msgs.srv import QueryTrajectoryState
from controller_manager_msgs.srv import (ListControllers, LoadController, SwitchController,
                                         UnloadController)
from dh_robot_sim import load_preset
from dh_robot_sim.ros import lifecycle
from dh_robot_sim.ros.controllers import ControllersFile
import numpy as np
import pytest
import rclpy
from rclpy.action import ActionClient
from ros_harness import controller_parameters, FollowClient, goal_of, Simulator
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros

PUMA = load_preset('puma560')
JOINTS = ', '.join(PUMA.joint_names)
# as a MoveIt config writes one: types under controller_manager, a gripper this simulator
# has no type for, a forward controller over the arm's joints, after the arm's controller
CONTROLLERS_YAML = textwrap.dedent(f"""\
    controller_manager:
      ros__parameters:
        update_rate: 100
        arm_controller:
          type: joint_trajectory_controller/JointTrajectoryController
        joint_state_broadcaster:
          type: joint_state_broadcaster/JointStateBroadcaster
        hand_controller:
          type: position_controllers/GripperActionController
        forward_position_controller:
          type: forward_command_controller/ForwardCommandController
    arm_controller:
      ros__parameters:
        joints: [{JOINTS}]
        command_interfaces: [position]
        state_interfaces: [position, velocity]
        allow_nonzero_velocity_at_trajectory_end: true
        action_monitor_rate: 20
    hand_controller:
      ros__parameters:
        joint: hand_joint
    forward_position_controller:
      ros__parameters:
        joints: [{JOINTS}]
        interface_name: position
    """)


@pytest.fixture(scope='module')
def cell(tmp_path_factory):
    path = tmp_path_factory.mktemp('config') / 'ros2_controllers.yaml'
    path.write_text(CONTROLLERS_YAML)
    simulator = Simulator('-p', 'preset:=puma560', '--params-file', str(path))
    yield simulator
    code, err = simulator.stop()
    assert code == 0 and 'Traceback' not in err, err[-3000:]


@pytest.fixture
def client(cell, context):
    client = FollowClient(context, name='arm_client')
    client.probe.wait_for_subscriber(timeout=20.0)
    yield client
    client.close()


def call(probe, kind, service, node='controller_manager', **fields):
    client = probe.node.create_client(kind, f'{node}/{service}')
    assert probe.spin_until(client.service_is_ready, 20.0), service
    future = client.call_async(kind.Request(**fields))
    assert probe.spin_until(future.done, 10.0), service
    probe.node.destroy_client(client)
    return future.result()


def states(probe):
    return {c.name: (c.type, c.state) for c in
            call(probe, ListControllers, 'list_controllers').controller}


def test_the_files_controllers_are_loaded_in_its_order_and_the_later_claimant_waits(cell,
                                                                                    client):
    listed = states(client.probe)
    assert list(listed) == ['arm_controller', 'joint_state_broadcaster',
                            'forward_position_controller']
    assert listed['arm_controller'] == (
        'joint_trajectory_controller/JointTrajectoryController', 'active')
    assert listed['joint_state_broadcaster'][1] == 'active'
    assert listed['forward_position_controller'][1] == 'inactive'
    err = cell.stderr()
    hand = [line for line in err.splitlines() if 'hand_controller' in line]
    assert len(hand) == 1 and 'position_controllers/GripperActionController' in hand[0]
    waits = [line for line in err.splitlines() if 'forward_position_controller' in line]
    assert len(waits) == 1 and "claimed by 'arm_controller'" in waits[0], err


def test_the_trajectory_controller_takes_the_files_name_and_parameters(cell, client):
    values = controller_parameters(client.probe, node_name='arm_controller')
    assert values['allow_nonzero_velocity_at_trajectory_end'] is True
    assert values['action_monitor_rate'] == 20.0
    arm = ActionClient(client.node, FollowJointTrajectory,
                       'arm_controller/follow_joint_trajectory')
    assert client.probe.spin_until(arm.server_is_ready, 20.0)
    future = arm.send_goal_async(goal_of(PUMA.joint_names, [(0.3, [0.2] * 6, [0.1] * 6, [])]))
    assert client.probe.spin_until(future.done, 10.0) and future.result().accepted
    arm.destroy()


def test_a_forward_controller_switched_in_moves_the_arm_and_refuses_a_wrong_length(cell,
                                                                                   client):
    probe = client.probe
    answer = call(probe, SwitchController, 'switch_controller',
                  activate_controllers=['forward_position_controller'],
                  deactivate_controllers=['arm_controller'],
                  strictness=SwitchController.Request.STRICT)
    assert answer.ok
    publisher = probe.node.create_publisher(Float64MultiArray,
                                            'forward_position_controller/commands', 10)
    target = [0.1, -0.2, 0.3, 0.0, 0.5, -0.1]
    probe.states.clear()
    assert probe.spin_until(lambda: publisher.publish(Float64MultiArray(data=target)) or (
        probe.states and np.allclose(probe.states[-1].position, target, atol=1e-12)), 10.0)
    publisher.publish(Float64MultiArray(data=[0.0] * 5))
    assert probe.spin_until(lambda: 'forward_position_controller/commands refused: 5 values '
                            'for 6 joints' in cell.stderr())
    publisher.publish(Float64MultiArray(data=[float('nan')] + [0.0] * 5))
    probe.spin_for(0.5)
    assert np.allclose(probe.states[-1].position, target, atol=1e-12)
    query = call(probe, QueryTrajectoryState, 'query_state', node='arm_controller')
    assert not query.success and query.message == 'the controller is not active'
    assert call(probe, SwitchController, 'switch_controller',
                activate_controllers=['arm_controller'],
                deactivate_controllers=['forward_position_controller'],
                strictness=SwitchController.Request.STRICT).ok
    publisher.publish(Float64MultiArray(data=[0.0] * 6))  # inactive: ignored
    probe.spin_for(0.5)
    assert np.allclose(probe.states[-1].position, target, atol=1e-12)


def test_the_forward_controller_and_the_broadcaster_are_nodes_with_their_parameters(cell,
                                                                                    client):
    probe = client.probe
    forward = controller_parameters(probe, node_name='forward_position_controller')
    assert forward['joints'] == list(PUMA.joint_names)
    assert forward['interface_name'] == 'position'
    broadcaster = controller_parameters(probe, node_name='joint_state_broadcaster')
    assert {name: broadcaster[name] for name in (
        'use_local_topics', 'joints', 'interfaces', 'frame_id',
        'publish_dynamic_joint_states')} == {
        'use_local_topics': False, 'joints': [], 'interfaces': [], 'frame_id': 'base_link',
        'publish_dynamic_joint_states': True}
    assert probe.set_parameters(node_name='forward_position_controller',
                                interface_name='velocity')[0].successful is False
    # unloaded, its node goes; loaded again, it comes back with the file's parameters
    for service, kind in (('unload_controller', UnloadController),
                          ('load_controller', LoadController)):
        assert call(probe, kind, service, name='forward_position_controller').ok, service
        present = service == 'load_controller'
        assert probe.spin_until(lambda: ('forward_position_controller' in
                                         probe.node.get_node_names()) == present, 10.0)
    assert controller_parameters(probe, ['joints'], 'forward_position_controller') == {
        'joints': list(PUMA.joint_names)}


def test_the_files_are_those_of_the_command_line_the_program_started_rclpy_with(tmp_path,
                                                                                monkeypatch):
    # put back after: the other tests' nodes in this process read the command line too
    monkeypatch.setattr(lifecycle, '_COMMAND_LINE', [])
    path = tmp_path / 'ros2_controllers.yaml'
    path.write_text(CONTROLLERS_YAML)
    given = ['dh_sim_node', '--ros-args', '-p', 'preset:=puma560', '--params-file', str(path)]
    assert lifecycle.init_or_report('dh_sim_node', given)  # as main(args), not sys.argv
    try:
        listed = ControllersFile()
    finally:
        rclpy.try_shutdown()
    assert [name for name, _ in listed.listed] == ['arm_controller', 'joint_state_broadcaster',
                                                   'hand_controller',
                                                   'forward_position_controller']
    assert listed.sections['forward_position_controller']['interface_name'] == 'position'

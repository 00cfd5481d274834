"""controller_manager beside a real dh_sim_node, over DDS, as `ros2 control` drives one."""

from action_msgs.msg import GoalStatus
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import DynamicJointState
from controller_manager_msgs.srv import (CleanupController, ConfigureController,
                                         ListControllers, ListControllerTypes,
                                         ListHardwareComponents, ListHardwareInterfaces,
                                         LoadController, SetHardwareComponentState,
                                         SwitchController, UnloadController)
from dh_robot_sim import load_preset
import numpy as np
import pytest
from rclpy.action import ActionClient
from ros_harness import Probe, Simulator
from trajectory_msgs.msg import JointTrajectoryPoint

pytestmark = pytest.mark.ros

PUMA = load_preset('puma560')
JTC = 'joint_trajectory_controller'
JSB = 'joint_state_broadcaster'
STRICT, BEST_EFFORT = SwitchController.Request.STRICT, SwitchController.Request.BEST_EFFORT


class ControlClient:
    """A client of the controller manager's services, and of the trajectory controller."""

    def __init__(self, context):
        self.probe = Probe(context)
        node = self.probe.node
        self.clients = {name: node.create_client(kind, f'controller_manager/{name}')
                        for kind, name in (
                            (ListControllers, 'list_controllers'),
                            (ListControllerTypes, 'list_controller_types'),
                            (ListHardwareComponents, 'list_hardware_components'),
                            (ListHardwareInterfaces, 'list_hardware_interfaces'),
                            (SwitchController, 'switch_controller'),
                            (LoadController, 'load_controller'),
                            (ConfigureController, 'configure_controller'),
                            (UnloadController, 'unload_controller'),
                            (CleanupController, 'cleanup_controller'),
                            (SetHardwareComponentState, 'set_hardware_component_state'))}
        self.follow = ActionClient(node, FollowJointTrajectory,
                                   f'{JTC}/follow_joint_trajectory')

    def call(self, service, **fields):
        client = self.clients[service]
        assert self.probe.spin_until(client.service_is_ready, 20.0), service
        future = client.call_async(client.srv_type.Request(**fields))
        assert self.probe.spin_until(future.done, 10.0), f'{service} unanswered'
        return future.result()

    def states(self):
        """Return {controller name: state} as list_controllers answers."""
        return {c.name: c.state for c in self.call('list_controllers').controller}

    def switch(self, activate=(), deactivate=(), strictness=STRICT):
        return self.call('switch_controller', activate_controllers=list(activate),
                         deactivate_controllers=list(deactivate), strictness=strictness).ok

    def goal_accepted(self, q):
        """Send a goal to ``q`` in 0.2 s; return whether it was accepted (and then reached)."""
        assert self.follow.wait_for_server(timeout_sec=20.0)
        goal = FollowJointTrajectory.Goal()
        goal.trajectory.joint_names = list(PUMA.joint_names)
        point = JointTrajectoryPoint(positions=list(q))
        point.time_from_start.nanosec = 200_000_000
        goal.trajectory.points = [point]
        future = self.follow.send_goal_async(goal)
        assert self.probe.spin_until(future.done, 10.0)
        handle = future.result()
        if not handle.accepted:
            return False
        result = handle.get_result_async()
        assert self.probe.spin_until(result.done, 10.0)
        assert result.result().status == GoalStatus.STATUS_SUCCEEDED
        return True

    def close(self):
        self.follow.destroy()
        self.probe.close()


@pytest.fixture(scope='module')
def puma():
    simulator = Simulator('-p', 'preset:=puma560')
    yield simulator
    code, err = simulator.stop()
    assert code == 0 and 'Traceback' not in err, err[-3000:]


@pytest.fixture
def control(puma, context):
    client = ControlClient(context)
    client.probe.wait_for_subscriber(timeout=20.0)
    client.switch([JTC, JSB], [], BEST_EFFORT)
    yield client
    client.close()


def test_without_a_file_a_trajectory_controller_and_a_broadcaster_are_active(control):
    listed = {c.name: c for c in control.call('list_controllers').controller}
    assert {name: c.state for name, c in listed.items()} == {JTC: 'active', JSB: 'active'}
    trajectory = listed[JTC]
    assert trajectory.type == 'joint_trajectory_controller/JointTrajectoryController'
    assert list(trajectory.claimed_interfaces) == [f'{j}/position' for j in PUMA.joint_names]
    states = list(trajectory.required_state_interfaces)
    assert states[:2] == ['joint1/position', 'joint1/velocity']
    assert list(listed[JSB].claimed_interfaces) == []
    types = control.call('list_controller_types')
    assert 'forward_command_controller/ForwardCommandController' in types.types
    interfaces = control.call('list_hardware_interfaces')
    assert [(i.name, i.is_claimed) for i in interfaces.command_interfaces] == [
        (f'{j}/position', True) for j in PUMA.joint_names]
    assert len(interfaces.state_interfaces) == 2 * PUMA.dof
    component, = control.call('list_hardware_components').component
    assert (component.type, component.state.label) == ('system', 'active')


def test_an_inactive_trajectory_controller_rejects_goals_and_an_active_one_takes_them(control):
    assert control.switch(deactivate=[JTC])
    assert control.states()[JTC] == 'inactive'
    assert not control.goal_accepted([0.1] * 6)
    interfaces = control.call('list_hardware_interfaces').command_interfaces
    assert not any(i.is_claimed for i in interfaces)
    assert control.switch(activate=[JTC])
    assert control.goal_accepted([0.1] * 6)
    assert control.probe.spin_until(lambda: np.allclose(
        control.probe.states[-1].position, [0.1] * 6, atol=1e-9))


def test_the_broadcaster_publishes_dynamic_joint_states_of_each_interface(control):
    heard = []
    control.probe.node.create_subscription(DynamicJointState, 'dynamic_joint_states',
                                           heard.append, 10)
    q = np.radians([10, -20, 30, 0, 45, 0])
    control.probe.command_and_wait([], q)
    assert control.probe.spin_until(lambda: heard and np.allclose(
        [v.values[0] for v in heard[-1].interface_values], q, rtol=0.0, atol=1e-12))
    last = heard[-1]
    assert last.joint_names == list(PUMA.joint_names)
    assert all(v.interface_names == ['position', 'velocity'] for v in last.interface_values)
    control.probe.spin_for(0.3)  # at rest, republished: no velocity
    assert [v.values[1] for v in heard[-1].interface_values] == [0.0] * PUMA.dof


def test_an_inactive_broadcaster_publishes_no_joint_states(control):
    assert control.switch(deactivate=[JSB])
    control.probe.spin_for(0.3)
    control.probe.states.clear()
    control.probe.spin_for(0.5)
    assert control.probe.states == []
    assert control.switch(activate=[JSB])
    assert control.probe.spin_until(lambda: control.probe.states, 5.0)


@pytest.mark.parametrize('activate, deactivate, strictness', [
    (['gripper_controller'], [], STRICT),
    ([JTC], [JTC], STRICT),
    ([f'c{k}' for k in range(2000)], [], BEST_EFFORT),
    ([JTC], [], 9),
])
def test_bad_switches_answer_false_and_change_nothing(control, puma, activate, deactivate,
                                                      strictness):
    assert not control.switch(activate, deactivate, strictness)
    assert control.states() == {JTC: 'active', JSB: 'active'}
    assert 'switch_controller refused' in puma.stderr()


def test_the_lifecycle_calls_refuse_what_the_real_manager_refuses(control, puma):
    assert not control.call('load_controller', name='hand_controller').ok  # no type given
    assert not control.call('unload_controller', name=JTC).ok  # active
    assert not control.call('cleanup_controller', name='ghost').ok
    assert not control.call('set_hardware_component_state', name='other_arm').ok
    assert control.switch(deactivate=[JTC])
    assert control.call('cleanup_controller', name=JTC).ok
    assert control.states()[JTC] == 'unconfigured'
    assert control.call('configure_controller', name=JTC).ok
    assert control.switch(activate=[JTC])
    assert control.states() == {JTC: 'active', JSB: 'active'}
    assert 'unload_controller refused' in puma.stderr()


def test_a_new_robot_keeps_its_controllers_over_its_own_joints(control):
    assert control.probe.set_parameters(preset='scara')[0].successful
    control.probe.spin_for(0.3)
    assert control.probe.call('set').success
    scara = load_preset('scara')
    listed = {c.name: c for c in control.call('list_controllers').controller}
    assert listed[JTC].state == 'active'
    assert list(listed[JTC].claimed_interfaces) == [f'{j}/position' for j in scara.joint_names]
    assert control.probe.set_parameters(preset='puma560')[0].successful
    control.probe.spin_for(0.3)
    assert control.probe.call('set').success

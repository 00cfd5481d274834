"""The node's parameter services, on their helper thread: rclpy's answers, bounded requests."""

from dh_robot_sim.parameters import PARAMETERS
from dh_robot_sim.ros import node_parameters as node_parameters_module
from dh_robot_sim.ros.node import DhSimNode
from dh_robot_sim.ros.parameter_server import MAX_REQUEST_NAMES
import pytest
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import (DescribeParameters, GetParameters, GetParameterTypes,
                                ListParameters, SetParameters, SetParametersAtomically)
from rclpy.parameter import Parameter
from ros_harness import Probe

pytestmark = pytest.mark.ros
OURS_AND_RCLPYS = sorted([spec.name for spec in PARAMETERS]
                         + ['start_type_description_service', 'use_sim_time'])


@pytest.fixture
def served(context):
    """Yield (node, probe, call): call(service type, name, request) answers over DDS."""
    node = DhSimNode(context=context, parameter_overrides=[Parameter('preset', value='scara')])
    probe = Probe(context, extra_nodes=[node])
    clients = {}

    def call(service_type, name, request, timeout=10.0):
        if name not in clients:
            clients[name] = probe.node.create_client(service_type, f'dh_sim_node/{name}')
        assert probe.spin_until(clients[name].service_is_ready, timeout), f'{name} not served'
        future = clients[name].call_async(request)
        assert probe.spin_until(future.done, timeout), f'{name} did not answer'
        return future.result()
    try:
        yield node, probe, call
    finally:
        probe.close()
        node.destroy_node()


def test_reads_answer_as_rclpy_does(served):
    node, probe, call = served
    answer = call(GetParameters, 'get_parameters',
                  GetParameters.Request(names=['convention', 'workspace_samples']))
    assert [v.string_value for v in answer.values[:1]] == ['standard']
    assert answer.values[1].integer_value == node.get_parameter('workspace_samples').value
    # one undeclared name: rclpy answers an empty list
    assert call(GetParameters, 'get_parameters',
                GetParameters.Request(names=['convention', 'nobody'])).values == []
    types = call(GetParameterTypes, 'get_parameter_types',
                 GetParameterTypes.Request(names=['joint_types', 'use_sim_time'])).types
    assert list(types) == [ParameterType.PARAMETER_STRING_ARRAY, ParameterType.PARAMETER_BOOL]
    described = call(DescribeParameters, 'describe_parameters',
                     DescribeParameters.Request(names=['frame_id'])).descriptors
    assert described[0].name == 'frame_id' and described[0].read_only
    listed = call(ListParameters, 'list_parameters', ListParameters.Request()).result
    assert sorted(listed.names) == OURS_AND_RCLPYS


def test_a_request_of_more_names_than_the_bound_is_refused_at_once(served, capfd):
    node, probe, call = served
    names = ['convention'] * (MAX_REQUEST_NAMES + 1)
    for service_type, name in ((GetParameters, 'get_parameters'),
                               (DescribeParameters, 'describe_parameters'),
                               (GetParameterTypes, 'get_parameter_types')):
        answer = call(service_type, name, service_type.Request(names=names))
        assert len(answer.get_fields_and_field_types()) == 1 and not getattr(
            answer, next(iter(answer.get_fields_and_field_types())))
    huge = call(GetParameters, 'get_parameters',
                GetParameters.Request(names=[f'n{k}' for k in range(100000)]))
    assert huge.values == []
    assert call(GetParameters, 'get_parameters', GetParameters.Request(
        names=['convention'] * MAX_REQUEST_NAMES)).values[0].string_value == 'standard'
    parameters = [Parameter('show_frames', value=True).to_parameter_msg()] * (
        MAX_REQUEST_NAMES + 1)
    results = call(SetParameters, 'set_parameters',
                   SetParameters.Request(parameters=parameters)).results
    assert len(results) == 1 and not results[0].successful
    assert results[0].reason == f'more than {MAX_REQUEST_NAMES} parameters'
    atomic = call(SetParametersAtomically, 'set_parameters_atomically',
                  SetParametersAtomically.Request(parameters=parameters)).result
    assert not atomic.successful and node.get_parameter('show_frames').value is False
    logged = capfd.readouterr().err
    assert (f'parameter request refused: get_parameters refused: {MAX_REQUEST_NAMES + 1} '
            f'entries, more than the {MAX_REQUEST_NAMES} a request may have') in logged


def test_sets_run_the_nodes_own_checks_one_result_each(served):
    node, probe, call = served
    results = call(SetParameters, 'set_parameters', SetParameters.Request(parameters=[
        Parameter('max_joint_velocity', value=0.5).to_parameter_msg(),
        Parameter('max_joint_velocity', value='fast').to_parameter_msg(),
        Parameter('nobody', value=1).to_parameter_msg()])).results
    assert [r.successful for r in results] == [True, False, False]
    assert node.get_parameter('max_joint_velocity').value == 0.5
    assert results[2].reason.startswith('Invalid access to undeclared parameter')  # rclpy's


def test_rclpys_own_parameters_are_taken_at_start_up_only(served):
    node, probe, call = served
    results = call(SetParameters, 'set_parameters', SetParameters.Request(parameters=[
        Parameter('use_sim_time', value=True).to_parameter_msg(),
        Parameter('use_sim_time', value=False).to_parameter_msg(),
        Parameter('start_type_description_service', value=False).to_parameter_msg()])).results
    assert not results[0].successful
    assert results[0].reason == ('use_sim_time is taken at start-up only (--ros-args -p '
                                 'use_sim_time:=...); it stays false')
    assert results[1].successful  # the value it has
    assert not results[2].successful
    assert node.get_parameter('use_sim_time').value is False
    assert not node.get_clock().ros_time_is_active
    probe.command_and_wait(['joint1'], [0.3])  # timers and stamps still on wall time


def test_a_request_naming_preset_many_times_loads_only_the_last(served, monkeypatch):
    node, probe, call = served
    loaded = []
    real = node_parameters_module.preset_parameters
    monkeypatch.setattr(node_parameters_module, 'preset_parameters',
                        lambda name: loaded.append(name) or real(name))
    names = ['puma560', 'ur5e', 'panda', 'stanford'] * 24 + ['gen3']
    result = call(SetParametersAtomically, 'set_parameters_atomically',
                  SetParametersAtomically.Request(parameters=[
                      Parameter('preset', value=name).to_parameter_msg() for name in names]))
    assert result.result.successful and loaded == ['gen3']
    assert probe.spin_until(lambda: len(node.get_parameter('joint_types').value) == 7)
    last_counts = call(SetParametersAtomically, 'set_parameters_atomically',
                       SetParametersAtomically.Request(parameters=[
                           Parameter('preset', value=name).to_parameter_msg()
                           for name in ['/etc/shadow'] * 50 + ['scara']]))
    assert last_counts.result.successful and loaded == ['gen3', 'scara']
    refused = call(SetParametersAtomically, 'set_parameters_atomically',
                   SetParametersAtomically.Request(parameters=[
                       Parameter('preset', value=name).to_parameter_msg()
                       for name in ['scara'] * 50 + ['/etc/shadow']]))
    assert not refused.result.successful and loaded == ['gen3', 'scara', '/etc/shadow']
    assert "unknown preset '/etc/shadow'" in refused.result.reason
    assert node.get_parameter('preset').value == 'scara'

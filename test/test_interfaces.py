"""control_msgs, controller_manager_msgs, tf2_msgs: the distro's types, never a second copy."""

import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(__file__), '..'))

# Measured from the upstream sources with each distro's own rosidl; TFMessage's
# is the hash that robot_state_publisher's /tf carries. controller_manager_msgs: ros2_control
# 4.46.0 (jazzy) and 5.16.0 (kilted); DynamicJointState and InterfaceValue: control_msgs
# 5.8.0 (jazzy) and 6.8.0 (kilted), each package built whole with the venv's colcon and
# rosidl and read from its share/<package>/<kind>/<Name>.json; QueryTrajectoryState, the same
# file on both branches, built alone from control_msgs' jazzy branch in the same way.
# The hashes the two distros share, then each one's own.
SHARED_HASHES = {
    'control_msgs/msg/DynamicJointState':
        'RIHS01_18024c98a62697680f581108eeed40b28fb4542fa0ac5a8e36f56c62b6813d26',
    'control_msgs/msg/InterfaceValue':
        'RIHS01_74a12144ef6b7af67533195cb30f7f607d3301b66950208a72d280695f3e190c',
    'control_msgs/srv/QueryTrajectoryState':
        'RIHS01_4a0935dffef18bc5b9e101c9d03d84e681ecd4cebd724b8f11fde008751a325a',
    'controller_manager_msgs/msg/ChainConnection':
        'RIHS01_2daecd1da4b171f48b291c79747657a651eb1ab8821b68e38b1c88c736bba91c',
    'controller_manager_msgs/msg/ControllerManagerActivity':
        'RIHS01_35b7de5d611b6780e89732de325f2f765eacdb8a7adfe5821a27af4a03a7c244',
    'controller_manager_msgs/msg/ControllerState':
        'RIHS01_9a8780ab9814b6032978a07c6c7033cf1a7894ac8d948a6fb72afea07b04cc83',
    'controller_manager_msgs/msg/HardwareInterface':
        'RIHS01_b4c556991db81ca56a49338b5e8f0675a6707faee54fba161d2bbd4d963d418a',
    'controller_manager_msgs/msg/NamedLifecycleState':
        'RIHS01_b7947b6f8df8f7e93d1cb8d115842fb0eeddfa6fb5c7b86cc0f3cafd55be4c1f',
    'controller_manager_msgs/srv/CleanupController':
        'RIHS01_0e5e0da84cf97150abbb3a4e2249c67e6f43dba01ed9b7228b4deaab8838ec4b',
    'controller_manager_msgs/srv/ConfigureController':
        'RIHS01_b5de498113f4eabc7b932e019ca0498d67304b1ca465fe8a426ea89644865ff9',
    'controller_manager_msgs/srv/ListControllerTypes':
        'RIHS01_873e8d2bb81b8b5903ca736d299ba959f929efec4b4a18d17354b8b322822e05',
    'controller_manager_msgs/srv/ListControllers':
        'RIHS01_4f8e36bb1fa5afdeba45c2d56ae6a2097b1493a253f961dd6290c085033bd189',
    'controller_manager_msgs/srv/ListHardwareInterfaces':
        'RIHS01_c3e561a6e8cc7b9d577d8065c783038e51f6950cbe9bed67fb117a3e2e04d8f1',
    'controller_manager_msgs/srv/LoadController':
        'RIHS01_e37f7596c50c88cf8cb7a10cd376ff7579850cc63b5e787e9c8f11981f9ab4d2',
    'controller_manager_msgs/srv/ReloadControllerLibraries':
        'RIHS01_485cd0040f8a343a9596155b967363e1bc715f034bbb111f795c73d9d8056a9b',
    'controller_manager_msgs/srv/SetHardwareComponentState':
        'RIHS01_940b15846ed3e1fb561ab45edf77a992b811fd59c574f45d5205a84a0deb2f65',
    'controller_manager_msgs/srv/SwitchController':
        'RIHS01_d4ad10aa5da7808bc522d55d4123d8ef79de73d049d165639d7663ac37cc9895',
    'controller_manager_msgs/srv/UnloadController':
        'RIHS01_4055728e84c041348648d7f808c6681562000e3a9ce9fbb42c3350df25773f16',
    'tf2_msgs/msg/TFMessage':
        'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
}
TYPE_HASHES = {
    'jazzy': {**SHARED_HASHES,
              'control_msgs/action/FollowJointTrajectory':
                  'RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6',
              'controller_manager_msgs/msg/HardwareComponentState':
                  'RIHS01_8723f76b60e3ea54920065e3e777d93c68b76fc12839ad6a6ca4e0a6439b384c',
              'controller_manager_msgs/srv/ListHardwareComponents':
                  'RIHS01_2ff105e609928671af16413362c0fdd089e1dd50c5a49d830db603ba8e4439c8'},
    'kilted': {**SHARED_HASHES,
               'control_msgs/action/FollowJointTrajectory':
                   'RIHS01_ff29901b2693f5deb847e96084a1c2cdb26e70b7c847be21859b70a55fb29cf0',
               'controller_manager_msgs/msg/HardwareComponentState':
                   'RIHS01_42dd5e6ce049005558e2e8d12cbb0003087fb3b7914b69148a915d7267ec7618',
               'controller_manager_msgs/srv/ListHardwareComponents':
                   'RIHS01_da29c2bbff9ec4f28d2815b9906ff51e419cebb6e79e216d4350110459b5164f'},
}


def distro():
    """Return the ROS 2 distro of this venv's rclpy: jazzy (rclpy 7) or kilted (rclpy 9)."""
    major = int(importlib.metadata.version('rclpy').split('.')[0])
    return {7: 'jazzy', 9: 'kilted'}[major]


def type_hash(type_name):
    """Return the RIHS01 hash rosidl wrote for ``type_name`` (package/kind/Name)."""
    package, kind, name = type_name.split('/')
    prefixes = os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [sys.prefix]
    path = next(candidate for candidate in (
        os.path.join(prefix, 'share', package, kind, f'{name}.json') for prefix in prefixes)
        if os.path.isfile(candidate))
    with open(path) as stream:
        hashes = json.load(stream)['type_hashes']
    return next(entry['hash_string'] for entry in hashes if entry['type_name'] == type_name)


@pytest.mark.parametrize('type_name', sorted(TYPE_HASHES['jazzy']))
def test_each_type_hashes_as_the_distros_own(type_name):
    assert type_hash(type_name) == TYPE_HASHES[distro()][type_name]


def test_the_types_the_node_uses_import_and_kilted_feedback_has_its_indices():
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import (JointComponentTolerance, JointTolerance,
                                  JointTrajectoryControllerState)
    from tf2_msgs.msg import TFMessage
    assert FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED == -4
    assert JointComponentTolerance.ROTATION == 5
    assert 'speed_scaling_factor' in JointTrajectoryControllerState.get_fields_and_field_types()
    assert list(TFMessage.get_fields_and_field_types()) == ['transforms']
    assert 'acceleration' in JointTolerance.get_fields_and_field_types()
    feedback = FollowJointTrajectory.Feedback.get_fields_and_field_types()
    assert ('index' in feedback and 'multi_dof_index' in feedback) == (distro() == 'kilted')


def test_the_controller_manager_services_have_the_fields_it_fills():
    from controller_manager_msgs.msg import ControllerState, HardwareComponentState
    from controller_manager_msgs.srv import (CleanupController, ConfigureController,
                                             ListControllers, ListControllerTypes,
                                             ListHardwareComponents, ListHardwareInterfaces,
                                             LoadController, ReloadControllerLibraries,
                                             SetHardwareComponentState, SwitchController,
                                             UnloadController)
    switch = SwitchController.Request.get_fields_and_field_types()
    assert switch == {'activate_controllers': 'sequence<string>',
                      'deactivate_controllers': 'sequence<string>', 'strictness': 'int32',
                      'activate_asap': 'boolean', 'timeout': 'builtin_interfaces/Duration'}
    assert (SwitchController.Request.BEST_EFFORT, SwitchController.Request.STRICT,
            SwitchController.Request.AUTO, SwitchController.Request.FORCE_AUTO) == (1, 2, 3, 4)
    assert SwitchController.Response.get_fields_and_field_types() == {
        'ok': 'boolean', 'message': 'string'}
    assert ListControllers.Response.get_fields_and_field_types() == {
        'controller': 'sequence<controller_manager_msgs/ControllerState>'}
    assert list(ControllerState.get_fields_and_field_types()) == [
        'name', 'state', 'type', 'is_async', 'update_rate', 'claimed_interfaces',
        'required_command_interfaces', 'required_state_interfaces', 'is_chainable',
        'is_chained', 'exported_state_interfaces', 'reference_interfaces', 'chain_connections']
    assert ListControllerTypes.Response.get_fields_and_field_types() == {
        'types': 'sequence<string>', 'base_classes': 'sequence<string>'}
    for service in (LoadController, ConfigureController, CleanupController, UnloadController):
        assert service.Request.get_fields_and_field_types() == {'name': 'string'}
        assert service.Response.get_fields_and_field_types() == {'ok': 'boolean'}
    assert ReloadControllerLibraries.Request.get_fields_and_field_types() == {
        'force_kill': 'boolean'}
    assert SetHardwareComponentState.Request.get_fields_and_field_types() == {
        'name': 'string', 'target_state': 'lifecycle_msgs/State'}
    assert list(ListHardwareInterfaces.Response.get_fields_and_field_types()) == [
        'command_interfaces', 'state_interfaces']
    assert ListHardwareComponents.Response.get_fields_and_field_types() == {
        'component': 'sequence<controller_manager_msgs/HardwareComponentState>'}
    # ros2_control 5.x (Kilted) dropped 4.x's deprecated class_type
    component = HardwareComponentState.get_fields_and_field_types()
    assert 'plugin_name' in component and 'state' in component
    assert ('class_type' in component) == (distro() == 'jazzy')


def test_joint_state_broadcasters_dynamic_joint_state_imports():
    from control_msgs.msg import DynamicJointState, InterfaceValue
    assert DynamicJointState.get_fields_and_field_types() == {
        'header': 'std_msgs/Header', 'joint_names': 'sequence<string>',
        'interface_values': 'sequence<control_msgs/InterfaceValue>'}
    value = InterfaceValue(interface_names=['position', 'velocity'], values=[1.0, 0.0])
    assert list(value.values) == [1.0, 0.0]


def test_package_xml_depends_on_the_distros_packages():
    depends = {element.text for element in ElementTree.parse(
        os.path.join(REPOSITORY, 'package.xml')).getroot().iter('exec_depend')}
    assert {'control_msgs', 'controller_manager_msgs', 'lifecycle_msgs', 'tf2_msgs'} <= depends


def test_a_desktop_workspace_holding_the_repository_builds_no_second_interfaces(tmp_path):
    colcon = shutil.which('colcon', path=os.path.dirname(sys.executable))
    workspace = tmp_path / 'workspace'
    (workspace / 'src').mkdir(parents=True)
    shutil.copytree(REPOSITORY, workspace / 'src' / 'dh_robot_sim', symlinks=True,
                    ignore=shutil.ignore_patterns('.venv', 'build', 'install', 'log', '.git'))
    listed = subprocess.run([colcon, 'list', '--names-only'], cwd=workspace, check=True,
                            capture_output=True, text=True).stdout.split()
    assert listed == ['dh_robot_sim']
    subprocess.run([colcon, 'build', '--event-handlers', 'console_cohesion-', 'summary-'],
                   cwd=workspace, check=True, capture_output=True, text=True)
    built = sorted(os.listdir(workspace / 'install'))
    assert not {'control_msgs', 'controller_manager_msgs', 'tf2_msgs'} & set(built)
    assert 'dh_robot_sim' in built

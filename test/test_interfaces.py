"""control_msgs and tf2_msgs: the distro's types, hash for hash, and never a second copy."""

import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(__file__), '..'))

# Measured from the upstream sources with each distro's own rosidl (issue 21); TFMessage's
# is the hash that robot_state_publisher's /tf carries.
TYPE_HASHES = {
    'jazzy': {
        'control_msgs/action/FollowJointTrajectory':
            'RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6',
        'tf2_msgs/msg/TFMessage':
            'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
    },
    'kilted': {
        'control_msgs/action/FollowJointTrajectory':
            'RIHS01_ff29901b2693f5deb847e96084a1c2cdb26e70b7c847be21859b70a55fb29cf0',
        'tf2_msgs/msg/TFMessage':
            'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
    },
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


def test_package_xml_depends_on_the_distros_packages():
    depends = {element.text for element in ElementTree.parse(
        os.path.join(REPOSITORY, 'package.xml')).getroot().iter('exec_depend')}
    assert {'control_msgs', 'tf2_msgs'} <= depends


def test_a_desktop_workspace_holding_the_repository_builds_no_second_control_msgs(tmp_path):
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
    assert 'control_msgs' not in built and 'tf2_msgs' not in built and 'dh_robot_sim' in built

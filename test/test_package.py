"""Package-wide rules: the core never imports rclpy, file headers, the RViz config's topics."""

import os
import subprocess
import sys

import yaml

PACKAGE = os.path.join(os.path.dirname(__file__), '..')
CORE = ('dh_robot_sim', 'dh_robot_sim.kinematics', 'dh_robot_sim.robot', 'dh_robot_sim.ik',
        'dh_robot_sim.parameters', 'dh_robot_sim.presets', 'dh_robot_sim.commands',
        'dh_robot_sim.motion', 'dh_robot_sim.markers', 'dh_robot_sim.urdf',
        'dh_robot_sim.workspace', 'dh_robot_sim.cli', 'dh_robot_sim.bodies',
        'dh_robot_sim.collision', 'dh_robot_sim.tolerances',
        # the panel's plain parts: the page and its editors, testable without rclpy
        'dh_robot_sim.panel.controls', 'dh_robot_sim.panel.viewer', 'dh_robot_sim.panel.page')
AMENT_TEMPLATES = ('test/test_flake8.py', 'test/test_pep257.py')
LICENCE_LINE = 'Licensed under the ' + 'Apache License'


def test_the_core_never_imports_rclpy():
    script = (f'import sys\nfor name in {CORE!r}:\n    __import__(name)\n'
              'from dh_robot_sim import load_preset\n'
              'robot = load_preset("puma560")\n'
              'robot.ik(robot.fk(robot.home)); robot.fk_batch([robot.home])\n'
              'from dh_robot_sim.markers import RobotScene\n'
              'RobotScene(robot).markers(robot.home)\n'
              'from dh_robot_sim.urdf import robot_to_urdf\nrobot_to_urdf(robot)\n'
              'from dh_robot_sim.workspace import sample_workspace\n'
              'sample_workspace(robot, 10)\n'
              'loaded = sorted(m for m in sys.modules if m.split(".")[0] in '
              '("rclpy", "rcl_interfaces", "sensor_msgs", "visualization_msgs"))\n'
              'print(",".join(loaded))\n')
    result = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == ''
    # and the check sees an import when there is one
    result = subprocess.run([sys.executable, '-c', script.replace(
        'import sys\n', 'import sys\nimport dh_robot_sim.ros.qos\n', 1)],
        capture_output=True, text=True, check=True)
    assert 'rclpy' in result.stdout


def python_files():
    for folder in ('dh_robot_sim', 'test', 'bench', 'launch', 'doc'):
        for root, _, files in os.walk(os.path.join(PACKAGE, folder)):
            for name in files:
                if name.endswith('.py'):
                    yield os.path.relpath(os.path.join(root, name), PACKAGE)
    yield 'setup.py'


def test_no_file_carries_a_licence_header_and_each_opens_with_its_docstring():
    checked = 0
    for path in python_files():
        with open(os.path.join(PACKAGE, path), encoding='utf-8') as stream:
            text = stream.read()
        if path in AMENT_TEMPLATES:
            assert text.startswith('# Copyright'), path  # the ament template's notice stays
            continue
        assert LICENCE_LINE not in text, path
        body = text.split('\n', 1)[1] if text.startswith('#!') else text
        assert body.startswith('"""'), f'{path} does not open with its docstring'
        checked += 1
    assert checked > 30


def test_the_rviz_config_shows_every_marker_topic_with_the_qos_it_is_published_with():
    from dh_robot_sim.ros.qos import LATCHED, OBSTACLES
    with open(os.path.join(PACKAGE, 'config', 'dh_sim.rviz')) as rviz:
        displays = yaml.safe_load(rviz)['Visualization Manager']['Displays']
    shown = {d['Topic']['Value']: d['Topic'] for d in displays
             if d['Class'] == 'rviz_default_plugins/MarkerArray'}
    assert set(shown) == {'robot_markers', 'workspace_markers', 'obstacles'}
    for topic, profile in (('robot_markers', LATCHED), ('workspace_markers', LATCHED),
                           ('obstacles', OBSTACLES)):
        assert shown[topic]['Durability Policy'] == 'Transient Local'
        assert shown[topic]['Reliability Policy'] == 'Reliable'
        # a late display gets as many latched markers as it keeps: all of a publisher's
        assert shown[topic]['Depth'] >= profile.depth

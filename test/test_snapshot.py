"""dh_sim_snapshot: a PNG of the robot without RViz, checked as a picture."""

import os
import subprocess

from ament_index_python.packages import get_package_prefix
from dh_robot_sim import load_preset, PRESETS
from dh_robot_sim.snapshot import render
from matplotlib import image
import numpy as np
import pytest

SNAPSHOT = os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim',
                        'dh_sim_snapshot')


def pixels(path):
    return image.imread(str(path))[:, :, :3]


def greenish(rgb):
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((g > r + 0.15) & (g > b + 0.15)))


def reddish(rgb):
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((r > g + 0.3) & (r > b + 0.3)))


@pytest.mark.parametrize('name', PRESETS)
def test_every_preset_renders_with_base_and_end_effector(tmp_path, name):
    robot = load_preset(name)
    rgb = pixels(render(robot, robot.home, tmp_path / f'{name}.png'))
    assert rgb.shape[0] >= 480 and rgb.shape[1] >= 640
    assert rgb.std() > 0.05  # not blank
    assert greenish(rgb) > 50  # the green cone
    assert reddish(rgb) > 20  # the red end-effector point and its projections


def test_a_moved_robot_gives_a_different_picture(tmp_path):
    robot = load_preset('puma560')
    home = pixels(render(robot, robot.home, tmp_path / 'home.png'))
    moved = pixels(render(robot, np.radians([-60, 30, -10, -20, 90, -180]),
                          tmp_path / 'moved.png'))
    assert np.mean(np.any(np.abs(home - moved) > 0.1, axis=-1)) > 0.001


def test_console_script_and_bad_input(tmp_path):
    output = tmp_path / 'puma.png'
    result = subprocess.run([SNAPSHOT, '--preset', 'puma560', '--deg', '-60', '30', '-10',
                             '-20', '90', '-180', '--output', str(output)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert pixels(output).shape[:2] == (640, 960)
    result = subprocess.run([SNAPSHOT, '--preset', 'puma560', '--deg', '1'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1


def test_out_of_limit_values_are_clamped_as_by_the_node(tmp_path):
    result = subprocess.run([SNAPSHOT, '--preset', 'scara', '--deg', '0', '0', '0.5', '0',
                             '--output', str(tmp_path / 'scara.png')],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert 'joint3 = 0.5 m is outside [0, 0.21] by 0.29 m; clamped' in result.stderr

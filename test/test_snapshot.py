"""dh_sim_snapshot: a PNG of the robot without RViz, checked as a picture."""

import subprocess

from dh_robot_sim import load_preset, PRESETS
from dh_robot_sim.snapshot import render
from matplotlib import image
import numpy as np
import pytest
from ros_harness import installed_program, Probe


def snapshot():
    """Return the path of the installed program; without an install the test is skipped."""
    return installed_program('dh_sim_snapshot')


def pixels(path):
    return image.imread(str(path))[:, :, :3]


def greenish(rgb):
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((g > r + 0.15) & (g > b + 0.15)))


def reddish(rgb):
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((r > g + 0.3) & (r > b + 0.3)))


def bright_red(rgb):
    """Count pixels of the end-effector point's red (0.9, 0.05, 0.05), not its dark shadows."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((r > 0.8) & (g < 0.2) & (b < 0.2)))


def changed(one, other):
    """Return the fraction of pixels that differ visibly between two pictures."""
    return float(np.mean(np.any(np.abs(one - other) > 0.1, axis=-1)))


def scene(rgb):
    """Return the 3-D view alone: the left 70%, without the title and the n/o/a/P readout."""
    return rgb[:, :int(0.7 * rgb.shape[1])]


def scene_and_table(rgb):
    """Return the picture without its title corner (the title says live or the preset)."""
    height, width = rgb.shape[:2]
    return np.concatenate([rgb[:, :int(0.7 * width)].ravel(),
                           rgb[int(0.2 * height):, int(0.7 * width):].ravel()])


@pytest.mark.parametrize('name', PRESETS)
def test_every_preset_renders_with_base_and_end_effector(tmp_path, name):
    robot = load_preset(name)
    rgb = pixels(render(robot, robot.home, tmp_path / f'{name}.png'))
    assert rgb.shape[0] >= 480 and rgb.shape[1] >= 640
    assert rgb.std() > 0.05  # not blank
    assert greenish(rgb) > 50  # the green cone
    assert reddish(rgb) > 20  # the red end-effector point and its projections
    assert bright_red(rgb) > 20  # the end-effector point itself, drawn on top


def test_a_moved_robot_gives_a_different_picture(tmp_path):
    robot = load_preset('puma560')
    home = pixels(render(robot, robot.home, tmp_path / 'home.png'))
    moved = pixels(render(robot, np.radians([-60, 30, -10, -20, 90, -180]),
                          tmp_path / 'moved.png'))
    assert changed(scene(home), scene(moved)) > 0.008  # 1.7% of the view moved; not the text
    again = pixels(render(robot, robot.home, tmp_path / 'again.png'))
    assert changed(home, again) == 0.0


def test_workspace_is_drawn_under_the_robot(tmp_path):
    robot = load_preset('scara')
    plain = pixels(render(robot, robot.home, tmp_path / 'plain.png'))
    cloud = pixels(render(robot, robot.home, tmp_path / 'cloud.png', workspace_samples=5000))
    assert changed(scene(plain), scene(cloud)) > 0.004  # 0.9% of the view: the cloud
    assert bright_red(cloud) > 20 and greenish(cloud) > 50


def test_console_script_and_bad_input(tmp_path):
    output = tmp_path / 'puma.png'
    result = subprocess.run([snapshot(), '--preset', 'puma560', '--deg', '-60', '30', '-10',
                             '-20', '90', '-180', '--output', str(output)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert pixels(output).shape[:2] == (640, 960)
    result = subprocess.run([snapshot(), '--preset', 'puma560', '--deg', '1'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1


def test_out_of_limit_values_are_clamped_as_by_the_node(tmp_path):
    result = subprocess.run([snapshot(), '--preset', 'scara', '--deg', '0', '0', '0.5', '0',
                             '--output', str(tmp_path / 'scara.png')],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert 'joint3 = 0.5 m is outside [0, 0.21] by 0.29 m; clamped' in result.stderr


def run_snapshot(*arguments):
    return subprocess.run([snapshot(), *arguments], capture_output=True, text=True, timeout=120)


@pytest.mark.ros
def test_live_snapshot_draws_what_the_running_node_publishes(simulators, context, tmp_path):
    simulator = simulators('-p', 'preset:=puma560', '-p', 'workspace_samples:=3000')
    robot = load_preset('puma560')
    q = np.radians([-60, 30, -10, -20, 90, -180])
    probe = Probe(context)
    try:
        probe.wait_for_subscriber(timeout=20.0)
        probe.command_and_wait([], q)
        result = run_snapshot('--live', '--output', str(tmp_path / 'live.png'))
        assert result.returncode == 0, result.stderr
        live = pixels(tmp_path / 'live.png')
        result = run_snapshot('--live', '--workspace', '--output', str(tmp_path / 'ws.png'))
        assert result.returncode == 0, result.stderr
        with_workspace = pixels(tmp_path / 'ws.png')
        assert probe.spin_until(lambda: probe.workspaces)
        assert len(probe.workspaces[-1].markers[1].points) == 3000
    finally:
        probe.close()
    code, err = simulator.stop()
    assert code == 0, err
    offline = pixels(render(robot, q, tmp_path / 'offline.png'))
    at_home = pixels(render(robot, robot.home, tmp_path / 'home.png'))
    # Drawn from the messages, the live picture is the offline one of the same robot and q.
    assert changed(scene_and_table(live), scene_and_table(offline)) < 0.002
    assert changed(scene(live), scene(at_home)) > 0.008
    assert bright_red(live) > 20 and greenish(live) > 50
    assert changed(live, with_workspace) > 0.01


def test_live_snapshot_with_no_node_or_with_a_robot_gives_one_line(tmp_path):
    result = run_snapshot('--live', '--namespace', '/nobody_here', '--timeout', '1',
                          '--output', str(tmp_path / 'none.png'))
    assert result.returncode == 1
    assert result.stderr.strip().splitlines() == [
        'dh_sim_snapshot: error: nothing from /nobody_here/robot_markers within 1 s; '
        'is dh_sim_node running in this namespace and domain?']
    result = run_snapshot('--live', '--preset', 'puma560')
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert '--live draws the running robot' in result.stderr


def snapshot_pixels(tmp_path, name, *arguments):
    output = tmp_path / f'{name}.png'
    result = run_snapshot('--preset', 'puma560', '--output', str(output), *arguments)
    assert result.returncode == 0, result.stderr
    return pixels(output)


def test_the_view_options_do_what_the_readme_says(tmp_path):
    default = snapshot_pixels(tmp_path, 'default')
    assert default.shape[:2] == (640, 960)
    assert changed(scene(default), scene(snapshot_pixels(tmp_path, 'az', '--azimuth', '30'))) \
        > 0.01
    assert changed(scene(default), scene(snapshot_pixels(tmp_path, 'el', '--elevation', '60'))) \
        > 0.01
    assert snapshot_pixels(tmp_path, 'big', '--width', '1000', '--height', '700').shape[:2] == \
        (700, 1000)
    for size in (['--width', '639'], ['--height', '479']):
        result = run_snapshot('--preset', 'puma560', '--output', str(tmp_path / 'x.png'), *size)
        assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
        assert '640' in result.stderr or '480' in result.stderr


def test_an_offline_workspace_is_fixed_by_its_seed(tmp_path):
    one = snapshot_pixels(tmp_path, 'one', '--workspace', '--samples', '2000', '--seed', '7')
    same = snapshot_pixels(tmp_path, 'same', '--workspace', '--samples', '2000', '--seed', '7')
    other = snapshot_pixels(tmp_path, 'other', '--workspace', '--samples', '2000', '--seed', '8')
    denser = snapshot_pixels(tmp_path, 'dense', '--workspace', '--samples', '20000', '--seed', '7')
    assert changed(one, same) == 0.0
    assert changed(scene(one), scene(other)) > 0.0
    assert changed(scene(one), scene(denser)) > changed(scene(one), scene(other))


@pytest.mark.ros
def test_live_snapshot_of_a_namespaced_robot(simulators, context, tmp_path):
    simulator = simulators('-r', '__ns:=/arm7', '-p', 'preset:=scara')
    probe = Probe(context, '/arm7')
    try:
        probe.wait_for_subscriber(timeout=20.0)
        for how in (['--namespace', '/arm7'], ['--ros-args', '-r', '__ns:=/arm7']):
            output = tmp_path / f'{len(how)}.png'
            result = run_snapshot('--live', '--output', str(output), *how)
            assert result.returncode == 0, result.stderr
            assert greenish(pixels(output)) > 50
        result = run_snapshot('--live', '--namespace', '/arm8', '--timeout', '1',
                              '--output', str(tmp_path / 'none.png'))
        assert result.returncode == 1 and '/arm8/robot_markers' in result.stderr
    finally:
        probe.close()
    code, err = simulator.stop()
    assert code == 0, err

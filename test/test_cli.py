"""dh_sim_fk, the installed console script."""

import os
import subprocess

from ament_index_python.packages import get_package_prefix
from dh_robot_sim import PRESETS
import pytest

FK = os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim', 'dh_sim_fk')
CONFIG = os.path.join(os.path.dirname(__file__), '..', 'config')


def run(*args):
    return subprocess.run([FK, *args], capture_output=True, text=True, timeout=60)


def test_seed_configuration_prints_n_o_a_p():
    result = run('--preset', 'puma560', '--deg', '-60', '30', '-10', '-20', '90', '-180')
    assert result.returncode == 0, result.stderr
    # Corke's toolbox at this configuration (shoulder height removed): P and a.
    assert 'P = (-0.007276, -0.287497,  0.628602)' in result.stdout
    assert 'a = (-0.145313,  0.935730, -0.321394)' in result.stdout


def test_home_from_a_params_file_in_radians():
    result = run('--params-file', os.path.join(CONFIG, 'puma560.yaml'))
    assert result.returncode == 0, result.stderr
    assert 'P = ( 0.452100, -0.150050,  0.431800)' in result.stdout
    result = run('--params-file', os.path.join(CONFIG, 'puma560.yaml'), '--rad',
                 '0', '0', '0', '0', '0', '0')
    assert 'P = ( 0.452100, -0.150050,  0.431800)' in result.stdout


def test_out_of_limits_values_warn_and_clamp():
    result = run('--preset', 'scara', '--deg', '0', '0', '0.5', '0')
    assert result.returncode == 0
    assert 'joint3 = 0.5 m is outside [0, 0.21]' in result.stderr


def test_urdf_output():
    result = run('--preset', 'stanford', '--urdf')
    assert result.returncode == 0 and result.stdout.startswith('<?xml')
    assert 'type="prismatic"' in result.stdout


@pytest.mark.parametrize('args, words', [
    (['--preset', 'nope'], "unknown preset 'nope'"),
    (['--preset', 'puma560', '--deg', '1', '2'], 'has 6 joints, 2 values given'),
    (['--preset', 'puma560', '--deg', 'x'], "invalid float value: 'x'"),
    (['--params-file', '/nonexistent.yaml'], 'cannot read'),
    (['--deg', 'nan', '0', '0'], 'finite'),
])
def test_bad_input_is_one_line_and_exit_2(args, words):
    result = run(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], result.stderr
    assert 'Traceback' not in result.stderr, result.stderr[-3000:]


def test_list_prints_every_preset_with_joints_types_convention_and_source():
    result = run('--list')
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(PRESETS)
    gen3 = next(line for line in lines if line.startswith('gen3 '))
    assert '7 joints RRRRRRR' in gen3 and 'standard' in gen3 and 'Kinova' in gen3
    panda = next(line for line in lines if line.startswith('panda '))
    assert 'modified' in panda and 'Franka Control Interface' in panda


def test_an_offset_robot_shows_its_offsets_and_takes_the_makers_joint_values():
    result = run('--preset', 'gen3')
    assert result.returncode == 0, result.stderr
    assert 'joint_offset = [0 deg, 180 deg, 180 deg' in result.stdout
    assert 'P = ( 0.000000, -0.024600,  1.187300)' in result.stdout  # Kinova's zero pose


def test_ik_prints_every_solution_with_its_branch():
    # the pose of the seed's configuration, (-60, 30, -10, -20, 90, -180) deg, as its 4x4
    result = run('--preset', 'puma560', '--deg', '-60', '30', '-10', '-20', '90', '-180')
    rows = [line.split() for line in result.stdout.splitlines()[3:7]]
    result = run('--preset', 'puma560', '--ik', *[v for row in rows for v in row])
    assert result.returncode == 0, result.stderr
    assert 'closed form (spherical wrist): 8 solutions, 4 inside the limits' in result.stdout
    seed = [-60, 30, -10, -20, 90, -180]
    # T printed to 6 decimals: the solutions match the seed's degrees to 1e-3
    found = [line for line in result.stdout.splitlines()[3:]
             if max(abs(float(v.strip(' ,')) - w)
                    for v, w in zip(line.split('[')[1].split('deg')[:6], seed)) < 1e-3]
    assert len(found) == 1 and ' rdf ' in found[0] and found[0].endswith('right, down, flip')


def test_ik_of_a_pose_out_of_reach_says_why_and_exits_1():
    result = run('--preset', 'ur5e', '--ik', '2', '0', '0', '0', '0', '0')
    assert result.returncode == 1, result.stderr
    assert 'no solution: out of reach' in result.stdout


@pytest.mark.parametrize('args, words', [
    (['--preset', 'scara', '--ik', '0.3', '0', '0', '0', '0', '0'],
     'scara has no closed-form inverse kinematics'),
    (['--preset', 'puma560', '--ik', '1', '2', '3'], 'takes X Y Z R P Y (6 numbers)'),
    (['--preset', 'puma560', '--ik', 'nan', '0', '0', '0', '0', '0'], 'must be finite'),
    (['--preset', 'puma560', '--ik', *['2'] * 16], 'not a finite 4x4 rigid transform'),
    (['--preset', 'puma560', '--deg', '0', '0', '0', '0', '0', '0', '--ik', *['0'] * 6],
     '--ik takes no joint values'),
])
def test_ik_bad_input_is_one_line_and_exit_2(args, words):
    result = run(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], result.stderr

"""
dh_sim_fk: the end-effector pose of a D-H robot, offline, as the seed's n-o-a-P panel.

    dh_sim_fk --preset puma560 --deg -60 30 -10 -20 90 -180
    dh_sim_fk --params-file config/puma560.yaml --rad 0 0.5 0 0 0 0
    dh_sim_fk --preset stanford --urdf
    dh_sim_fk --list
    dh_sim_fk --preset puma560 --ik 0.4 -0.15 0.3 0 90 0

Bad input gives one error line on stderr and exit code 2; --ik of a pose with no solution
inside the limits prints why and exits with code 1.
"""

import argparse
import math
import sys

import numpy as np

from .commands import interpret_command
from .kinematics import matrix_to_rpy, xyz_rpy_to_transform
from .parameters import robot_from_parameters
from .presets import load_preset, preset_source, PRESETS, read_parameter_file
from .urdf import robot_to_urdf

EXIT_USAGE = 2
EXIT_NO_SOLUTION = 1


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line and exit code 2."""

    def error(self, message):
        """Print ``prog: error: message`` alone and exit with code 2."""
        self.exit(EXIT_USAGE, f'{self.prog}: error: {message}\n')


def add_robot_arguments(parser):
    """Add --preset / --params-file and --deg / --rad (joint values) to ``parser``."""
    source = parser.add_mutually_exclusive_group()
    source.add_argument('--preset',
                        help=f"preset name ({', '.join(PRESETS)}) or preset YAML path "
                             '(default: default)')
    source.add_argument('--params-file', metavar='FILE',
                        help='a ROS params file in the dh_sim_node format')
    values = parser.add_mutually_exclusive_group()
    values.add_argument('--deg', nargs='+', type=float, metavar='Q',
                        help='joint values: degrees for revolute joints, meters for prismatic')
    values.add_argument('--rad', nargs='+', type=float, metavar='Q',
                        help='joint values: radians for revolute joints, meters for prismatic')


def robot_and_configuration(args):
    """
    Return (robot, q, label) from parsed --preset/--params-file and --deg/--rad arguments.

    q is in rad / m; with no joint values it is the home configuration. Raises
    ValueError with a one-line reason for a bad robot or a wrong count of values.
    """
    if args.params_file:
        robot = robot_from_parameters(read_parameter_file(args.params_file))
        label = args.params_file
    else:
        label = args.preset or 'default'
        robot = load_preset(label)
    given = args.deg if args.deg is not None else args.rad
    if given is None:
        return robot, robot.home.copy(), label
    if len(given) != robot.dof:
        raise ValueError(f'{label} has {robot.dof} joints, {len(given)} values given')
    q = np.array(given, dtype=float)
    if not np.all(np.isfinite(q)):
        raise ValueError('joint values must be finite')
    if args.deg is not None:
        q = np.where(robot.is_revolute, np.radians(q), q)
    return robot, q, label


def clamp_with_warnings(robot, q):
    """
    Return (q inside the limits, warning lines), by the node's own joint_commands rules.

    One line per clamped joint, naming it, its value, its limits and the excess.
    """
    outcome = interpret_command(robot, robot.home, [], q)
    lines = []
    for i, excess in outcome.clamped:
        unit = 'rad' if robot.is_revolute[i] else 'm'
        lines.append(f'warning: {robot.joint_names[i]} = {q[i]:.6g} {unit} is outside '
                     f'[{robot.lower[i]:.6g}, {robot.upper[i]:.6g}] by '
                     f'{abs(excess):.6g} {unit}; clamped')
    return outcome.q, lines


def format_pose(robot, q, label):
    """Return the seed's panel as text: q, the 4x4 transform, and its n, o, a, P vectors."""
    transform = np.round(robot.fk(q), 6) + 0.0  # + 0.0 turns -0.000000 into 0.000000
    kinds = ''.join('R' if r else 'P' for r in robot.is_revolute)
    shown = ', '.join(f'{math.degrees(v):.4g} deg' if r else f'{v:.4g} m'
                      for v, r in zip(q, robot.is_revolute))
    rows = '\n'.join('  ' + ' '.join(f'{v:10.6f}' for v in row) for row in transform)
    vectors = '\n'.join(f'{name} = ({transform[0, k]: .6f}, {transform[1, k]: .6f}, '
                        f'{transform[2, k]: .6f})'
                        for k, name in enumerate(('n', 'o', 'a', 'P')))
    offsets = ''
    if np.any(robot.joint_offset != 0.0):
        offsets = 'joint_offset = [' + ', '.join(
            f'{math.degrees(v):.4g} deg' if r else f'{v:.4g} m'
            for v, r in zip(robot.joint_offset, robot.is_revolute))
        offsets += '] (D-H variable = q + offset)\n'
    return (f'{label}: {robot.dof} joints {kinds}, {robot.convention} D-H\n'
            f'q = [{shown}]\n{offsets}'
            f'T (world <- tool):\n{rows}\n{vectors}')


def ik_target(numbers):
    """
    Return the 4x4 target of --ik: X Y Z (m) and roll, pitch, yaw (deg), or 16 numbers.

    The 16 are the rows of the 4x4 world <- tool transform, as dh_sim_fk prints T: typed
    to a few decimals, its rotation is taken as the nearest rotation matrix when it lies
    within 1e-3 of one. ValueError with a one-line reason for another count or a number
    that is not finite.
    """
    if len(numbers) not in (6, 16):
        raise ValueError(f'--ik takes X Y Z R P Y (6 numbers) or a 4x4 transform (16), '
                         f'got {len(numbers)}')
    if not all(math.isfinite(v) for v in numbers):
        raise ValueError('--ik: the target must be finite (NaN or inf given)')
    if len(numbers) == 16:
        target = np.array(numbers, dtype=float).reshape(4, 4)
        u, _, vt = np.linalg.svd(target[:3, :3])
        nearest = u @ vt
        if np.linalg.det(nearest) > 0.0 and np.abs(nearest - target[:3, :3]).max() < 1e-3:
            target[:3, :3] = nearest
        return target
    return xyz_rpy_to_transform(numbers[:3], np.radians(numbers[3:]))


def format_solutions(robot, target, found, label):
    """Return every solution of ``found`` (ik_all's Solutions) as text, one line each."""
    kinds = ''.join('R' if r else 'P' for r in robot.is_revolute)
    rpy = np.degrees(matrix_to_rpy(target[:3, :3]))
    lines = [f'{label}: {robot.dof} joints {kinds}, {robot.convention} D-H',
             'target: P = ({:.6f}, {:.6f}, {:.6f}) m, rpy = ({:.4f}, {:.4f}, {:.4f}) deg'
             .format(*target[:3, 3], *rpy),
             f'closed form ({found.family}): {found.found} solutions, {len(found)} inside '
             'the limits, whole turns counted']
    for k, (q, branch) in enumerate(found, start=1):
        shown = ', '.join(f'{math.degrees(v):9.4f} deg' if r else f'{v:9.6f} m'
                          for v, r in zip(q, robot.is_revolute))
        lines.append(f'{k:3d}  {branch.config:<3}  q = [{shown}]  {branch}')
    if found.reason:
        lines.append(f'no solution: {found.reason}')
    return '\n'.join(lines)


def inverse(robot, numbers, label):
    """Print every closed-form solution of the --ik target; return the exit code."""
    try:
        target = ik_target(numbers)
        found = robot.ik_all(target)
    except ValueError as error:
        print(f'dh_sim_fk: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    if found is None:
        print(f'dh_sim_fk: error: {label} has no closed-form inverse kinematics (six joints '
              'with a spherical wrist or three parallel axes)', file=sys.stderr)
        return EXIT_USAGE
    print(format_solutions(robot, target, found, label))
    return 0 if len(found) else EXIT_NO_SOLUTION


def preset_list():
    """Return one line per preset: name, joint count, joint types, convention and source."""
    lines = []
    for name in PRESETS:
        robot = load_preset(name)
        kinds = ''.join('R' if r else 'P' for r in robot.is_revolute)
        lines.append(f'{name:<17} {robot.dof} joints {kinds:<7} {robot.convention:<8} '
                     f'{preset_source(name)}')
    return '\n'.join(lines)


def main(argv=None):
    """Run dh_sim_fk; return the exit code (0; 2 for bad input; 1 for --ik without a solution)."""
    parser = OneLineParser(prog='dh_sim_fk', description=__doc__.split('\n')[1])
    add_robot_arguments(parser)
    parser.add_argument('--urdf', action='store_true',
                        help="print the robot's URDF instead of the pose")
    parser.add_argument('--list', action='store_true',
                        help='list every preset: joints, types, convention and source')
    parser.add_argument('--ik', nargs='+', type=float, metavar='V',
                        help='every closed-form IK solution of a pose: X Y Z (m) R P Y (deg), '
                             'or the 16 numbers of a 4x4 transform, row by row')
    args = parser.parse_args(argv)
    if args.ik is not None and (args.deg is not None or args.rad is not None or args.urdf):
        parser.error('--ik takes no joint values and no --urdf')
    if args.list:
        print(preset_list())
        return 0
    try:
        robot, q, label = robot_and_configuration(args)
    except (ValueError, OSError) as error:
        print(f'dh_sim_fk: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    if args.urdf:
        sys.stdout.write(robot_to_urdf(robot))
        return 0
    if args.ik is not None:
        return inverse(robot, args.ik, label)
    q, warnings = clamp_with_warnings(robot, q)
    for line in warnings:
        print(line, file=sys.stderr)
    print(format_pose(robot, q, label))
    return 0


if __name__ == '__main__':
    sys.exit(main())

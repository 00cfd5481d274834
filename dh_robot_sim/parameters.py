"""
The node's parameters: one declarative table, and the parameter set that describes a robot.

``PARAMETERS`` lists every dh_sim_node parameter once (name, type, default, description,
read-only, and the check of a value), and the node declares and validates them from it
in one loop. A *parameter set* is a mapping of the table parameters (joint_types,
joint_names, theta, d, a, alpha, joint_min, joint_max, joint_offset, convention, base_xyz,
base_rpy, tool_xyz, tool_rpy), optionally with ``angle_unit: degree`` (theta, alpha,
the revolute limits and offsets, and the rpy triples then in degrees);
``robot_from_parameters`` turns it into a Robot and ``robot_to_parameters`` back. Units
are REP 103: rad and m. Never imports rclpy.
"""

from dataclasses import dataclass
import math
import re
from typing import Any, Callable, Optional

import numpy as np

from .collision import SMALLEST_OBSTACLE
from .kinematics import CONVENTIONS, matrix_to_rpy, xyz_rpy_to_transform
from .motion import velocity_limits
from .robot import (JOINT_TYPES, MAX_JOINTS, REVOLUTE, Robot, SMALLEST_NORMAL, STANDARD,
                    TABLE_FIELDS)
from .urdf import frame_problem
from .workspace import DEFAULT_SAMPLES

MAX_WORKSPACE_SAMPLES = 200000

TABLE_PARAMETERS = ('joint_names', 'joint_types') + TABLE_FIELDS
POSE_PARAMETERS = ('base_xyz', 'base_rpy', 'tool_xyz', 'tool_rpy')
ROBOT_PARAMETERS = TABLE_PARAMETERS + ('convention',) + POSE_PARAMETERS
NUMBER_LISTS = TABLE_FIELDS + POSE_PARAMETERS
# The files in config/robots: the seed's examples and textbook arms, then real arms by maker.
PRESET_GROUPS = (
    ('the seed and textbooks', ('default', 'puma560', 'example1', 'example2', 'example3',
                                'stanford', 'scara', 'cylindrical', 'planar_3r',
                                'puma560_modified')),
    ('Universal Robots', ('ur3e', 'ur5e', 'ur10e', 'ur16e', 'ur3', 'ur5', 'ur10')),
    ('Franka', ('panda', 'fr3')),
    ('KUKA', ('iiwa14',)),
    ('Kinova', ('gen3',)),
)
PRESET_NAMES = tuple(name for _, names in PRESET_GROUPS for name in names)
SAVE_NAME = re.compile(r'[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}')
CONTROLLER_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]{0,63}(/[A-Za-z][A-Za-z0-9_]{0,63}){0,3}')
ANGLE_UNITS = {'radian': 1.0, 'rad': 1.0, 'degree': math.pi / 180.0, 'deg': math.pi / 180.0}


# ---------------------------------------------------------------------- value checks
def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


MAX_TEXT = 4096  # characters of a path or a preset name


def string_list(name, value):
    """Return why ``value`` is not a list of at most MAX_JOINTS strings of 64, or None."""
    if isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
        if len(value) > MAX_JOINTS:
            return f'{name} must be a list of strings: {len(value)}, more than {MAX_JOINTS}'
        if any(len(v) > 64 for v in value):
            return f'{name} must be a list of strings of at most 64 characters'
        return None
    return f'{name} must be a list of strings'


def number_list(name, value):
    """Return why ``value`` is not a list of at most MAX_JOINTS numbers, or None."""
    if hasattr(value, '__len__') and not isinstance(value, str) and all(
            _is_number(v) for v in value):
        if len(value) > MAX_JOINTS:
            return f'{name} must be a list of numbers: {len(value)}, more than {MAX_JOINTS}'
        if any(v != 0 and abs(v) < SMALLEST_NORMAL for v in value):
            return (f'{name} must be a list of numbers: a subnormal number (below '
                    f'{SMALLEST_NORMAL:.3g} in magnitude) cannot be saved; write 0')
        return None
    return f'{name} must be a list of numbers'


def joint_type_list(name, value):
    """Return why ``value`` is not a list of 'revolute' and 'prismatic', or None."""
    problem = string_list(name, value)
    if problem is None:
        wrong = [v for v in value if v not in JOINT_TYPES]
        if wrong:
            return (f"{name} must be a list of 'revolute' or 'prismatic' (lower case), not "
                    f'{wrong[0][:64]!r}')
    return problem


def one_of(words, also=()):
    """
    Return a check of a parameter that is one of ``words`` (strings), or a value in ``also``.

    The check returns why a value is not, naming the words, or None.
    """
    named = ', '.join(f"'{word}'" for word in words[:-1]) + f" or '{words[-1]}'"

    def check(name, value):
        if any(value is allowed for allowed in also) or (
                isinstance(value, str) and value in words):
            return None
        shown = repr(value[:64]) if isinstance(value, str) else type(value).__name__
        return f'{name} must be {named} (lower case), not {shown}'
    return check


def triple(name, value):
    """Return why ``value`` is not empty (zeros) or three numbers, or None."""
    problem = number_list(name, value)
    if problem is None and len(value) not in (0, 3):
        return f'{name} must be three numbers (or empty for zeros), not {len(value)}'
    return problem


def rate_between(low, high):
    """Return a check that a value is a rate (Hz) in [low, high]."""
    def rate(name, value):
        if _is_number(value) and math.isfinite(value) and low <= value <= high:
            return None
        return f'{name} must be a positive number of Hz, from {low:g} to {high:g}'
    return rate


def count_between(low, high):
    """Return a check that a value is an integer in [low, high]."""
    def count(name, value):
        if isinstance(value, int) and not isinstance(value, bool) and low <= value <= high:
            return None
        return f'{name} must be an integer of at least {low}, at most {high:,}'
    return count


def text(name, value):
    """Return why ``value`` is not a string of at most MAX_TEXT characters, or None."""
    if not isinstance(value, str):
        return f'{name} must be a string'
    if len(value) > MAX_TEXT:
        return f'{name} must be a string of at most {MAX_TEXT} characters, not {len(value)}'
    return None


def frame(name, value):
    """Return why ``value`` is not a valid TF frame name, or None."""
    return text(name, value) or frame_problem(name, value)


def frame_prefix(name, value):
    """Return why ``value`` cannot begin a TF frame name (empty, or ``arm1/``), or None."""
    problem = text(name, value)
    if problem is None and value:
        problem = frame_problem(name, value + 'link0') and (
            f'{name} {value[:70]!r} cannot begin a frame name (letters, digits and _, '
            'not starting with a digit, parts joined by /, as in arm1/)')
    return problem


def controller_name(name, value):
    """Return why ``value`` is not empty or a relative ROS name, or None."""
    problem = text(name, value)
    if problem is None and value and not CONTROLLER_NAME.fullmatch(value):
        problem = (f'{name} {value[:70]!r} is not a relative ROS name (letters, digits and _, '
                   'not starting with a digit, up to four parts joined by /)')
    return problem


COLLISION_CHECKS = ('off', 'warn', 'stop')
MAX_LINK_RADIUS = 1.0  # m
# m: a protective stop checks a move at steps of the radius, so a thinner link would make
# a sweep of millions of steps; the thinnest obstacle the cell holds is as thin
SMALLEST_LINK_RADIUS = SMALLEST_OBSTACLE


def collision_mode(value):
    """Return the collision_check mode of a value that passed its check: false is 'off'."""
    return 'off' if value is False else value


def link_radius(name, value):
    """Return why ``value`` is not 0 (from the robot's size) or a radius up to 1 m, or None."""
    if not (_is_number(value) and math.isfinite(value) and 0.0 <= value <= MAX_LINK_RADIUS):
        return (f"{name} must be a number of m from 0 (from the robot's size) to "
                f'{MAX_LINK_RADIUS:g}, got {value!r}')
    if 0.0 < value < SMALLEST_LINK_RADIUS:
        return (f"{name} must be 0 (from the robot's size) or at least "
                f'{SMALLEST_LINK_RADIUS:g} m, got {value!r}')
    return None


def file_name(name, value):
    """Return why ``value`` is not empty or a plain file name (no path), or None."""
    problem = text(name, value)
    if problem is None and value and not SAVE_NAME.fullmatch(value):
        return (f'{name} {value[:70]!r} must name a file, not a path: letters, digits, '
                '_ . and -, not starting with a dot, at most 64')
    return problem


def flag(name, value):
    """Return why ``value`` is not a bool, or None."""
    return None if isinstance(value, bool) else f'{name} must be true or false'


def speed(name, value):
    """Return why ``value`` is not a speed limit, one or a list (any length), or None."""
    try:
        velocity_limits(value, None)
    except ValueError as error:
        return str(error)
    return None


@dataclass(frozen=True, slots=True)
class ParameterSpec:
    """
    One node parameter, declared and checked from this entry.

    type: the ROS type as the README shows it; default: the declared value; shown_default:
    the default as the README shows it; check(name, value): why a value is refused, or None;
    dynamic_typing: accept integers where doubles are meant (``-p a:=[1, 0]``).
    """

    name: str
    type: str  # noqa: A003 - the word of the README's table
    default: Any
    description: str
    check: Callable[[str, Any], Optional[str]]
    shown_default: str
    read_only: bool = False
    dynamic_typing: bool = False

    def problem(self, value):
        """Return why ``value`` cannot be this parameter, or None when it can."""
        return self.check(self.name, value)


def _table_column(name, description):
    return ParameterSpec(name, 'double[]', [], description, number_list, 'from preset',
                         dynamic_typing=True)


def _triple(name, description):
    return ParameterSpec(name, 'double[3]', [0.0, 0.0, 0.0], description, triple,
                         'zeros', dynamic_typing=True)


def _robot_specs():
    """Return the parameters of the robot itself: the preset, the D-H table, base and tool."""
    return (
        ParameterSpec('preset', 'string', 'default',
                      'preset name or preset/params YAML path; fills the table parameters at '
                      'start-up (unless joint_types is given; a table parameter given beside it '
                      'keeps its value, base_xyz say) and whenever it is set. Presets: '
                      + ', '.join(PRESET_NAMES), text, '`default`'),
        ParameterSpec('joint_names', 'string[]', [], 'joint names, one per D-H row',
                      string_list, 'joint1..jointN', dynamic_typing=True),
        ParameterSpec('joint_types', 'string[]', [],
                      "per D-H row: 'revolute' (variable theta) or 'prismatic' (variable d)",
                      joint_type_list, 'from preset', dynamic_typing=True),
        _table_column('theta', 'D-H theta per row (rad); at home for revolute joints, whose '
                      'home value is theta - joint_offset'),
        _table_column('d', 'D-H d per row (m); at home for prismatic joints, whose home value '
                      'is d - joint_offset'),
        _table_column('a', 'D-H a per row (m)'),
        _table_column('alpha', 'D-H alpha per row (rad)'),
        _table_column('joint_min', 'lower limit of each joint value (rad or m)'),
        _table_column('joint_max', 'upper limit of each joint value (rad or m)'),
        ParameterSpec('joint_offset', 'double[]', [],
                      'per row, the D-H variable minus the joint value: theta = q + offset '
                      '(revolute, rad), d = q + offset (prismatic, m); empty = zeros',
                      number_list, 'zeros', dynamic_typing=True),
        ParameterSpec('convention', 'string', 'standard',
                      "'standard' (Rz Tz Tx Rx) or 'modified' (Craig: Rx Tx Rz Tz)",
                      one_of(CONVENTIONS), '`standard`'),
        _triple('base_xyz', 'position of D-H frame 0 in frame_id (m)'),
        _triple('base_rpy', 'orientation of D-H frame 0 in frame_id, roll pitch yaw (rad)'),
        _triple('tool_xyz', 'tool position in the last D-H frame (m)'),
        _triple('tool_rpy', 'tool orientation in the last D-H frame, roll pitch yaw (rad)'),
    )


def _publishing_specs():
    """Return the parameters of what the node publishes: frames, rates, markers, workspace."""
    return (
        ParameterSpec('frame_id', 'string', 'world', 'frame of the published pose and markers: '
                      "a TF frame name, not one of the robot's own links", frame, '`world`',
                      read_only=True),
        ParameterSpec('frame_prefix', 'string', '',
                      "put before the name of each of the robot's links on /tf and /tf_static, "
                      "as robot_state_publisher's frame_prefix (`arm1/`); frame_id stays as it "
                      'is', frame_prefix,
                      "`''`", read_only=True),
        ParameterSpec('publish_tf', 'bool', True,
                      'publish /tf and /tf_static from the URDF (false: run '
                      'robot_state_publisher on robot_description instead)', flag, 'true',
                      read_only=True),
        ParameterSpec('publish_rate', 'double', 10.0,
                      'periodic republish of joint_states and the pose at rest (Hz, 0.1 to 1000); '
                      'while commands publish faster, it waits', rate_between(0.1, 1000.0), '10',
                      read_only=True, dynamic_typing=True),
        ParameterSpec('marker_rate', 'double', 30.0,
                      'upper bound on robot_markers publishing (Hz, 0.1 to 100)',
                      rate_between(0.1, 100.0), '30', read_only=True, dynamic_typing=True),
        ParameterSpec('show_frames', 'bool', False,
                      'draw x/y/z axes of every D-H frame in robot_markers (taken on ~/set)',
                      flag, 'false'),
        ParameterSpec('show_readout', 'bool', True,
                      'draw the n, o, a, P readout in robot_markers (taken on ~/set)',
                      flag, 'true'),
        ParameterSpec('workspace_samples', 'integer', DEFAULT_SAMPLES,
                      f'configurations sampled by ~/workspace (1 to {MAX_WORKSPACE_SAMPLES:,})',
                      count_between(1, MAX_WORKSPACE_SAMPLES), str(DEFAULT_SAMPLES),
                      dynamic_typing=True),
    )


def _motion_specs():
    """Return the parameters of motion: speed limits and the trajectory controller."""
    return (
        ParameterSpec('max_joint_velocity', 'double or double[]', 0.0,
                      'joint speed limits (rad/s or m/s, 1e-6 to 1e6): one for all or one per '
                      'joint; 0 = instantaneous', speed, '0', dynamic_typing=True),
        ParameterSpec('controller_name', 'string', 'joint_trajectory_controller',
                      'serve <controller_name>/follow_joint_trajectory (FollowJointTrajectory), '
                      '<controller_name>/controller_state and <controller_name>/query_state, '
                      'and take trajectories on '
                      '<controller_name>/joint_trajectory, as joint_trajectory_controller, '
                      'whose parameters are on its own node; empty: none of them',
                      controller_name, '`joint_trajectory_controller`',
                      read_only=True),
        ParameterSpec('inactive_controllers', 'string[]', [],
                      'controllers of a ros2_controllers.yaml (--params-file) to load and '
                      'configure but leave inactive, as `spawner --inactive` does',
                      string_list, '[]', read_only=True, dynamic_typing=True),
    )


def _collision_specs():
    """Return the parameters of the collision check and the link capsules."""
    return (
        ParameterSpec('collision_check', 'string or false', 'warn',
                      'what a collision of the links (with each other, the floor or '
                      "obstacles) does: 'off' (not checked), 'warn' (a warning, the bodies red "
                      "in robot_markers) or 'stop' (a protective stop before it); YAML reads "
                      'off as false, which is off too', one_of(COLLISION_CHECKS, also=(False,)),
                      '`warn`', dynamic_typing=True),
        ParameterSpec('collision_floor', 'bool', False,
                      'the plane z = 0 of frame_id is solid (the bodies of frame 0 excepted)',
                      flag, 'false'),
        ParameterSpec('link_radius', 'double', 0.0,
                      'radius of the link capsules (m, 0.0001 to 1): drawn, in the URDF and '
                      "checked; 0 = 1.25% of the robot's size (taken on ~/set)", link_radius,
                      '0', dynamic_typing=True),
        ParameterSpec('workspace_collision_free', 'bool', False,
                      '~/workspace leaves out the samples in which the robot collides with '
                      'itself', flag, 'false'),
    )


def _simulation_and_saving_specs():
    """Return the simulation rate and where ~/save writes."""
    return (
        ParameterSpec('sim_rate', 'double', 100.0,
                      'rate of the motion toward targets and along trajectories (Hz, 1 to 1000)',
                      rate_between(1.0, 1000.0), '100', read_only=True, dynamic_typing=True),
        ParameterSpec('save_path', 'string', '',
                      'file ~/save writes (default ~/.ros/dh_robot_sim/<robot_name>.yaml)',
                      text, '`~/.ros/dh_robot_sim/<robot_name>.yaml`'),
        ParameterSpec('robot_name', 'string', '',
                      'name of the saved robot: a file name, not a path (default: the '
                      "preset's name)", file_name, "the preset's name"),
    )


def parameter_table():
    """Return every dh_sim_node parameter as a ParameterSpec, in the README's order."""
    return (_robot_specs() + _publishing_specs() + _motion_specs() + _collision_specs()
            + _simulation_and_saving_specs())


PARAMETERS = parameter_table()
PARAMETER_SPECS = {spec.name: spec for spec in PARAMETERS}


def parameter_problem(name, value):
    """Return why ``value`` cannot be parameter ``name``, or None (also for unknown names)."""
    spec = PARAMETER_SPECS.get(name)
    return None if spec is None else spec.problem(value)


def parameters_markdown(specs=PARAMETERS):
    """Return the README's parameter table (Markdown) made from ``specs``."""
    rows = ['| name | type | default | meaning |', '| --- | --- | --- | --- |']
    for spec in specs:
        meaning = spec.description + (' (read-only)' if spec.read_only else '')
        rows.append(f'| `{spec.name}` | {spec.type} | {spec.shown_default} | {meaning} |')
    return '\n'.join(rows) + '\n'


# ---------------------------------------------------------------------- parameter set
def _xyz_or_rpy(params, field, scale):
    """Return params[field] (default zeros) as three floats times ``scale``, or raise."""
    value = params.get(field)
    if value is None or (hasattr(value, '__len__') and len(value) == 0):
        return np.zeros(3)
    if isinstance(value, (str, bytes)) or np.ndim(value) != 1 or len(value) != 3:
        raise ValueError(f'{field}: expected three numbers, got {value!r}')
    try:
        triple = np.array([float(v) for v in value])
    except (TypeError, ValueError):
        raise ValueError(f'{field}: expected three numbers, got {value!r}')
    if not np.all(np.isfinite(triple)):
        raise ValueError(f'{field}: contains NaN or inf')
    return triple * scale


def _scaled(values, mask, scale):
    """Return ``values`` with the entries where ``mask`` is True multiplied by ``scale``."""
    if values is None:
        return None
    out = []
    for value, apply in zip(values, list(mask) + [False] * max(0, len(values) - len(mask))):
        out.append(value * scale if apply and _is_number(value) else value)
    return out


def robot_from_parameters(params):
    """
    Return the Robot described by a parameter set (see the module docstring).

    Integers are accepted where floats are meant. Raises ValueError naming the field
    (and the joint) for anything that does not describe a robot.
    """
    unit = params.get('angle_unit', 'radian')
    if not isinstance(unit, str) or unit not in ANGLE_UNITS:
        raise ValueError(f"angle_unit: {unit!r} is unknown, expected 'radian' or 'degree'")
    scale = ANGLE_UNITS[unit]
    joint_types = params.get('joint_types')
    if not isinstance(joint_types, (list, tuple)):
        raise ValueError('joint_types: missing or not a list; give one entry per joint, '
                         "'revolute' or 'prismatic'")
    joint_types = list(joint_types)
    table = {}
    for field in TABLE_FIELDS:
        value = params.get(field)
        table[field] = list(value) if isinstance(value, (list, tuple)) else value
    if scale != 1.0:
        revolute = [t == REVOLUTE for t in joint_types]
        for field in ('theta', 'alpha'):
            table[field] = _scaled(table[field], [True] * len(joint_types), scale)
        for field in ('joint_min', 'joint_max', 'joint_offset'):
            table[field] = _scaled(table[field], revolute, scale)
    base = xyz_rpy_to_transform(_xyz_or_rpy(params, 'base_xyz', 1.0),
                                _xyz_or_rpy(params, 'base_rpy', scale))
    tool = xyz_rpy_to_transform(_xyz_or_rpy(params, 'tool_xyz', 1.0),
                                _xyz_or_rpy(params, 'tool_rpy', scale))
    names = params.get('joint_names')
    if isinstance(names, (list, tuple)) and len(names) == 0:
        names = None
    convention = params.get('convention')
    if convention is None or (isinstance(convention, str) and not convention):
        convention = STANDARD
    return Robot(joint_types=joint_types, joint_names=names, convention=convention,
                 base=base, tool=tool, **table)


def robot_to_parameters(robot):
    """
    Return the parameter set (radians, meters, all floats) that rebuilds ``robot``.

    base_rpy / tool_rpy are recovered from the rotation, so a round trip is exact up to
    floating-point rounding of the rpy angles; a recovered angle too small for a params
    file (subnormal) is written as 0.
    """
    def floats(array):
        return [float(v) for v in array]

    def angles(rotation):
        return [0.0 if abs(v) < SMALLEST_NORMAL else float(v) for v in matrix_to_rpy(rotation)]

    return {
        'joint_names': list(robot.joint_names),
        'joint_types': list(robot.joint_types),
        'theta': floats(robot.theta),
        'd': floats(robot.d),
        'a': floats(robot.a),
        'alpha': floats(robot.alpha),
        'joint_min': floats(robot.lower),
        'joint_max': floats(robot.upper),
        'joint_offset': floats(robot.joint_offset),
        'convention': robot.convention,
        'base_xyz': floats(robot.base[:3, 3]),
        'base_rpy': angles(robot.base[:3, :3]),
        'tool_xyz': floats(robot.tool[:3, 3]),
        'tool_rpy': angles(robot.tool[:3, :3]),
    }


def to_radians(params):
    """Return a copy of a parameter set with angles in radians and no angle_unit key."""
    robot = robot_from_parameters(params)
    out = dict(params)
    out.pop('angle_unit', None)
    out.update(robot_to_parameters(robot))
    return out


def as_floats(value):
    """Return a number-list parameter value (ints or floats) as a list of floats."""
    return [float(v) for v in value]


def saved_parameters(robot_or_parameters):
    """Return the robot parameters to write: a Robot's, or a set's numbers as floats."""
    if isinstance(robot_or_parameters, Robot):
        return robot_to_parameters(robot_or_parameters)
    robot = robot_from_parameters(robot_or_parameters)  # ValueError unless it is a robot
    words = ('joint_names', 'joint_types', 'convention')
    saved = {name: (robot_or_parameters[name] if name in words
                    else as_floats(robot_or_parameters[name]))
             for name in ROBOT_PARAMETERS if name in robot_or_parameters}
    # written out whole: rcl cannot type an empty list, and a reader sees the offsets
    saved['joint_offset'] = as_floats(robot.joint_offset)
    return {name: saved[name] for name in ROBOT_PARAMETERS if name in saved}


__all__ = ['as_floats', 'parameter_problem', 'PARAMETER_SPECS', 'parameter_table', 'PARAMETERS',
           'parameters_markdown', 'ParameterSpec', 'POSE_PARAMETERS', 'ROBOT_PARAMETERS',
           'robot_from_parameters', 'robot_to_parameters', 'saved_parameters',
           'TABLE_PARAMETERS', 'to_radians']

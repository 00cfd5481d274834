# Copyright 2026 dh_robot_sim contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Presets and parameter sets: the D-H table as a dict of the node's parameters.

A parameter set is a mapping with the node's table parameters (joint_types,
joint_names, theta, d, a, alpha, joint_min, joint_max, convention, base_xyz, base_rpy,
tool_xyz, tool_rpy). A preset file is such a mapping in YAML, optionally with
``angle_unit: degree`` (theta, alpha, revolute limits and the rpy triples then in
degrees), or a ROS params file (``<node>: {ros__parameters: {...}}``).
"""

import math
import os
import tempfile

import numpy as np
import yaml

from .kinematics import matrix_to_rpy, xyz_rpy_to_transform
from .robot import REVOLUTE, Robot, STANDARD

PRESETS = ('default', 'puma560', 'example1', 'example2', 'example3', 'stanford', 'scara',
           'cylindrical', 'planar_3r', 'puma560_modified')

TABLE_PARAMETERS = ('joint_names', 'joint_types', 'theta', 'd', 'a', 'alpha',
                    'joint_min', 'joint_max')
POSE_PARAMETERS = ('base_xyz', 'base_rpy', 'tool_xyz', 'tool_rpy')
ROBOT_PARAMETERS = TABLE_PARAMETERS + ('convention',) + POSE_PARAMETERS
_ANGLE_UNITS = {'radian': 1.0, 'rad': 1.0, 'degree': math.pi / 180.0, 'deg': math.pi / 180.0}
_PACKAGE = 'dh_robot_sim'


def preset_directory():
    """
    Return the folder holding the preset YAML files, config/robots.

    Looked up in the package's share folder (ament index, then the colcon install
    layout next to this module), then in the source tree.
    """
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(os.path.join(get_package_share_directory(_PACKAGE), 'config', 'robots'))
    except (ImportError, LookupError, OSError):  # no ament index, or the package not in it
        pass
    here = os.path.dirname(os.path.abspath(__file__))
    # <prefix>/lib/python3.X/site-packages/dh_robot_sim -> <prefix>/share/dh_robot_sim
    candidates.append(os.path.join(here, '..', '..', '..', '..', 'share', _PACKAGE,
                                   'config', 'robots'))
    candidates.append(os.path.join(here, '..', 'config', 'robots'))
    for candidate in candidates:
        if os.path.isdir(candidate):
            return os.path.normpath(candidate)
    raise FileNotFoundError('preset folder config/robots not found in the install or source tree')


def read_parameter_file(path):
    """
    Return the parameter mapping stored in YAML file ``path``.

    Accepts a plain mapping or a ROS params file; from a params file the first node's
    ros__parameters are taken. Raises ValueError for a file that holds neither.
    """
    try:
        with open(path, encoding='utf-8') as stream:
            content = yaml.safe_load(stream)
    except OSError as error:
        raise ValueError(f'{path}: cannot read: {error.strerror}')
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML: {error}'.splitlines()[0])
    if not isinstance(content, dict):
        raise ValueError(f'{path}: expected a mapping of D-H parameters')
    for value in content.values():
        if isinstance(value, dict) and isinstance(value.get('ros__parameters'), dict):
            return dict(value['ros__parameters'])
    return content


def _triple(params, field, scale):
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


def robot_from_parameters(params):
    """
    Return the Robot described by a parameter mapping (see the module docstring).

    Integers are accepted where floats are meant. Raises ValueError naming the field
    (and the joint) for anything that does not describe a robot.
    """
    unit = params.get('angle_unit', 'radian')
    if not isinstance(unit, str) or unit not in _ANGLE_UNITS:
        raise ValueError(f"angle_unit: {unit!r} is unknown, expected 'radian' or 'degree'")
    scale = _ANGLE_UNITS[unit]
    joint_types = params.get('joint_types')
    if not isinstance(joint_types, (list, tuple)):
        raise ValueError('joint_types: missing or not a list; give one entry per joint, '
                         "'revolute' or 'prismatic'")
    joint_types = list(joint_types)
    table = {}
    for field in ('theta', 'd', 'a', 'alpha', 'joint_min', 'joint_max'):
        value = params.get(field)
        table[field] = list(value) if isinstance(value, (list, tuple)) else value
    if scale != 1.0:
        revolute = [t == REVOLUTE for t in joint_types]
        for field in ('theta', 'alpha'):
            table[field] = _scaled(table[field], [True] * len(joint_types), scale)
        for field in ('joint_min', 'joint_max'):
            table[field] = _scaled(table[field], revolute, scale)
    base = xyz_rpy_to_transform(_triple(params, 'base_xyz', 1.0),
                                _triple(params, 'base_rpy', scale))
    tool = xyz_rpy_to_transform(_triple(params, 'tool_xyz', 1.0),
                                _triple(params, 'tool_rpy', scale))
    names = params.get('joint_names')
    if isinstance(names, (list, tuple)) and len(names) == 0:
        names = None
    convention = params.get('convention')
    if convention is None or (isinstance(convention, str) and not convention):
        convention = STANDARD
    return Robot(joint_types=joint_types, joint_names=names, convention=convention,
                 base=base, tool=tool, **table)


def _scaled(values, mask, scale):
    """Return ``values`` with the entries where ``mask`` is True multiplied by ``scale``."""
    if values is None:
        return None
    out = []
    for value, apply in zip(values, list(mask) + [False] * max(0, len(values) - len(mask))):
        out.append(value * scale if apply and isinstance(value, (int, float))
                   and not isinstance(value, bool) else value)
    return out


def robot_to_parameters(robot):
    """
    Return the node parameters (radians, meters, all floats) that rebuild ``robot`` exactly.

    base_rpy / tool_rpy are recovered from the rotation, so a round trip is exact up to
    floating-point rounding of the rpy angles.
    """
    def floats(array):
        return [float(v) for v in array]

    return {
        'joint_names': list(robot.joint_names),
        'joint_types': list(robot.joint_types),
        'theta': floats(robot.theta),
        'd': floats(robot.d),
        'a': floats(robot.a),
        'alpha': floats(robot.alpha),
        'joint_min': floats(robot.lower),
        'joint_max': floats(robot.upper),
        'convention': robot.convention,
        'base_xyz': floats(robot.base[:3, 3]),
        'base_rpy': floats(matrix_to_rpy(robot.base[:3, :3])),
        'tool_xyz': floats(robot.tool[:3, 3]),
        'tool_rpy': floats(matrix_to_rpy(robot.tool[:3, :3])),
    }


def _saved_parameters(robot_or_parameters):
    """Return the robot parameters to write: a Robot's, or a mapping's, numbers as floats."""
    if isinstance(robot_or_parameters, Robot):
        return robot_to_parameters(robot_or_parameters)
    robot_from_parameters(robot_or_parameters)  # ValueError unless it describes a robot
    words = ('joint_names', 'joint_types', 'convention')
    return {name: (robot_or_parameters[name] if name in words
                   else [float(v) for v in robot_or_parameters[name]])
            for name in ROBOT_PARAMETERS if name in robot_or_parameters}


def parameters_yaml(robot_or_parameters, node_name='dh_sim_node', header=''):
    """
    Return a ROS params file (YAML text) that ``--params-file`` loads back to the robot.

    ``robot_or_parameters``: a Robot, or the parameter mapping it was built from (which
    round-trips exactly, where a Robot's base_rpy / tool_rpy are recovered from matrices).
    Every number is written as a float, since rcl's parser rejects lists mixing 0 and 0.5.
    """
    document = {node_name: {'ros__parameters': _saved_parameters(robot_or_parameters)}}
    text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=99)
    return header + text


def write_parameters_file(robot_or_parameters, path, node_name='dh_sim_node', header=''):
    """
    Write a robot as a params file at ``path`` atomically; return the absolute path.

    ``robot_or_parameters`` as for parameters_yaml.
    The text goes to a temporary file in the same folder, which is then renamed over
    ``path``, so a reader never sees a half-written file.
    """
    path = os.path.abspath(os.path.expanduser(path))
    folder = os.path.dirname(path)
    os.makedirs(folder, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix='.dh_robot_sim-', suffix='.yaml', dir=folder)
    try:
        with os.fdopen(descriptor, 'w', encoding='utf-8') as stream:
            stream.write(parameters_yaml(robot_or_parameters, node_name, header))
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def preset_parameters(name_or_path):
    """
    Return the parameter mapping of a preset name or of a YAML file path.

    Raises ValueError for an unknown name or a file that cannot be read.
    """
    if name_or_path in PRESETS:
        path = os.path.join(preset_directory(), f'{name_or_path}.yaml')
    elif os.path.sep in name_or_path or name_or_path.endswith(('.yaml', '.yml')):
        path = os.path.expanduser(name_or_path)
    else:
        raise ValueError(f"preset: unknown preset '{name_or_path}', expected a file path or "
                         f"one of {', '.join(PRESETS)}")
    params = read_parameter_file(path)
    if params.get('joint_types') is None and isinstance(params.get('preset'), str):
        if params['preset'] == name_or_path:
            raise ValueError(f'{path}: preset refers to itself')
        return preset_parameters(params['preset'])
    return params


def to_radians(params):
    """Return a copy of a parameter mapping with angles in radians and no angle_unit key."""
    robot = robot_from_parameters(params)
    out = dict(params)
    out.pop('angle_unit', None)
    out.update(robot_to_parameters(robot))
    return out


def load_preset(name_or_path):
    """Return the Robot of a preset name (see PRESETS) or of a preset / params YAML file."""
    params = preset_parameters(name_or_path)
    try:
        return robot_from_parameters(params)
    except ValueError as error:
        raise ValueError(f'preset {name_or_path}: {error}')

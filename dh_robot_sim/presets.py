"""
Presets and params files: finding a robot by name, and reading and writing its YAML.

A preset file is a parameter set (see ``parameters``) in YAML, optionally with
``angle_unit: degree``, or a ROS params file (``<node>: {ros__parameters: {...}}``).
Never imports rclpy.
"""

import copy
import datetime
import functools
import os
import stat
import tempfile

import yaml

from .parameters import PRESET_NAMES, robot_from_parameters, saved_parameters, to_radians

PRESETS = PRESET_NAMES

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


# A preset or params file: a D-H table is a few kB, a saved 100-joint arm about 25 kB, and
# this much YAML parses in about 20 ms (libyaml), within the command path's bound.
MAX_FILE_BYTES = 32 << 10
PRESET_SUFFIXES = ('.yaml', '.yml')
_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)  # libyaml's: 7 times as fast
MAX_PRESET_DEPTH = 8  # preset files naming preset files


def _read_regular_file(path):
    """
    Return the text of ``path`` if it is a regular file of at most MAX_FILE_BYTES.

    Opened without blocking and checked on the open descriptor, so a FIFO, a device or
    /dev/stdin is refused at once instead of hanging the reader. ValueError otherwise.
    """
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    try:
        info = os.fstat(descriptor)
        if not stat.S_ISREG(info.st_mode):
            raise ValueError(f'{path}: not a regular file')
        if info.st_size > MAX_FILE_BYTES:
            raise ValueError(f'{path}: {info.st_size:,} bytes, more than the '
                             f'{MAX_FILE_BYTES:,} a preset file may have')
        with os.fdopen(descriptor, 'rb', closefd=False) as stream:
            data = stream.read(MAX_FILE_BYTES + 1)
    finally:
        os.close(descriptor)
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError:
        raise ValueError(f'{path}: not UTF-8 text')


def read_parameter_file(path):
    """
    Return the parameter mapping stored in YAML file ``path``.

    Accepts a plain mapping or a ROS params file; from a params file the first node's
    ros__parameters are taken. Raises ValueError for a file that holds neither.
    """
    try:
        content = _parsed(_read_regular_file(path))
    except OSError as error:
        raise ValueError(f'{path}: cannot read: {error.strerror}')
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML: {error}'.splitlines()[0])
    except RecursionError:
        raise ValueError(f'{path}: not a D-H table: nested too deep')
    if not isinstance(content, dict):
        raise ValueError(f'{path}: expected a mapping of D-H parameters')
    for value in content.values():
        if isinstance(value, dict) and isinstance(value.get('ros__parameters'), dict):
            return dict(value['ros__parameters'])
    return content


def _parsed(text):
    """Return the YAML document ``text`` holds, parsed once for the latest few texts."""
    return copy.deepcopy(_parsed_once(text))


@functools.lru_cache(maxsize=16)
def _parsed_once(text):
    return yaml.load(text, Loader=_LOADER)  # noqa: S506 - a safe loader, C or Python


def parameters_yaml(robot_or_parameters, node_name='dh_sim_node', header=''):
    """
    Return a ROS params file (YAML text) that ``--params-file`` loads back to the robot.

    ``robot_or_parameters``: a Robot, or the parameter mapping it was built from (which
    round-trips exactly, where a Robot's base_rpy / tool_rpy are recovered from matrices).
    Every number is written as a float, since rcl's parser rejects lists mixing 0 and 0.5,
    and every string value is quoted, since rcl reads a bare yes, on, inf or null as a
    bool, a number or nothing.
    """
    saved = {name: ([_Quoted(v) for v in value] if isinstance(value, list)
                    and value and isinstance(value[0], str)
                    else _Quoted(value) if isinstance(value, str) else value)
             for name, value in saved_parameters(robot_or_parameters).items()}
    document = {node_name: {'ros__parameters': saved}}
    text = yaml.dump(document, Dumper=_SavingDumper, sort_keys=False, default_flow_style=None,
                     width=99)
    return header + text


class _Quoted(str):
    """A string value written in single quotes."""


class _SavingDumper(yaml.SafeDumper):
    """PyYAML's safe dumper, writing _Quoted strings in single quotes."""


def _quoted(dumper, value):
    return dumper.represent_scalar('tag:yaml.org,2002:str', str(value), style="'")


def _flow_list(dumper, value):
    return dumper.represent_sequence('tag:yaml.org,2002:seq', value, flow_style=True)


_SavingDumper.add_representer(_Quoted, _quoted)
_SavingDumper.add_representer(list, _flow_list)


def write_parameters_file(robot_or_parameters, path, node_name='dh_sim_node', header=''):
    """
    Write a robot as a params file at ``path`` atomically; return the absolute path.

    ``robot_or_parameters`` as for parameters_yaml.
    The text goes to a temporary file in the same folder, which is then renamed over
    ``path``, so a reader never sees a half-written file.
    """
    return _write_atomically(parameters_yaml(robot_or_parameters, node_name, header), path)


def _folder_of(path, create_folder):
    """
    Return the folder of absolute ``path``: made when missing if ``create_folder``.

    A missing folder is otherwise a ValueError naming it.
    """
    folder = os.path.dirname(path)
    if create_folder:
        os.makedirs(folder, exist_ok=True)
    elif not os.path.isdir(folder):
        raise ValueError(f'{folder}: no such folder (~/save makes only its default folder, '
                         '~/.ros/dh_robot_sim)')
    return folder


def _write_atomically(text, path, create_folder=True):
    """
    Write ``text`` to a temporary file beside ``path``, then rename it; return the path.

    The folder is made when missing if ``create_folder``; otherwise a missing one is a
    ValueError naming it.
    """
    path = os.path.abspath(os.path.expanduser(path))
    folder = _folder_of(path, create_folder)
    descriptor, temporary = tempfile.mkstemp(prefix='.dh_robot_sim-', suffix='.yaml', dir=folder)
    try:
        with os.fdopen(descriptor, 'w', encoding='utf-8') as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def preset_source(name):
    """Return the ``# Source:`` of preset ``name``'s file as one line, or '' without one."""
    with open(os.path.join(preset_directory(), f'{name}.yaml'), encoding='utf-8') as stream:
        return source_line(stream)


def source_line(lines):
    """
    Return the ``# Source:`` comment among a file's opening comment ``lines`` as one line.

    It is the line that begins '# Source: ' and the lines after it that begin '#   ';
    '' when there is none before the first line that is not a comment.
    """
    found = []
    for line in lines:
        if not line.startswith('#'):
            break
        if line.startswith('# Source: ') or (found and line.startswith('#   ')):
            found.append(line[1:].strip().removeprefix('Source: '))
        elif found:
            break
    return ' '.join(found)


def save_target(robot_name, preset, save_path):
    """
    Return (name, path) of a ~/save: the robot's name and the file to write.

    The name is ``robot_name``, else the preset's stem, else 'robot'; the path is
    ``save_path``, else ~/.ros/dh_robot_sim/<name>.yaml.
    """
    name = robot_name or os.path.splitext(os.path.basename(preset))[0] or 'robot'
    return name, save_path or os.path.join('~', '.ros', 'dh_robot_sim', f'{name}.yaml')


SAVE_MARK = ', saved by dh_sim_node ~/save at '
BACKUP_SUFFIX = '.bak'


def save_header(name, robot):
    """Return the comment lines that open a saved robot: its name, what it is, and when."""
    saved = datetime.datetime.now().astimezone().isoformat(timespec='seconds')
    return (f'# {name}: {robot!r}{SAVE_MARK}{saved}.\n'
            f'# Load it with --params-file or -p preset:=<this file>.\n')


def is_saved_robot(text):
    """Return whether ``text`` opens as a file ~/save wrote: its first line is a save header."""
    first_line = text.split('\n', 1)[0]
    return first_line.startswith('# ') and SAVE_MARK in first_line


def _earlier_save(path):
    """
    Return the text of the earlier save at ``path``, or None when there is no file there.

    ValueError, naming the file, when something is there that ~/save did not write: a
    folder, a link, a device, or a file without a save header.
    """
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return None
    refusal = (f'{path} exists and is not a robot saved by dh_sim_node; nothing was '
               'written (choose another save_path or robot_name, or move that file)')
    if not stat.S_ISREG(info.st_mode):
        raise ValueError(refusal)
    try:
        text = _read_regular_file(path)
    except (OSError, ValueError):
        raise ValueError(refusal)
    if not is_saved_robot(text):
        raise ValueError(refusal)
    return text


def save_parameters_file(parameters, path, header, create_folder=True):
    """
    Write a ~/save at ``path`` if the file is new or an earlier save; return the path.

    An earlier save is kept as ``<path>.bak`` (replacing an older backup, itself a save).
    ValueError, naming the file, when ``path`` or its backup holds anything else, so that
    ~/save never destroys a file it did not write, or when its folder is missing and not
    ``create_folder``; OSError when the folder is not writable.
    """
    path = os.path.abspath(os.path.expanduser(path))
    _folder_of(path, create_folder)  # before anything is looked up inside it
    text = header + parameters_yaml(parameters, '/**')
    earlier = _earlier_save(path)
    if earlier is not None:
        backup = path + BACKUP_SUFFIX
        _earlier_save(backup)
        _write_atomically(earlier, backup, create_folder)
    return _write_atomically(text, path, create_folder)


MAX_SAVED_FILES = 100  # distinct files one node's ~/save may write over its life


class Saves:
    """The files one node's ~/save wrote; a new one past MAX_SAVED_FILES is refused."""

    def __init__(self):
        self._written = set()

    def save(self, parameters, path, header, create_folder):
        """Return the path written by save_parameters_file; ValueError past the bound."""
        path = os.path.abspath(os.path.expanduser(path))
        if path not in self._written and len(self._written) >= MAX_SAVED_FILES:
            raise ValueError(f'{path}: this node has written {MAX_SAVED_FILES} files already; '
                             'save over one of them, or restart the node')
        written = save_parameters_file(parameters, path, header, create_folder)
        self._written.add(written)
        return written


def preset_parameters(name_or_path, _followed=()):
    """
    Return the parameter mapping of a preset name or of a YAML file path.

    A file whose only entry is ``preset: <name or path>`` stands for that preset; such
    references are followed MAX_PRESET_DEPTH deep at most, and a cycle is refused. Raises
    ValueError for an unknown name or a file that cannot be read.
    """
    if not isinstance(name_or_path, str) or not name_or_path:
        raise ValueError('preset: expected a preset name or a file path')
    if name_or_path in PRESETS:
        path = os.path.join(preset_directory(), f'{name_or_path}.yaml')
    elif name_or_path.endswith(PRESET_SUFFIXES):  # anything else is never opened
        path = os.path.expanduser(name_or_path)
    else:
        raise ValueError(f"preset: unknown preset '{name_or_path[:100]}', expected a .yaml or "
                         f".yml file or one of {', '.join(PRESETS)}")
    params = read_parameter_file(path)
    if params.get('joint_types') is None and isinstance(params.get('preset'), str):
        if params['preset'] == name_or_path:
            raise ValueError(f'{path}: preset refers to itself')
        followed = _followed + (os.path.realpath(path),)
        if len(followed) >= MAX_PRESET_DEPTH:
            raise ValueError(f'{path}: presets name presets more than {MAX_PRESET_DEPTH} deep')
        onward = params['preset']
        if onward not in PRESETS and os.path.realpath(os.path.expanduser(onward)) in followed:
            raise ValueError(f'{path}: preset files name each other in a cycle')
        return preset_parameters(onward, followed)
    return params


def load_preset(name_or_path):
    """Return the Robot of a preset name (see PRESETS) or of a preset / params YAML file."""
    params = preset_parameters(name_or_path)
    try:
        return robot_from_parameters(params)
    except ValueError as error:
        raise ValueError(f'preset {name_or_path}: {error}')


EXPLICIT_PRESETS = ('default', 'puma560', 'example1', 'example2', 'example3')


def explicit_params_text(name):
    """
    Return config/<name>.yaml: preset ``name`` as a params file in radians and meters.

    These files are generated from config/robots/<name>.yaml, the one source to edit
    (``make params`` writes them; a test holds them current).
    """
    header = (f'# GENERATED from config/robots/{name}.yaml by `make params`; edit that file.\n'
              f'# The {name} preset as an explicit D-H table in radians and meters:\n'
              f'# ros2 run dh_robot_sim dh_sim_node --ros-args --params-file '
              f'config/{name}.yaml\n'
              '# Copy it to make your own robot. Write every number as a float (0.0, not 0): '
              'rcl rejects\n# a list that mixes integers and floats.\n')
    return parameters_yaml(to_radians(preset_parameters(name)), header=header)


def write_explicit_params_files(folder):
    """Write <folder>/<preset>.yaml for every preset in EXPLICIT_PRESETS."""
    for name in EXPLICIT_PRESETS:
        with open(os.path.join(folder, f'{name}.yaml'), 'w', encoding='utf-8') as stream:
            stream.write(explicit_params_text(name))

"""
What dh_sim_panel's controls show and send, as plain data: joints, units, the D-H table.

And the inverse kinematics' solutions of the pose shown, for an arm with a closed form.

The panel shows angles in degrees, as the seed did, and lengths in meters; the node's
parameters and topics are in radians and meters (REP 103). The joints and their limits
come from robot_description; the table from the node's parameters. Never imports rclpy.
"""

from dataclasses import dataclass, field, replace
import math
import xml.etree.ElementTree as ElementTree

import numpy as np

from ..kinematics import CONVENTIONS, STANDARD
from ..parameters import POSE_PARAMETERS, robot_from_parameters
from ..robot import JOINT_TYPES, MAX_JOINTS, PRISMATIC, REVOLUTE, TABLE_FIELDS

DEGREE = '°'
METER = 'm'
MAX_DESCRIPTION = 1 << 20  # characters of a robot_description: a 100-joint URDF is ~60 kB
MAX_NAME = 64  # characters of a joint name, as the node's joint_names allows
MAX_SHOWN = 1e9  # largest magnitude of a number a cell or a slider takes


@dataclass(frozen=True, slots=True)
class JointControl:
    """A moving joint as the panel shows it: name, 'revolute' or 'prismatic', limits (rad/m)."""

    name: str
    joint_type: str
    lower: float
    upper: float

    @property
    def unit(self):
        """Return the unit the panel shows the joint in: '°' or 'm'."""
        return DEGREE if self.joint_type == REVOLUTE else METER

    def shown(self, value):
        """Return a joint value (rad / m) in the panel's unit (° / m)."""
        return math.degrees(value) if self.joint_type == REVOLUTE else float(value)

    def taken(self, shown):
        """Return the joint value (rad / m) of a number in the panel's unit (° / m)."""
        return math.radians(shown) if self.joint_type == REVOLUTE else float(shown)


def joint_controls(description):
    """
    Return a JointControl per moving joint of a URDF text, in the order of the file.

    A moving joint is a revolute or prismatic one with a <limit>; ValueError for text that
    is not a URDF, or a joint without finite limits lower <= upper, naming what is wrong.
    """
    if len(description) > MAX_DESCRIPTION:
        raise ValueError(f'robot_description: {len(description):,} characters, more than '
                         f'the {MAX_DESCRIPTION:,} a robot may have')
    try:
        root = ElementTree.fromstring(description)
    except ElementTree.ParseError as error:
        raise ValueError(f'robot_description is not XML: {error}')
    if root.tag != 'robot':
        raise ValueError(f'robot_description: the root element is <{root.tag}>, not <robot>')
    controls, seen = [], set()
    for joint in root.iter('joint'):
        limit = joint.find('limit')
        if joint.get('type') not in JOINT_TYPES or limit is None:
            continue
        name = str(joint.get('name'))[:MAX_NAME]
        try:
            lower, upper = float(limit.get('lower')), float(limit.get('upper'))
        except (TypeError, ValueError):
            raise ValueError(f'robot_description: joint {name!r} has no numeric lower and '
                             'upper limits')
        if not (math.isfinite(lower) and math.isfinite(upper)
                and abs(lower) <= MAX_SHOWN and abs(upper) <= MAX_SHOWN):
            raise ValueError(f'robot_description: joint {name!r} has limits {lower:g} and '
                             f'{upper:g}, not finite numbers')
        if lower > upper:
            raise ValueError(f'robot_description: joint {name!r} has its lower limit '
                             f'{lower:g} above its upper {upper:g}')
        if name in seen:
            raise ValueError(f'robot_description: joint {name!r} comes twice')
        seen.add(name)
        if len(controls) == MAX_JOINTS:
            raise ValueError(f'robot_description: more than {MAX_JOINTS} moving joints')
        controls.append(JointControl(name, joint.get('type'), lower, upper))
    return controls


def checked_joint_value(control, shown):
    """Return a control's value from a page (° / m) as the joint's (rad / m), or None."""
    if not _is_finite_number(shown):
        return None
    low, high = control.shown(control.lower), control.shown(control.upper)
    return control.taken(min(max(float(shown), low), high))


def _is_finite_number(value):
    """Return whether ``value`` is an int or float (not a bool), finite, within MAX_SHOWN."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and abs(value) <= MAX_SHOWN)


def checked_cell(field, value):
    """
    Return a D-H table cell's value from a page as the Table takes it, or None if refused.

    ``field``: a TableRow field, 'convention', or one of the pose triples; the value must
    be of the cell's kind (a name of at most 64 characters, a joint type, a convention, a
    finite number, three finite numbers), whatever a page sent.
    """
    if field == 'name':
        ok = isinstance(value, str) and 0 < len(value) <= MAX_NAME
    elif field == 'joint_type':
        ok = value in JOINT_TYPES
    elif field == 'convention':
        ok = value in CONVENTIONS
    elif field in POSE_PARAMETERS:
        ok = (isinstance(value, (list, tuple)) and len(value) == 3
              and all(map(_is_finite_number, value)))
        value = tuple(float(v) for v in value) if ok else value
    else:
        ok = _is_finite_number(value)
        value = float(value) if ok else value
    return value if ok else None


@dataclass(frozen=True, slots=True)
class TableRow:
    """
    One D-H row as the panel shows it.

    theta and alpha in degrees, d and a in meters; joint_min, joint_max and joint_offset in
    degrees for a revolute joint and meters for a prismatic one.
    """

    name: str
    joint_type: str = REVOLUTE
    theta: float = 0.0
    d: float = 0.0
    a: float = 0.0
    alpha: float = 0.0
    joint_min: float = -180.0
    joint_max: float = 180.0
    joint_offset: float = 0.0
    # the node's values (rad / m) the row was shown from, in TABLE_FIELDS order: an unedited
    # cell is given back exactly, not through degrees and back
    exact: tuple = field(default=(), compare=False, repr=False)

    def unit(self, column):
        """Return the unit the panel shows ``column`` of this row in: '°' or 'm'."""
        if column in ('theta', 'alpha'):
            return DEGREE
        if column in ('d', 'a'):
            return METER
        return DEGREE if self.joint_type == REVOLUTE else METER


_ANGLE_IN_POSE = {'base_rpy', 'tool_rpy'}


def _taken(shown, exact, angle):
    """Return the node's value (rad / m) of a shown number: ``exact`` if it shows as that."""
    if exact is not None and (math.degrees(exact) if angle else exact) == shown:
        return exact
    return math.radians(shown) if angle else float(shown)


@dataclass(frozen=True, slots=True)
class Table:
    """The whole editable table: rows, the convention, and base and tool (rpy in degrees)."""

    rows: tuple
    convention: str = STANDARD
    base_xyz: tuple = (0.0, 0.0, 0.0)
    base_rpy: tuple = (0.0, 0.0, 0.0)
    tool_xyz: tuple = (0.0, 0.0, 0.0)
    tool_rpy: tuple = (0.0, 0.0, 0.0)
    exact_pose: tuple = field(default=(), compare=False, repr=False)  # POSE_PARAMETERS, SI

    @classmethod
    def from_parameters(cls, parameters):
        """
        Return the Table of a node's robot parameters (rad / m), as robot_to_parameters gives.

        An empty joint_names or joint_offset stands for joint1..jointN and zeros.
        """
        types = list(parameters['joint_types'])
        count = len(types)
        if count > MAX_JOINTS or any(not isinstance(t, str) for t in types):
            raise ValueError(f'joint_types is not a list of at most {MAX_JOINTS} words')
        names = list(parameters.get('joint_names') or [f'joint{k + 1}' for k in range(count)])
        columns = {c: list(parameters.get(c) or ([0.0] * count if c == 'joint_offset' else []))
                   for c in TABLE_FIELDS}
        rows = []
        for k in range(count):
            values = {c: float(columns[c][k]) if k < len(columns[c]) else 0.0
                      for c in TABLE_FIELDS}
            revolute = types[k] == REVOLUTE
            for column in TABLE_FIELDS:
                if column in ('theta', 'alpha') or (revolute and column.startswith('joint_')):
                    values[column] = math.degrees(values[column])
            exact = tuple(float(columns[c][k]) if k < len(columns[c]) else 0.0
                          for c in TABLE_FIELDS)
            rows.append(TableRow(names[k] if k < len(names) else f'joint{k + 1}', types[k],
                                 **values, exact=exact))
        exact_pose = tuple(tuple(float(v) for v in parameters.get(name) or (0.0, 0.0, 0.0))
                           for name in POSE_PARAMETERS)
        for name, triple in zip(POSE_PARAMETERS, exact_pose):
            if len(triple) != 3 or not all(map(math.isfinite, triple)):
                raise ValueError(f'{name} is {list(triple)}, not three finite numbers')
        pose = {name: tuple(math.degrees(v) if name in _ANGLE_IN_POSE else v for v in values)
                for name, values in zip(POSE_PARAMETERS, exact_pose)}
        return cls(tuple(rows), parameters.get('convention') or STANDARD, **pose,
                   exact_pose=exact_pose)

    def to_parameters(self):
        """Return the node's robot parameters (rad / m) of this table, one list per column."""
        parameters = {'joint_names': [row.name for row in self.rows],
                      'joint_types': [row.joint_type for row in self.rows]}
        for index, column in enumerate(TABLE_FIELDS):
            values = []
            for row in self.rows:
                angle = column in ('theta', 'alpha') or (
                    row.joint_type == REVOLUTE and column.startswith('joint_'))
                exact = row.exact[index] if row.exact else None
                values.append(_taken(float(getattr(row, column)), exact, angle))
            parameters[column] = values
        parameters['convention'] = self.convention
        for index, name in enumerate(POSE_PARAMETERS):
            exact = self.exact_pose[index] if self.exact_pose else (None, None, None)
            parameters[name] = [_taken(float(v), e, name in _ANGLE_IN_POSE)
                                for v, e in zip(getattr(self, name), exact)]
        return parameters

    def with_row_added(self):
        """Return the table with a row appended: a copy of the last one, renamed; or as is."""
        if len(self.rows) >= MAX_JOINTS:
            return self
        last = self.rows[-1] if self.rows else TableRow('joint1')
        taken = {row.name for row in self.rows}
        number = len(self.rows) + 1
        while f'joint{number}' in taken:
            number += 1
        return replace(self, rows=self.rows + (replace(last, name=f'joint{number}'),))

    def with_row_removed(self):
        """Return the table without its last row; a table of one row stays as it is."""
        return replace(self, rows=self.rows[:-1]) if len(self.rows) > 1 else self

    def with_cell(self, row, column, value):
        """Return the table with one cell changed: ``column`` (a TableRow field) of row ``row``."""
        rows = list(self.rows)
        rows[row] = replace(rows[row], **{column: value})
        return replace(self, rows=tuple(rows))


def readout_markdown(transform, manipulability=None):
    """
    Return the seed's n, o, a, P readout of a 4x4 pose as a markdown table, 3 decimals.

    The columns are the vectors n, o, a (unitless) and P (m), the rows x, y, z; the
    manipulability follows when given.
    """
    shown = np.round(np.asarray(transform, dtype=float)[:3, :], 3) + 0.0
    lines = ['| | n | o | a | P (m) |', '| --- | --- | --- | --- | --- |']
    for axis, row in zip('xyz', shown):
        lines.append(f'| {axis} | ' + ' | '.join(f'{v:.3f}' for v in row) + ' |')
    if manipulability is not None:
        lines.append('')
        lines.append(f'manipulability: {manipulability:.4g}')
    return '\n'.join(lines)


SAME_POSE = 1e-6  # m and rad: the model's pose of q and the published one agree to this


class PoseSolutions:
    """
    Every solution of the pose a robot shows at ``q``, and which of them ``q`` is.

    ``solutions``: its ik_closed_form.Solutions; ``index``: the row nearest ``q``.
    """

    def __init__(self, solutions, index):
        self.solutions, self.index = solutions, index

    @classmethod
    def of(cls, robot, names, q, pose):
        """
        Return the PoseSolutions of ``robot`` with its joints ``names`` at ``q`` (rad / m).

        None when there is no robot, the names are not its joints, it has no closed form, or
        its pose at ``q`` is not ``pose`` (4x4, m, the one published): then the table read
        is not the running robot's.
        """
        if robot is None or tuple(names) != robot.joint_names or len(q) != robot.dof:
            return None
        q = np.asarray(q, dtype=float)
        reached = robot.fk(q)
        if not np.allclose(reached, pose, rtol=0.0, atol=SAME_POSE):
            return None
        solutions = robot.ik_all(reached)
        if not solutions:
            return None
        return cls(solutions, int(np.argmin(np.abs(solutions.q - q).sum(axis=1))))

    @staticmethod
    def robot_of(parameters):
        """Return the Robot of a node's robot parameters, or None for a table it refuses."""
        try:
            return robot_from_parameters(parameters)
        except ValueError:
            return None

    def step(self, by):
        """Return the configuration ``by`` rows on from this one, round the list."""
        return self.solutions.q[(self.index + by) % len(self.solutions)]

    def markdown(self):
        """Return the count, and which one the robot is at with its branch, in words."""
        count = len(self.solutions)
        branch = self.solutions.branches[self.index]
        return (f'{count} solution{"s" if count != 1 else ""} of this pose; the robot is at '
                f'{self.index + 1}: {branch}')


__all__ = ['checked_cell', 'checked_joint_value', 'DEGREE', 'joint_controls', 'JointControl',
           'METER', 'PoseSolutions', 'PRISMATIC', 'readout_markdown', 'SAME_POSE', 'Table',
           'TableRow']

"""
The robot model: a validated, immutable D-H table and its forward kinematics.

Every joint has a type (revolute or prismatic), the four D-H parameters theta, d, a,
alpha, limits on its joint value q, and a constant joint_offset between q and the D-H
variable: theta = q + offset for a revolute joint (rad), d = q + offset for a prismatic
one (m). The table's theta and d are the Home pose, so home q = theta - offset (or
d - offset); with zero offsets the table's values are home, as in the seed. A Robot is
never changed once made (its arrays are read-only); what a computation keeps between
calls lives beside it, as the IK's start table in an ik.IkSolver. Never imports rclpy.
"""

from collections import Counter
import math
from math import cos, sin
from operator import attrgetter
import re
from types import MappingProxyType

import numpy as np

from .ik import IkSolver, shared_start_table
from .ik_closed_form import solve_all
from .kinematics import CONVENTIONS, is_rigid_transform, MODIFIED, STANDARD

REVOLUTE = 'revolute'
PRISMATIC = 'prismatic'
JOINT_TYPES = (REVOLUTE, PRISMATIC)
# the per-joint number columns of a D-H table, as Robot() and the node's parameters name them
TABLE_FIELDS = ('theta', 'd', 'a', 'alpha', 'joint_min', 'joint_max', 'joint_offset')
MAGNITUDE_LIMIT = 1e6  # m or rad: far beyond any robot, and no overflow in any product
MAX_JOINTS = 100  # beyond any serial arm; every per-command cost grows with it
# the smallest normal double: rcl's params-file parser reads no smaller non-zero number back
SMALLEST_NORMAL = 2.2250738585072014e-308
# ROS-style names: letters, digits and underscores, not starting with a digit; XML-safe
JOINT_NAME = re.compile(r'[A-Za-z_][A-Za-z0-9_]{0,63}')
# the names the URDF generator gives its own joints (urdf.py)
GENERATED_JOINT = re.compile(r'base_joint|tool_joint|link[0-9]+_fixed')
_BATCH_BLOCK = 4096  # configurations composed at once by fk_batch: its work arrays stay in cache
_JACOBIAN_ROWS = {'all': slice(0, 6), 'translation': slice(0, 3), 'rotation': slice(3, 6)}


def repeated_names(names):
    """Return the names that occur more than once in ``names``, sorted; in linear time."""
    if len(set(names)) == len(names):
        return []
    return sorted(name for name, count in Counter(names).items() if count > 1)


# ---------------------------------------------------------------------- validation
def _joint_label(index, names):
    """Return how a message names joint ``index`` (0-based): its number and its name."""
    return f"joint {index + 1} ('{names[index]}')"


def _checked_convention(convention):
    """Return ``convention`` if it is 'standard' or 'modified', or raise ValueError."""
    if not isinstance(convention, str) or convention not in CONVENTIONS:
        raise ValueError(f'convention: unknown D-H convention {convention!r}, '
                         f"expected one of {', '.join(CONVENTIONS)}")
    return convention


def _checked_joint_count(joint_types):
    """Return ``joint_types`` as a list of 1 to MAX_JOINTS entries, or raise ValueError."""
    if not isinstance(joint_types, (list, tuple, np.ndarray)):
        raise ValueError(f'joint_types: expected a list of joint types, got {joint_types!r}')
    joint_types = list(joint_types)
    dof = len(joint_types)
    if dof == 0:
        raise ValueError('joint_types: the robot has no joints; give at least one')
    if dof > MAX_JOINTS:
        raise ValueError(f'joint_types: {dof} joints, more than the {MAX_JOINTS} a robot '
                         'may have')
    return joint_types


def _checked_joint_names(joint_names, dof):
    """
    Return one joint name per joint: ``joint_names``, or joint1..jointN for None or [].

    ValueError for a list of the wrong length, or a name that is not a distinct ROS name
    the URDF does not use itself.
    """
    if joint_names is not None and not isinstance(joint_names, (list, tuple, np.ndarray)):
        raise ValueError(f'joint_names: expected a list of names, got {joint_names!r}')
    if joint_names is None or len(joint_names) == 0:
        return [f'joint{i + 1}' for i in range(dof)]
    joint_names = list(joint_names)
    if len(joint_names) != dof:
        raise ValueError(f'joint_names: {len(joint_names)} names for {dof} joints '
                         '(one per joint_types entry)')
    seen = set()
    for i, name in enumerate(joint_names):
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f'joint {i + 1}: joint_names entry {name!r} '
                             'is not a non-empty string')
        if not JOINT_NAME.fullmatch(name):
            raise ValueError(f'joint {i + 1}: joint_names entry {name[:70]!r} is not a ROS '
                             'name (letters, digits and _, not starting with a digit, at '
                             'most 64)')
        if GENERATED_JOINT.fullmatch(name):
            raise ValueError(f"joint {i + 1}: joint_names entry '{name}' is a name the URDF "
                             'gives its own fixed joints')
        if name in seen:
            raise ValueError(f"{_joint_label(i, joint_names)}: joint_names has '{name}' twice")
        seen.add(name)
    return joint_names


def _check_joint_types(joint_types, names):
    """Raise ValueError, naming the joint, for an entry neither revolute nor prismatic."""
    for i, joint_type in enumerate(joint_types):
        if joint_type not in JOINT_TYPES:
            raise ValueError(f'{_joint_label(i, names)}: joint_types entry '
                             f"{joint_type!r} is unknown, expected 'revolute' or 'prismatic'")


def _is_empty_list(values):
    """Return whether ``values`` is a sized sequence of no entries (not a str, bytes or dict)."""
    return (hasattr(values, '__len__') and not isinstance(values, (str, bytes, dict))
            and len(values) == 0)


def _as_float_array(field, values, names):
    """
    Return the sequence ``values`` as a 1-D float array (one entry per joint).

    ValueError, naming the field and the joint, for an entry that is not a finite normal
    number within the magnitude limit; ``names`` has one name per value.
    """
    out = np.empty(len(values))
    for i, value in enumerate(values):
        try:
            if isinstance(value, (bool, str, bytes)):
                raise TypeError
            out[i] = float(value)
        except (TypeError, ValueError):
            raise ValueError(f'{_joint_label(i, names)}: {field} is not a number: {value!r}')
        if not math.isfinite(out[i]):
            raise ValueError(f'{_joint_label(i, names)}: {field} is {out[i]}, must be finite')
        if abs(out[i]) > MAGNITUDE_LIMIT:
            raise ValueError(f'{_joint_label(i, names)}: {field} is {out[i]:g}, beyond the '
                             f'{MAGNITUDE_LIMIT:g} (m or rad) a table may hold')
        if 0.0 < abs(out[i]) < SMALLEST_NORMAL:
            raise ValueError(f'{_joint_label(i, names)}: {field} is {out[i]:g}, a subnormal '
                             'number no params file can hold; write 0')
    return out


def _table_columns(values_by_field, names):
    """
    Return the number columns of the table, field -> float array of one entry per joint.

    ``values_by_field``: the sequences given for TABLE_FIELDS; ValueError, naming the
    field (and the joint), for one that is not a list of ``len(names)`` numbers.
    """
    dof = len(names)
    columns = {}
    for field in TABLE_FIELDS:
        values = values_by_field[field]
        if not hasattr(values, '__len__') or isinstance(values, (str, bytes, dict)):
            raise ValueError(f'{field}: expected a list of {dof} numbers, got {values!r}')
        if len(values) != dof:
            raise ValueError(f'{field}: {len(values)} values for {dof} joints '
                             '(one per joint_types entry)')
        columns[field] = _as_float_array(field, values, names)
    return columns


def _checked_home(revolute, columns, names):
    """
    Return the home configuration q (rad / m): the table's theta or d less the offset.

    ValueError, naming the joint, for limits joint_min > joint_max or a home outside them.
    """
    offset = columns['joint_offset']
    home = np.where(revolute, columns['theta'], columns['d']) - offset
    for i, (low, high) in enumerate(zip(columns['joint_min'], columns['joint_max'])):
        label = _joint_label(i, names)
        variable = 'theta' if revolute[i] else 'd'
        if low > high:
            raise ValueError(f'{label}: joint_min ({low:g}) is greater than '
                             f'joint_max ({high:g})')
        if not low <= home[i] <= high:
            what = f'home {variable}' if offset[i] == 0.0 else \
                f'home q = {variable} - joint_offset'
            raise ValueError(f'{label}: {what} ({home[i]:g}) is outside the limits '
                             f'[{low:g}, {high:g}]')
    return home


def _as_transform(field, transform):
    """Return ``transform`` (None for identity) as a 4x4 rigid transform, or raise ValueError."""
    if transform is None:
        return np.eye(4)
    try:
        t = np.array(transform, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'{field}: expected a 4x4 homogeneous transform')
    if t.shape != (4, 4):
        raise ValueError(f'{field}: expected a 4x4 homogeneous transform, got shape {t.shape}')
    if not np.all(np.isfinite(t)):
        raise ValueError(f'{field}: contains NaN or inf')
    if np.abs(t[:3, 3]).max() > MAGNITUDE_LIMIT:
        raise ValueError(f'{field}: a translation beyond {MAGNITUDE_LIMIT:g} m')
    offsets = t[:3, 3]
    if np.any((offsets != 0.0) & (np.abs(offsets) < SMALLEST_NORMAL)):
        raise ValueError(f'{field}: a subnormal translation no params file can hold; write 0')
    if not is_rigid_transform(t):
        raise ValueError(f'{field}: not a rigid transform (rotation not orthonormal with det +1,'
                         ' or last row not 0 0 0 1)')
    return t


def _field(attribute, doc):
    """Return a read-only property that gives ``attribute`` of the instance, documented ``doc``."""
    return property(attrgetter(attribute), doc=doc)


def _read_only(array):
    """Return ``array`` made read-only."""
    array.flags.writeable = False
    return array


def _chain_links(revolute, theta, d, a, alpha, offset):
    """
    Return the table's rows as the chain composes them: one plain tuple of floats per joint.

    (revolute, theta (rad), d (m), a (m), cos alpha, sin alpha, offset (rad or m)); the
    joint's variable, theta or d, is replaced by q + offset. Plain tuples, not named ones:
    Python unpacks those fastest, and fk unpacks one per joint.
    """
    return tuple((bool(revolute[i]), float(theta[i]), float(d[i]), float(a[i]),
                  math.cos(alpha[i]), math.sin(alpha[i]), float(offset[i]))
                 for i in range(len(revolute)))


class Robot:
    """
    A serial robot described by a D-H table; immutable once made.

    Construct with one entry per joint in each list; ``joint_names`` default to
    joint1..jointN; ``joint_offset`` (rad or m per joint) defaults to zeros; ``base``
    (world <- frame 0) and ``tool`` (frame n <- tool) are 4x4 transforms, identity when
    None. Limits are on the joint values q. Raises ValueError, naming the joint and the
    field, for a table that cannot describe a robot. No attribute can be set afterwards
    and every array it gives is read-only; pickle and copy rebuild it from its table.
    """

    __slots__ = ('_joint_types', '_joint_names', '_joint_index', '_convention', '_theta',
                 '_d', '_a', '_alpha', '_lower', '_upper', '_offset', '_revolute', '_home',
                 '_base', '_tool', '_tool_is_identity', '_has_offset', '_links',
                 '_base_rows', '_frozen', '__weakref__')

    def __init__(self, joint_types, theta, d, a, alpha, joint_min, joint_max,
                 joint_names=None, convention=STANDARD, base=None, tool=None,
                 joint_offset=None):
        convention = _checked_convention(convention)
        joint_types = _checked_joint_count(joint_types)
        joint_names = _checked_joint_names(joint_names, len(joint_types))
        _check_joint_types(joint_types, joint_names)
        if joint_offset is None or _is_empty_list(joint_offset):
            joint_offset = [0.0] * len(joint_types)
        columns = _table_columns(dict(zip(TABLE_FIELDS, (
            theta, d, a, alpha, joint_min, joint_max, joint_offset))), joint_names)
        revolute = np.array([t == REVOLUTE for t in joint_types])
        home = _checked_home(revolute, columns, joint_names)
        self._joint_types = tuple(joint_types)
        self._joint_names = tuple(joint_names)
        self._joint_index = MappingProxyType({name: i for i, name in enumerate(joint_names)})
        self._convention = convention
        self._theta, self._d, self._a, self._alpha = (
            _read_only(columns[field]) for field in ('theta', 'd', 'a', 'alpha'))
        self._lower = _read_only(columns['joint_min'])
        self._upper = _read_only(columns['joint_max'])
        self._offset = _read_only(columns['joint_offset'])
        self._revolute = _read_only(revolute)
        self._home = _read_only(home)
        self._base = _read_only(_as_transform('base', base))
        self._tool = _read_only(_as_transform('tool', tool))
        self._tool_is_identity = bool(np.array_equal(self._tool, np.eye(4)))
        self._has_offset = bool(np.any(self._offset != 0.0))
        self._links = _chain_links(revolute, self._theta, self._d, self._a, self._alpha,
                                   self._offset)
        self._base_rows = tuple(tuple(float(v) for v in row) for row in self._base[:3])
        self._frozen = True

    def __setattr__(self, name, value):
        """Set an attribute while __init__ runs; AttributeError after: a Robot is immutable."""
        if hasattr(self, '_frozen'):
            raise AttributeError(f"a Robot is immutable: cannot set '{name}' (make a new "
                                 'Robot instead)')
        object.__setattr__(self, name, value)

    def __delattr__(self, name):
        """Refuse: a Robot is immutable."""
        raise AttributeError(f"a Robot is immutable: cannot delete '{name}'")

    def __reduce__(self):
        """Return how pickle and copy rebuild this robot: Robot() of its own table."""
        return (Robot, (list(self._joint_types), self._theta.tolist(), self._d.tolist(),
                        self._a.tolist(), self._alpha.tolist(), self._lower.tolist(),
                        self._upper.tolist(), list(self._joint_names), self._convention,
                        self._base.tolist(), self._tool.tolist(), self._offset.tolist()))

    # ----------------------------------------------------------------------- description
    @property
    def dof(self):
        """Return the number of joints."""
        return len(self._joint_types)

    joint_names = _field('_joint_names', 'Joint names, in joint order (tuple of str).')
    joint_index = _field('_joint_index', 'Joint name -> its 0-based position in joint order '
                         '(a read-only mapping).')
    joint_types = _field('_joint_types', "Joint types, 'revolute' or 'prismatic', in joint "
                         'order (tuple of str).')
    convention = _field('_convention', "D-H convention of the whole table: 'standard' or "
                        "'modified'.")
    is_revolute = _field('_revolute', 'Boolean array, True where the joint is revolute.')
    theta = _field('_theta', 'D-H theta per joint (rad); the home value for revolute joints.')
    d = _field('_d', 'D-H d per joint (m); the home value for prismatic joints.')
    a = _field('_a', 'D-H a per joint (m).')
    alpha = _field('_alpha', 'D-H alpha per joint (rad).')
    joint_offset = _field('_offset', 'Per joint, the D-H variable minus the joint value: '
                          'theta - q (rad) or d - q (m).')
    home = _field('_home', "Home configuration q: the table's theta (rad) or d (m) less the "
                  'joint offset.')
    lower = _field('_lower', 'Lower joint limits, joint_min (rad or m).')
    upper = _field('_upper', 'Upper joint limits, joint_max (rad or m).')
    base = _field('_base', '4x4 transform world <- frame 0 (m).')
    tool = _field('_tool', '4x4 transform frame n <- tool (m).')

    @property
    def reach(self):
        """
        Upper bound on the distance from frame 0 to frame n (m).

        The sum of |a| and |d| over all joints, with a prismatic joint's d replaced by the
        largest magnitude in its travel.
        """
        d_extent = np.where(self._revolute, np.abs(self._d),
                            np.maximum(np.abs(self._lower + self._offset),
                                       np.abs(self._upper + self._offset)))
        return float(np.sum(np.abs(self._a)) + np.sum(d_extent))

    def __eq__(self, other):
        """Return True when both robots have the identical table, convention, base and tool."""
        if not isinstance(other, Robot):
            return NotImplemented
        return (self._joint_types == other._joint_types
                and self._joint_names == other._joint_names
                and self._convention == other._convention
                and all(np.array_equal(getattr(self, f'_{field}'), getattr(other, f'_{field}'))
                        for field in ('theta', 'd', 'a', 'alpha', 'lower', 'upper',
                                      'offset', 'base', 'tool')))

    __hash__ = None

    def __repr__(self):
        """Return a one-line summary: dof, joint types and convention."""
        kinds = ''.join('R' if r else 'P' for r in self._revolute)
        return f'Robot({self.dof} joints {kinds}, {self._convention} D-H)'

    # ----------------------------------------------------------------------- joint space
    def _as_configuration(self, q):
        """Return ``q`` as a float array of shape (dof,), or raise ValueError."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.dof,):
            raise ValueError(f'expected {self.dof} joint values, got shape {q.shape}')
        return q

    def clamp(self, q):
        """Return ``q`` (rad / m per joint) clipped into [lower, upper]."""
        return np.clip(self._as_configuration(q), self._lower, self._upper)

    def random(self, rng=None):
        """Return a configuration drawn uniformly inside the limits; ``rng`` a numpy Generator."""
        rng = np.random.default_rng() if rng is None else rng
        return rng.uniform(self._lower, self._upper)

    def joint_parameters(self, q):
        """Return (theta, d) of the D-H table at joint values ``q``: q + offset put in (rad, m)."""
        variable = self._as_configuration(q) + self._offset
        return (np.where(self._revolute, variable, self._theta),
                np.where(self._revolute, self._d, variable))

    # ----------------------------------------------------------------------- kinematics
    def fk(self, q):
        """
        Return the end-effector pose, world <- tool, as a 4x4 ndarray (m).

        T = base * A1(q1) ... An(qn) * tool; ``q`` in rad (revolute) and m (prismatic).
        """
        frame_n = _compose_chain(self, self._as_configuration(q).tolist(), None)
        return frame_n if self._tool_is_identity else frame_n @ self._tool

    def frames(self, q):
        """
        Return every D-H frame in the world, a (dof+1)x4x4 ndarray (m).

        Entry 0 is frame 0 (the base transform), entry i is base * A1 ... Ai; the tool is
        not applied.
        """
        record = []
        _compose_chain(self, self._as_configuration(q).tolist(), record)
        out = np.zeros((self.dof + 1, 4, 4))
        out[:, :3, :] = np.array(record).reshape(-1, 4, 3).transpose(0, 2, 1)
        out[:, 3, 3] = 1.0
        return out

    def _pose_and_jacobian(self, q):
        """
        Return (T, J) at ``q``, a list of floats (rad / m).

        T is the tool pose world <- tool (4x4, m); J the 6 x dof geometric Jacobian in the
        world frame, rows (vx, vy, vz, wx, wy, wz). Plain floats throughout, like
        _compose_chain: for a handful of joints several times faster than numpy.
        """
        record = []
        frame_n = _compose_chain(self, q, record)
        tool = frame_n if self._tool_is_identity else frame_n @ self._tool
        # the joint axes: standard D-H joint i turns about z of frame i-1, modified about z_i
        axes = record[:-1] if self._convention == STANDARD else record[1:]
        return tool, _jacobian_columns(self._links, axes, tool[:3, 3].tolist())

    def jacobian(self, q):
        """
        Return the 6 x dof geometric Jacobian at ``q`` in the world frame.

        Column i maps joint i's rate (rad/s or m/s) to the tool's linear velocity (m/s,
        rows 0-2) and angular velocity (rad/s, rows 3-5), both in the world frame, the
        linear one of the tool point. Corke's ``jacob0``.
        """
        return self._pose_and_jacobian(self._as_configuration(q).tolist())[1]

    def pose_and_jacobian(self, q):
        """Return (fk(q), jacobian(q)) from one pass along the chain: 4x4 (m) and 6 x dof."""
        return self._pose_and_jacobian(self._as_configuration(q).tolist())

    def manipulability(self, q, axes=None, jacobian=None):
        """
        Return Yoshikawa's manipulability at ``q``: sqrt(det(J J^T)), 0 at a singularity.

        J is the world Jacobian (``jacobian``, when already computed at q), or its rows for
        ``axes``: 'all' (the default for six or more joints), 'translation' (the default
        for fewer, the task their IK solves) or 'rotation'. With fewer joints than rows,
        sqrt(det(J^T J)). Either way it is the product of J's singular values; a planar
        two-link arm gives a1 a2 |sin q2|.
        """
        if axes is None:
            axes = 'all' if self.dof >= 6 else 'translation'
        rows = _JACOBIAN_ROWS.get(axes)
        if rows is None:
            raise ValueError(f"manipulability: axes must be 'all', 'translation' or "
                             f"'rotation', got {axes!r}")
        j = (self.jacobian(q) if jacobian is None else jacobian)[rows]
        gram = j @ j.T if j.shape[0] <= j.shape[1] else j.T @ j
        return math.sqrt(max(float(np.linalg.det(gram)), 0.0))

    def ik(self, target, q0=None, position_only=None, **options):
        """
        Return an IKResult: a configuration inside the limits whose tool pose is ``target``.

        As ik.IkSolver(robot).solve (see it for the arguments), for a caller that solves
        now and then: the start table is sampled at the first call and shared by every
        later one for this robot (ik.shared_start_table), kept beside the robot, not in
        it. A caller that solves for one robot again and again owns an IkSolver. With q0
        and a closed form (see ik_all), the answer is the exact solution nearest q0.
        """
        return IkSolver(self, shared_start_table(self)).solve(target, q0, position_only,
                                                              **options)

    def ik_all(self, target):
        """
        Return every configuration inside the limits whose tool pose is ``target``, or None.

        ``target``: a 4x4 world <- tool pose (m). An ik_closed_form.Solutions: its ``q``
        is N x 6 (rad / m), each row with its Branch (shoulder left / right, elbow up /
        down, wrist flip / noflip, and what is degenerate at a singular pose); another
        turn of 2 pi of a revolute joint that fits the limits is a row of its own. Empty
        for a pose out of reach, with ``distance`` (m) and ``reason``. None when the table
        admits no closed form: six joints, a spherical wrist (Puma 560, Stanford arm) or
        three parallel axes (the UR arms), recognised from the table once per robot.
        ValueError, with the reason, for a target that is not a finite rigid transform.
        """
        return solve_all(self, target)

    def _as_configurations(self, configurations):
        """Return ``configurations`` as an N x dof float array, or raise ValueError."""
        qs = np.asarray(configurations, dtype=float)
        if qs.ndim != 2 or qs.shape[1] != self.dof:
            raise ValueError(f'expected an N x {self.dof} array of configurations, '
                             f'got shape {qs.shape}')
        return qs

    def _variables(self, qs_t):
        """Return the D-H variables, dof x B and contiguous, of the joint values ``qs_t``."""
        # never in place: for a contiguous block, ascontiguousarray is the caller's array
        return np.ascontiguousarray(qs_t + self._offset[:, None] if self._has_offset else qs_t)

    def fk_batch(self, configurations):
        """
        Return the end-effector pose for each row of an N x dof array, as N x 4 x 4 (m).

        Vectorised over N: the Python loop runs over joints, and over blocks of
        configurations so that the work arrays stay in cache and are reused in place.
        """
        qs = self._as_configurations(configurations)
        n = qs.shape[0]
        out = np.zeros((n, 4, 4))
        out[:, 3, 3] = 1.0
        block = max(1, min(n, _BATCH_BLOCK))
        work = np.empty((7, 3, block))
        for start in range(0, n, block):
            stop = min(start + block, n)
            _compose_block(self, self._variables(qs[start:stop].T), out[start:stop],
                           work[:, :, :stop - start])
        return out if self._tool_is_identity else out @ self._tool

    def frames_batch(self, configurations):
        """
        Return every D-H frame for each row of an N x dof array, N x (dof+1) x 4 x 4 (m).

        Entry [k, i] is frame i of configuration k, as frames() gives it; vectorised over N.
        """
        qs = self._as_configurations(configurations)
        n = qs.shape[0]
        frames = np.zeros((n, self.dof + 1, 4, 4))
        frames[:, :, 3, 3] = 1.0
        _compose_block(self, self._variables(qs.T), np.zeros((n, 4, 4)), np.empty((7, 3, n)),
                       frames)
        return frames


# ---------------------------------------------------------------------- the chain, one pose
def _compose_chain(robot, q, record):
    """
    Return frame n, base * A1 ... An at the joint values ``q`` (a list), as a 4x4 ndarray.

    Plain floats throughout: the running frame is twelve scalars, the world coordinates of
    its axes x, y, z (the readout's n, o, a) and of its origin p (P), in m. With ``record``
    a list, every frame from 0 to n is appended to it as those twelve numbers (x, y, z, p).
    """
    (x0, y0, z0, p0), (x1, y1, z1, p1), (x2, y2, z2, p2) = robot._base_rows
    standard = robot._convention == STANDARD
    if record is not None:
        record.append((x0, x1, x2, y0, y1, y2, z0, z1, z2, p0, p1, p2))
    for (revolute, theta, d, a, cos_alpha, sin_alpha, offset), value in zip(robot._links, q):
        if revolute:
            theta = value + offset
        else:
            d = value + offset
        if not standard:  # Rx(alpha) Tx(a) first
            y0, y1, y2, z0, z1, z2 = (
                cos_alpha * y0 + sin_alpha * z0, cos_alpha * y1 + sin_alpha * z1,
                cos_alpha * y2 + sin_alpha * z2, cos_alpha * z0 - sin_alpha * y0,
                cos_alpha * z1 - sin_alpha * y1, cos_alpha * z2 - sin_alpha * y2)
            p0 += a * x0
            p1 += a * x1
            p2 += a * x2
        cos_theta, sin_theta = cos(theta), sin(theta)
        x0, x1, x2, y0, y1, y2 = (
            cos_theta * x0 + sin_theta * y0, cos_theta * x1 + sin_theta * y1,
            cos_theta * x2 + sin_theta * y2, cos_theta * y0 - sin_theta * x0,
            cos_theta * y1 - sin_theta * x1, cos_theta * y2 - sin_theta * x2)
        p0 += d * z0
        p1 += d * z1
        p2 += d * z2
        if standard:  # Tx(a) Rx(alpha) last
            y0, y1, y2, z0, z1, z2 = (
                cos_alpha * y0 + sin_alpha * z0, cos_alpha * y1 + sin_alpha * z1,
                cos_alpha * y2 + sin_alpha * z2, cos_alpha * z0 - sin_alpha * y0,
                cos_alpha * z1 - sin_alpha * y1, cos_alpha * z2 - sin_alpha * y2)
            p0 += a * x0
            p1 += a * x1
            p2 += a * x2
        if record is not None:
            record.append((x0, x1, x2, y0, y1, y2, z0, z1, z2, p0, p1, p2))
    return np.array(((x0, y0, z0, p0), (x1, y1, z1, p1), (x2, y2, z2, p2),
                     (0.0, 0.0, 0.0, 1.0)))


def _jacobian_columns(links, axes, tool_point):
    """
    Return the 6 x dof geometric Jacobian, world frame, of joints turning about ``axes``.

    ``axes``: per joint the frame (as _compose_chain records it) whose z is the joint's
    axis and whose origin is on it; ``tool_point``: the tool's origin in the world (m).
    A revolute column is (z x (tool - origin), z), a prismatic one (z, 0).
    """
    e0, e1, e2 = tool_point
    columns = []
    for (revolute, *_), (_, _, _, _, _, _, z0, z1, z2, o0, o1, o2) in zip(links, axes):
        if revolute:
            r0, r1, r2 = e0 - o0, e1 - o1, e2 - o2
            columns.append((z1 * r2 - z2 * r1, z2 * r0 - z0 * r2, z0 * r1 - z1 * r0,
                            z0, z1, z2))
        else:
            columns.append((z0, z1, z2, 0.0, 0.0, 0.0))
    return np.array(columns).T


# ---------------------------------------------------------------------- the chain, in batches
def _compose_block(robot, qs_t, out, work, frames=None):
    """
    Write base * A1 ... An into ``out`` (B x 4 x 4) for the D-H variables ``qs_t`` (dof x B).

    ``work`` is scratch of shape (7, 3, B). The running frame is kept as four 3 x B
    arrays, axes x, y, z and origin p (m), updated in place. With ``frames``
    (B x (dof+1) x 4 x 4), every frame from 0 to n is written there too.
    """
    x, y, z, p, t1, t2 = work[0], work[1], work[2], work[3], work[4], work[5]
    for k, column in enumerate((x, y, z, p)):
        column[...] = robot._base[:3, k, None]
        if frames is not None:
            frames[:, 0, :3, k] = column.T
    cos_theta, sin_theta = work[6, 0], work[6, 1]
    standard = robot._convention == STANDARD
    for i, (revolute, theta, d, a, cos_alpha, sin_alpha, _) in enumerate(robot._links):
        if not standard:
            _twist_and_offset(x, y, z, p, t1, t2, a, cos_alpha, sin_alpha)
        if revolute:
            np.cos(qs_t[i], out=cos_theta)
            np.sin(qs_t[i], out=sin_theta)
            _rotate_about_z(x, y, cos_theta, sin_theta, t1, t2)
            if d != 0.0:
                np.multiply(z, d, out=t1)
                p += t1
        else:
            if theta != 0.0:
                _rotate_about_z(x, y, cos(theta), sin(theta), t1, t2)
            np.multiply(z, qs_t[i], out=t1)
            p += t1
        if standard:
            _twist_and_offset(x, y, z, p, t1, t2, a, cos_alpha, sin_alpha)
        if frames is not None:
            for k, column in enumerate((x, y, z, p)):
                frames[:, i + 1, :3, k] = column.T
    for k, column in enumerate((x, y, z, p)):
        out[:, :3, k] = column.T


def _rotate_about_z(x, y, cos_theta, sin_theta, t1, t2):
    """Apply Rz(theta) in place to the axes x, y (3 x B); t1, t2 are scratch."""
    np.multiply(x, sin_theta, out=t1)
    np.multiply(y, sin_theta, out=t2)
    x *= cos_theta
    x += t2
    y *= cos_theta
    y -= t1


def _twist_and_offset(x, y, z, p, t1, t2, a, cos_alpha, sin_alpha):
    """Apply Tx(a) Rx(alpha) in place to the running frame (x, y, z, p); t1, t2 are scratch."""
    if (cos_alpha, sin_alpha) != (1.0, 0.0):
        np.multiply(y, sin_alpha, out=t1)
        np.multiply(z, sin_alpha, out=t2)
        y *= cos_alpha
        y += t2
        z *= cos_alpha
        z -= t1
    if a != 0.0:
        np.multiply(x, a, out=t1)
        p += t1


__all__ = ['JOINT_TYPES', 'MODIFIED', 'PRISMATIC', 'repeated_names', 'REVOLUTE', 'Robot',
           'SMALLEST_NORMAL', 'STANDARD', 'TABLE_FIELDS']

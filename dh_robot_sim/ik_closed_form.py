"""
Every inverse-kinematics solution of a 6R arm in closed form, branch by branch.

Two families of six-joint arm, recognised from the D-H table itself (either convention,
joint offsets, base and tool included):

- a **spherical wrist**: the axes of joints 4, 5 and 6 meet in a point, the wrist centre;
  the axes of joints 1 and 2 meet (the shoulder), and joint 3 is revolute (an elbow: the
  Puma 560) or prismatic (the Stanford arm);
- **three parallel axes**: joints 2, 3 and 4 turn about parallel axes, and the axes of
  joints 5 and 6 meet (the Universal Robots arms).

The table is read as a product of exponentials: at q = 0 each joint's axis is a line in
the world, direction h and a point r on it, and the tool's pose is M. A configuration
turns joint i by q_i about its line (or slides it along h_i), so the pose splits into
the Paden-Kahan subproblems: an angle that turns one vector onto another, an angle that
gives a dot product, a distance or two axes at once. Each has at most two roots, one per
branch: the shoulder (left or right), the elbow (up or down) and the wrist (flip or not),
at most eight solutions, each exact to rounding. A root pair that merges is a singular
pose (the wrist straight, the shoulder over the base, the elbow straight): one
representative solution, its branch marked degenerate. Never imports rclpy.
"""

from dataclasses import dataclass
from functools import lru_cache
from itertools import product
import math
from math import acos, atan2, cos, hypot, sin, sqrt
import weakref

import numpy as np

from .kinematics import STANDARD

SPHERICAL_WRIST = 'spherical wrist'
THREE_PARALLEL = 'three parallel axes'
SHOULDER, ELBOW, WRIST = 'shoulder', 'elbow', 'wrist'
# |cos| or |sin| beyond 1 by at most this is rounding: the root pair merges at the boundary
_SLACK = 1e-13
# two roots closer than twice this (rad) are one: the pose is singular for that branch
_MERGE = 1e-8
_STRAIGHT = 1e-9  # sin of the angle between two axes below which they are aligned
_STRUCTURE = 1e-12  # relative to the arm's size: axes this close meet or are parallel
_LIMIT_SLACK = 1e-12  # rad / m: a solution this far past a limit lies on it
_CHECKS = 4  # random configurations that each recognised structure must solve back
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, slots=True)
class Branch:
    """
    Which of the arm's solutions a configuration is, in the toolbox's words.

    shoulder: 'left' or 'right'; elbow: 'up' or 'down' (None for a prismatic joint 3);
    wrist: 'flip' or 'noflip'; degenerate: the parts ('shoulder', 'elbow', 'wrist') whose
    two solutions merge at this pose, so that this is one representative of them.
    """

    shoulder: str
    elbow: str
    wrist: str
    degenerate: frozenset = frozenset()

    @property
    def config(self):
        """Return the toolbox's configuration letters, as ``ikine_a`` takes them ('lun')."""
        return (self.shoulder[0] + (self.elbow[0] if self.elbow else '')
                + self.wrist[0])

    def __str__(self):
        """Return the branch in words: 'left, up, noflip', then what is degenerate."""
        words = ', '.join(w for w in (self.shoulder, self.elbow, self.wrist) if w)
        if self.degenerate:
            words += ' (degenerate: ' + ', '.join(
                part for part in (SHOULDER, ELBOW, WRIST) if part in self.degenerate) + ')'
        return words


@lru_cache(maxsize=None)
def _branch(shoulder, elbow, wrist, degenerate):
    """Return the one Branch of these words (shared: at most a few dozen exist)."""
    return Branch('right' if shoulder else 'left',
                  None if elbow is None else ('up' if elbow else 'down'),
                  'noflip' if wrist else 'flip', frozenset(degenerate))


class Solutions:
    """
    Every solution of one pose inside the joint limits, and why there are none.

    A sequence: ``len``, indexing and iteration give (q, Branch) pairs. ``q``: N x dof
    (rad / m), one row per solution, each inside the limits; a revolute joint's other
    turns of 2 pi that fit the limits are rows of their own. ``branches``: the Branch of
    each row. ``found``: the solutions before the limits (whole turns not counted).
    ``distance``: 0 when the arm reaches the pose, limits aside; else how far (m) the
    target lies from the positions the arm gives its tool at that orientation, by the
    first constraint that fails. ``reason``: '' with solutions, else why there are none.
    ``family``: SPHERICAL_WRIST or THREE_PARALLEL.
    """

    __slots__ = ('q', '_rows', '_kinds', 'found', 'distance', 'reason', 'family')

    def __init__(self, q, rows, kinds, found, distance, reason, family):
        q.flags.writeable = False
        self.q, self._rows, self._kinds = q, rows, kinds
        self.found, self.distance, self.reason, self.family = found, distance, reason, family

    @property
    def branches(self):
        """Return the Branch of each row of ``q``, as a tuple."""
        return tuple(self._kinds[i] for i in self._rows)

    def __len__(self):
        """Return how many solutions lie inside the limits."""
        return len(self._rows)

    def __getitem__(self, index):
        """Return solution ``index`` as (q (rad / m), its Branch)."""
        return self.q[index], self._kinds[self._rows[index]]

    def __iter__(self):
        """Yield each solution as (q, Branch), in row order."""
        for k, row in enumerate(self._rows):
            yield self.q[k], self._kinds[row]

    def __repr__(self):
        """Return the count, the family and the reason in one line."""
        tail = f', {self.reason}' if self.reason else ''
        return f'Solutions({len(self)} inside the limits of {self.found}, {self.family}{tail})'


# ------------------------------------------------------------------ vectors as tuples
def _dot(u, v):
    """Return u . v of two 3-tuples."""
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(u, v):
    """Return u x v of two 3-tuples."""
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _sub(u, v):
    """Return u - v of two 3-tuples."""
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def _rotate(k, c, s, v):
    """Return v turned about the unit axis k by the angle of cosine c, sine s (Rodrigues)."""
    k0, k1, k2 = k
    v0, v1, v2 = v
    f = (k0 * v0 + k1 * v1 + k2 * v2) * (1.0 - c)
    return (v0 * c + (k1 * v2 - k2 * v1) * s + k0 * f,
            v1 * c + (k2 * v0 - k0 * v2) * s + k1 * f,
            v2 * c + (k0 * v1 - k1 * v0) * s + k2 * f)


def _angle(k, p, q):
    """
    Return the angle (rad) about the unit axis k that turns p's direction onto q's.

    Both are first projected onto the plane normal to k, so that vectors almost along k
    (a wrist nearly straight) keep their precision.
    """
    k0, k1, k2 = k
    kp, kq = k0 * p[0] + k1 * p[1] + k2 * p[2], k0 * q[0] + k1 * q[1] + k2 * q[2]
    p0, p1, p2 = p[0] - kp * k0, p[1] - kp * k1, p[2] - kp * k2
    q0, q1, q2 = q[0] - kq * k0, q[1] - kq * k1, q[2] - kq * k2
    return atan2(k0 * (p1 * q2 - p2 * q1) + k1 * (p2 * q0 - p0 * q2) + k2 * (p0 * q1 - p1 * q0),
                 p0 * q0 + p1 * q1 + p2 * q2)


def _roots(a, b, value):
    """
    Return (angles, merged, excess): where a cos t + b sin t equals ``value``.

    angles: 0, 1 or 2 (rad); merged: the two roots are one, ``value`` at an end of the
    range; excess: how far ``value`` lies outside [-hypot(a, b), hypot(a, b)] (0.0 inside).
    """
    amplitude = hypot(a, b)
    ratio = value / amplitude if amplitude > 0.0 else math.inf
    if abs(ratio) > 1.0 + _SLACK:
        return (), False, abs(value) - amplitude
    centre = atan2(b, a)
    half = acos(1.0 if ratio > 1.0 else -1.0 if ratio < -1.0 else ratio)
    if half < _MERGE or math.pi - half < _MERGE:
        return (centre + (0.0 if ratio > 0.0 else math.pi),), True, 0.0
    return (centre + half, centre - half), False, 0.0


class _Harmonic:
    """
    k . rot(axis, t) p for constant vectors, a function of the angle t (rad).

    It is A cos t + B sin t + E with A = k . p_perp, B = k . (axis x p) and E = (k . axis)
    (axis . p): the subproblem of a dot product, and of a distance, |rot(axis, t) p - k|.
    With k and p unit vectors perpendicular to the axis (a wrist of right angles), it is
    cos(t + t0), t0 the angle from k to p about the axis, and ``towards`` solves it to
    full precision beside its ends too.
    """

    __slots__ = ('a', 'b', 'offset', 'k', 'right', 'start')

    def __init__(self, axis, p, k):
        along = _dot(axis, p)
        perpendicular = tuple(p[i] - along * axis[i] for i in range(3))
        self.a, self.b = _dot(k, perpendicular), _dot(k, _cross(axis, p))
        self.offset = _dot(k, axis) * along
        self.k = k
        self.right = max(abs(_dot(k, axis)), abs(along), abs(_dot(k, k) - 1.0),
                         abs(_dot(p, p) - 1.0)) < _STRAIGHT * 1e-4
        self.start = atan2(self.b, self.a)

    def roots(self, value):
        """Return _roots of the function equal to ``value``: (angles, merged, excess)."""
        return _roots(self.a, self.b, value - self.offset)

    def towards(self, y):
        """
        Return (angles, merged) where the function equals k . y, for a unit vector y.

        For a right-angled wrist the angle between k and y comes from atan2 of their
        cross and dot products, exact beside the ends of the range where acos is not;
        the two roots merge only when they are one to rounding.
        """
        if not self.right:
            angles, merged, _ = self.roots(_dot(self.k, y))
            return angles, merged
        k = self.k
        normal = _cross(k, y)
        between = atan2(sqrt(_dot(normal, normal)), _dot(k, y))
        if between < _STRAIGHT * 1e-4:
            return (self.start,), True
        if math.pi - between < _STRAIGHT * 1e-4:
            return (self.start + math.pi,), True
        return (self.start + between, self.start - between), False

    def span(self):
        """Return (least, greatest) of the function over all angles."""
        amplitude = hypot(self.a, self.b)
        return self.offset - amplitude, self.offset + amplitude


def _unit_normal(h):
    """Return a unit vector perpendicular to the unit vector ``h``."""
    other = (1.0, 0.0, 0.0) if abs(h[0]) < 0.9 else (0.0, 1.0, 0.0)
    n = _cross(h, other)
    norm = sqrt(_dot(n, n))
    return (n[0] / norm, n[1] / norm, n[2] / norm)


def _vector(array):
    """Return a 3-vector as a tuple of floats."""
    return tuple(float(v) for v in array)


# ------------------------------------------------------------------ the table as axes
def joint_axes(robot):
    """
    Return (h, r, M) of ``robot`` at q = 0, in the world frame.

    h: dof x 3, the unit direction of each joint's axis (its z, along which a prismatic
    joint slides); r: dof x 3, a point of each axis (m); M: the 4x4 tool pose at q = 0.
    Standard D-H joint i turns about z of frame i-1, modified D-H about z of frame i.
    """
    zero = np.zeros(robot.dof)
    frames = robot.frames(zero)
    axes = frames[:-1] if robot.convention == STANDARD else frames[1:]
    return axes[:, :3, 2].copy(), axes[:, :3, 3].copy(), robot.fk(zero)


def _meeting_point(h, r, tolerance):
    """
    Return the point (m) where the lines through r[i] along h[i] all meet, or None.

    None when two consecutive ones are parallel (the first and the last of three may be
    one line: a wrist straight at q = 0), or when the point nearest them all lies farther
    than ``tolerance`` (m) from one.
    """
    if any(np.linalg.norm(np.cross(a, b)) < _STRAIGHT for a, b in zip(h, h[1:])):
        return None
    projections = [np.eye(3) - np.outer(k, k) for k in h]
    point = np.linalg.solve(sum(projections), sum(p @ x for p, x in zip(projections, r)))
    if max(np.linalg.norm(p @ (point - x)) for p, x in zip(projections, r)) > tolerance:
        return None
    return point


def _parallel(h, i, j):
    """Return +1 or -1 when axes i and j are parallel (the same or opposite), else 0."""
    if np.linalg.norm(np.cross(h[i], h[j])) >= _STRAIGHT:
        return 0
    return 1 if h[i] @ h[j] > 0.0 else -1


class _Wrist:
    """
    What the solvers share: the tool seen from the wrist point, and the joint limits.

    ``w``: a point of the axes of joints 5 and 6 (m, world, q = 0); at any q the tool
    pose (R, p) puts that point at p - R k and turns h6 to R g6, v6 (a unit vector
    perpendicular to h6) to R gv.
    """

    def __init__(self, robot, h, w, tool):
        rotation = tool[:3, :3]
        self.k = _vector(rotation.T @ (tool[:3, 3] - w))
        self.h4, self.h5, self.h6 = (_vector(v) for v in h[3:6])
        self.v6 = _unit_normal(self.h6)
        self.g6 = _vector(rotation.T @ h[5])
        self.gv = _vector(rotation.T @ np.array(self.v6))
        self.r56 = _Harmonic(self.h5, self.h6, self.h4)
        self.lower, self.upper = robot.lower.copy(), robot.upper.copy()
        self.revolute = robot.is_revolute.copy()
        spans = np.where(self.revolute, self.upper - self.lower, 0.0)
        # (lower, upper, revolute, whether another turn can fit) of each joint
        self._limits = tuple(zip(self.lower.tolist(), self.upper.tolist(),
                                 self.revolute.tolist(),
                                 (spans + 2.0 * _LIMIT_SLACK >= _TWO_PI).tolist()))

    def pose_vectors(self, rows):
        """Return (wrist point, R g6, R gv) of the target's rows: world frame, m and unit."""
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = rows[:3]
        k0, k1, k2 = self.k
        g0, g1, g2 = self.g6
        u0, u1, u2 = self.gv
        return ((px - r00 * k0 - r01 * k1 - r02 * k2, py - r10 * k0 - r11 * k1 - r12 * k2,
                 pz - r20 * k0 - r21 * k1 - r22 * k2),
                (r00 * g0 + r01 * g1 + r02 * g2, r10 * g0 + r11 * g1 + r12 * g2,
                 r20 * g0 + r21 * g1 + r22 * g2),
                (r00 * u0 + r01 * u1 + r02 * u2, r10 * u0 + r11 * u1 + r12 * u2,
                 r20 * u0 + r21 * u1 + r22 * u2))

    def inside(self, base):
        """
        Return (q, rows): the solutions ``base`` (M x dof) inside the limits, whole turns too.

        Each revolute joint is first turned to its lowest value not below its lower limit,
        then by every further turn that fits, the last joint's turns first; q is N x dof
        (rad / m), rows the index in ``base`` of each. In plain Python: for the few
        solutions of one pose, numpy's cost per call is most of the time.
        """
        kept, rows = [], []
        for index, solution in enumerate(base):
            row, options = [], None
            for joint, (value, (low, high, revolute, turns)) in enumerate(
                    zip(solution, self._limits)):
                if revolute:
                    value = low + (value - low + _LIMIT_SLACK) % _TWO_PI - _LIMIT_SLACK
                elif value < low - _LIMIT_SLACK:
                    break
                if value > high + _LIMIT_SLACK:
                    break
                row.append(low if value < low else high if value > high else value)
                if turns and value + _TWO_PI <= high + _LIMIT_SLACK:  # another turn fits
                    options = options or {}
                    options[joint] = [min(value + turn * _TWO_PI, high) for turn in range(
                        1, int((high + _LIMIT_SLACK - value) // _TWO_PI) + 1)]
            else:
                if options is None:
                    kept.append(row)
                    rows.append(index)
                    continue
                choices = [[v] + options.get(j, []) for j, v in enumerate(row)]
                for combination in product(*choices):
                    kept.append(combination)
                    rows.append(index)
        if not kept:
            return np.empty((0, len(self._limits))), np.empty(0, dtype=np.intp)
        return np.array(kept, dtype=float), np.array(rows, dtype=np.intp)

    def orient(self, back6, backv):
        """
        Return the wrist's solutions, each (q4, q5, q6, noflip, degenerate), rad.

        ``back6``, ``backv``: R g6 and R gv seen from the frame of joint 4 (the first three
        joints undone), that is where joints 4 to 6 must turn h6 and v6. The wrist flips
        with the sign of det(h4, h5, rot(h5, q5) h6); straight (joints 4 and 6 aligned) it
        is degenerate, and q4 = 0 stands for every q4 + t, q6 - t.
        """
        h4, h5, h6, v6 = self.h4, self.h5, self.h6, self.v6
        roots, merged = self.r56.towards(back6)
        answers = []
        for q5 in roots:
            c5, s5, turned6, sine = _wrist_at(h4, h5, h6, q5)
            if sine < _STRAIGHT * 1e-4:
                q4 = 0.0
                target_v = _rotate(h5, c5, -s5, backv)
            else:
                q4 = _angle(h4, turned6, back6)
                target_v = _rotate(h5, c5, -s5, _rotate(h4, cos(q4), -sin(q4), backv))
            noflip = _dot(h4, _cross(h5, turned6)) >= 0.0
            answers.append((q4, q5, _angle(h6, v6, target_v), noflip, merged or sine < _STRAIGHT))
            if self.r56.right and len(roots) == 2:
                # the other root is the same wrist turned half a turn about h4 and h6
                q6 = answers[0][2]
                answers.append((q4 + math.pi, roots[1], q6 + math.pi, not noflip,
                                sine < _STRAIGHT))
                break
        return answers


def _wrist_at(axis, h5, h6, q5):
    """
    Return (cos q5, sin q5, h6 turned by q5 about h5, |axis x that|) of a wrist at q5.

    The last is the sine of the angle between ``axis`` and the turned h6: near 0, the
    wrist is straight.
    """
    c5, s5 = cos(q5), sin(q5)
    turned = _rotate(h5, c5, s5, h6)
    straight = _cross(axis, turned)
    return c5, s5, turned, sqrt(_dot(straight, straight))


def _undo(h, q, u, v):
    """Return R3^T R2^T R1^T applied to ``u`` and ``v``: each turned by -q[i] about h[i]."""
    for k, angle in zip(h, q):
        c, s = cos(angle), -sin(angle)
        u, v = _rotate(k, c, s, u), _rotate(k, c, s, v)
    return u, v


class _SphericalWrist(_Wrist):
    """
    The closed form of an arm whose joints 4-6 meet at a wrist centre, 1 and 2 at a shoulder.

    The wrist centre's distance from the shoulder gives joint 3 (an elbow: up or down,
    or a slide), the two shoulder axes then carry it to its place (left or right), and
    the wrist turns the tool (flip or not).
    """

    family = SPHERICAL_WRIST

    def __init__(self, robot, h, r, tool, shoulder, centre):
        super().__init__(robot, h, centre, tool)
        self.h1, self.h2, self.h3 = (_vector(v) for v in h[:3])
        self.c = _vector(shoulder)
        self.prismatic = not robot.is_revolute[2]
        self.cosine = _dot(self.h1, self.h2)
        self.normal = _cross(self.h1, self.h2)
        self.sine2 = _dot(self.normal, self.normal)
        w, c, r3 = centre, shoulder, r[2]
        if self.prismatic:
            self.reach = _vector(w - c)
            self.along = _dot(self.h3, self.reach)
            self.reach2 = _dot(self.reach, self.reach)
        else:
            self.elbow = _Harmonic(self.h3, _vector(w - r3), _vector(c - r3))
            self.span2 = float((w - r3) @ (w - r3) + (c - r3) @ (c - r3))
            along = float(self.h3 @ (w - r3))
            self.fixed = _vector(r3 - c + along * h[2])
            self.swing = _vector(w - r3 - along * h[2])
            self.swung = _cross(self.h3, self.swing)
            self.upper_arm = _vector(r3 - c)

    def degenerate(self):
        """Return whether the structure fails the closed form: joint 3 cannot move the wrist."""
        return not self.prismatic and hypot(self.elbow.a, self.elbow.b) < _STRUCTURE

    def elbows(self, distance2):
        """
        Return (solutions, excess) for joint 3 from the squared distance (m^2) of the wrist.

        solutions: (q3 (rad / m), v, merged) with v the wrist centre seen from the
        shoulder once joints 1 and 2 are undone; excess: how far (m) the wrist centre lies
        outside the distances joint 3 reaches.
        """
        if self.prismatic:
            root2 = self.along ** 2 - self.reach2 + distance2
            if root2 < -_SLACK * (self.reach2 + distance2):
                return (), sqrt(self.reach2 - self.along ** 2) - sqrt(distance2)
            root = sqrt(max(root2, 0.0))
            merged = root < _MERGE * sqrt(distance2)
            slides = (-self.along,) if merged else (-self.along + root, -self.along - root)
            return [(q3, tuple(self.reach[i] + q3 * self.h3[i] for i in range(3)), merged)
                    for q3 in slides], 0.0
        roots, merged, _ = self.elbow.roots(0.5 * (self.span2 - distance2))
        if not roots:
            least, greatest = self.elbow.span()
            near = sqrt(max(self.span2 - 2.0 * greatest, 0.0))
            far = sqrt(max(self.span2 - 2.0 * least, 0.0))
            return (), max(sqrt(distance2) - far, near - sqrt(distance2))
        answers = []
        for q3 in roots:
            c3, s3 = cos(q3), sin(q3)
            answers.append((q3, tuple(self.fixed[i] + c3 * self.swing[i] + s3 * self.swung[i]
                                      for i in range(3)), merged))
        return answers, 0.0

    def shoulders(self, x, distance2, v):
        """
        Return (solutions, excess) for joints 1 and 2 carrying ``v`` onto ``x`` (m, world).

        The two axes meet at the shoulder: rot(h1, q1)^T x = rot(h2, q2) v = z, and z lies
        where the circle of x about h1 meets that of v about h2. solutions: (q1, q2,
        right, merged), right when (h1 x h2) . z >= 0, the wrist centre on that side of
        the shoulder; excess: how far (m) the two circles miss each other.
        """
        h1, h2, cosine, normal = self.h1, self.h2, self.cosine, self.normal
        along1, along2 = _dot(h1, x), _dot(h2, v)
        alpha = (along1 - cosine * along2) / self.sine2
        beta = (along2 - cosine * along1) / self.sine2
        inplane2 = alpha * alpha + beta * beta + 2.0 * alpha * beta * cosine
        gamma2 = (distance2 - inplane2) / self.sine2
        if gamma2 < -_SLACK * distance2:
            return (), sqrt(inplane2) - sqrt(distance2)
        gamma = sqrt(max(gamma2, 0.0))
        merged = gamma * sqrt(self.sine2) < _MERGE * sqrt(distance2)
        answers = []
        for side in ((1.0,) if merged else (1.0, -1.0)):
            z = tuple(alpha * h1[i] + beta * h2[i] + side * gamma * normal[i] for i in range(3))
            answers.append((_angle(h1, z, x), _angle(h2, v, z), side > 0.0, merged))
        return answers, 0.0

    def elbow_up(self, q2, v):
        """
        Return whether the elbow is up: on the side of the shoulder-wrist line that h1 points.

        In the frame of joints 1 and 2 undone: the upper arm r3 - c and the up direction
        rot(h2, -q2) h1, both measured across the line v, in the plane of joint 3.
        """
        across = _cross(self.h3, v)
        up = _rotate(self.h2, cos(q2), -sin(q2), self.h1)
        return _dot(up, across) * _dot(self.upper_arm, across) >= 0.0

    def solve(self, rows):
        """
        Return (base solutions, branch keys, distance, reason) of the target's rows.

        Each base solution is a tuple of six joint values (rad / m) as the subproblems
        give them, limits aside; each key (right, up, noflip, degenerate parts).
        """
        centre, turned6, turnedv = self.pose_vectors(rows)
        x = _sub(centre, self.c)
        distance2 = _dot(x, x)
        elbows, excess = self.elbows(distance2)
        if not elbows:
            return [], [], excess, f'out of reach: the wrist centre is {excess:.3g} m beyond ' \
                                   'the elbow'
        solutions, keys, missed = [], [], math.inf
        h = (self.h1, self.h2, self.h3)
        for q3, v, elbow_merged in elbows:
            shoulders, excess = self.shoulders(x, distance2, v)
            missed = min(missed, excess) if not shoulders else missed
            for q1, q2, right, shoulder_merged in shoulders:
                arm = (q1, q2, 0.0 if self.prismatic else q3)
                up = None if self.prismatic else self.elbow_up(q2, v)
                for q4, q5, q6, noflip, straight in self.orient(*_undo(h, arm, turned6,
                                                                       turnedv)):
                    solutions.append((q1, q2, q3, q4, q5, q6))
                    keys.append((right, up, noflip, _parts(shoulder_merged, elbow_merged,
                                                           straight)))
        return _answer(solutions, keys, missed, 'the wrist centre is {:.3g} m from where the '
                       'shoulder can carry it')


def _answer(solutions, keys, missed, missed_words):
    """
    Return (solutions, keys, distance, reason) of a solve: the solutions, or why none.

    ``missed``: how far (m) the nearest miss of the position was, inf for none;
    ``missed_words``: its reason, with ``{}`` for that distance.
    """
    if solutions:
        return solutions, keys, 0.0, ''
    if missed < math.inf:
        return [], [], missed, 'out of reach: ' + missed_words.format(missed)
    return [], [], 0.0, 'out of reach: the wrist cannot turn the tool to this orientation'


def _parts(shoulder, elbow, wrist):
    """Return the names of the degenerate parts, as a tuple in arm order."""
    return tuple(part for part, flag in ((SHOULDER, shoulder), (ELBOW, elbow), (WRIST, wrist))
                 if flag)


class _ThreeParallel(_Wrist):
    """
    The closed form of an arm whose joints 2-4 turn about parallel axes, 5 and 6 meet.

    Turns about the parallel axes keep the wrist point's height along them, which gives
    joint 1 (the shoulder left or right); the tool's h6 along them gives joint 5 (the wrist
    flip); the sum q2 + q3 + q4 and joint 6 follow, then the planar two-link arm of joints
    2 and 3 (the elbow up or down).
    """

    family = THREE_PARALLEL

    def __init__(self, robot, h, r, tool, signs, centre):
        super().__init__(robot, h, centre, tool)
        self.h1, self.h = _vector(h[0]), _vector(h[1])
        self.signs = signs
        self.r1 = _vector(r[0])
        self.height = float(h[1] @ (centre - r[0]))
        self.across1 = _cross(self.h1, self.h)
        self.tilt = math.sqrt(max(1.0 - float(h[0] @ h[1]) ** 2, 0.0))
        self.lift = _Harmonic(self.h5, self.h6, self.h)
        self.first = _vector(r[1] - r[0])
        self.forearm = _vector(r[3] - r[2])
        self.upper_arm = _vector(r[2] - r[1])
        self.hand = _vector(centre - r[3])
        self.elbow = _Harmonic(self.h, self.forearm, _vector(r[1] - r[2]))
        self.span2 = _dot(self.forearm, self.forearm) + _dot(self.upper_arm, self.upper_arm)

    def degenerate(self):
        """Return whether the structure fails the closed form: a subproblem never moves."""
        return (self.tilt < _STRAIGHT or hypot(self.lift.a, self.lift.b) < _STRAIGHT
                or hypot(self.elbow.a, self.elbow.b) < _STRUCTURE)

    def shoulders(self, x):
        """
        Return (solutions, excess) for joint 1 from the wrist point ``x`` seen from r1 (m).

        h . rot(h1, -q1) x must be the wrist point's height along h at q = 0; solutions:
        (q1, x seen from joint 1 undone, right, merged), right when (h1 x h) . that >= 0;
        excess: how far (m) the wrist point lies inside the cylinder it cannot enter.
        """
        h1, h = self.h1, self.h
        along = _dot(h1, x)
        perpendicular = tuple(x[i] - along * h1[i] for i in range(3))
        value = self.height - _dot(h, h1) * along
        roots, merged, excess = _roots(_dot(h, perpendicular), _dot(h, _cross(h1, x)), value)
        answers = []
        for angle in roots:
            seen = _rotate(h1, cos(angle), sin(angle), x)
            answers.append((-angle, seen, _dot(self.across1, seen) >= 0.0, merged))
        return answers, excess / self.tilt

    def elbows(self, u):
        """
        Return (solutions, excess) of the planar arm of joints 2 and 3 reaching ``u`` (m).

        solutions: (t2, t3, up, merged), the turns about h (rad); up when the elbow lies on
        the side of the line to the wrist that h1 points; excess: how far (m) ``u`` lies
        outside the reach of the two links.
        """
        distance2 = _dot(u, u)
        roots, merged, _ = self.elbow.roots(0.5 * (self.span2 - distance2))
        if not roots:
            least, greatest = self.elbow.span()
            near = sqrt(max(self.span2 - 2.0 * greatest, 0.0))
            far = sqrt(max(self.span2 - 2.0 * least, 0.0))
            return (), max(sqrt(distance2) - far, near - sqrt(distance2))
        h = self.h
        across = _cross(h, u)
        answers = []
        for t3 in roots:
            elbow = tuple(self.upper_arm[i] + v for i, v in
                          enumerate(_rotate(h, cos(t3), sin(t3), self.forearm)))
            t2 = _angle(h, elbow, u)
            upper = _rotate(h, cos(t2), sin(t2), self.upper_arm)
            answers.append((t2, t3, _dot(self.h1, across) * _dot(upper, across) >= 0.0,
                            merged))
        return answers, 0.0

    def orient(self, seen6, seenv):
        """
        Return the wrist's solutions, each (t234, q5, q6, noflip, degenerate), rad.

        t234: q2 + q3 + q4 as one turn about h. ``seen6``, ``seenv``: R g6 and R gv with
        joint 1 undone. Straight (h6 along h) the wrist is degenerate, and q6 = 0 stands for
        every q6 + t with t234 less t.
        """
        h, h5, h6, v6 = self.h, self.h5, self.h6, self.v6
        roots, merged = self.lift.towards(seen6)
        answers = []
        for q5 in roots:
            c5, s5, turned, sine = _wrist_at(h, h5, h6, q5)
            if sine < _STRAIGHT * 1e-4:
                t234 = _angle(h, _rotate(h5, c5, s5, v6), seenv)
            else:
                t234 = _angle(h, turned, seen6)
            q6 = _angle(h6, v6, _rotate(h5, c5, -s5, _rotate(h, cos(t234), -sin(t234), seenv)))
            noflip = _dot(self.h4, _cross(h5, turned)) >= 0.0
            answers.append((t234, q5, q6, noflip, merged or sine < _STRAIGHT))
            if self.lift.right and len(roots) == 2:
                # the other root is the same wrist turned half a turn about h and h6
                answers.append((t234 + math.pi, roots[1], q6 + math.pi, not noflip,
                                sine < _STRAIGHT))
                break
        return answers

    def solve(self, rows):
        """
        Return (base solutions, branch keys, distance, reason) of the target's rows.

        As _SphericalWrist.solve: six joint values per solution (rad), limits aside.
        """
        centre, turned6, turnedv = self.pose_vectors(rows)
        shoulders, excess = self.shoulders(_sub(centre, self.r1))
        if not shoulders:
            return [], [], excess, f'out of reach: the wrist point is {excess:.3g} m too ' \
                                   'near the axis of joint 1'
        h1, (s3, s4) = self.h1, self.signs
        solutions, keys, missed = [], [], math.inf
        for q1, seen, right, shoulder_merged in shoulders:
            c1, s1 = cos(q1), sin(q1)
            for t234, q5, q6, noflip, straight in self.orient(
                    _rotate(h1, c1, -s1, turned6), _rotate(h1, c1, -s1, turnedv)):
                hand = _rotate(self.h, cos(t234), sin(t234), self.hand)
                u = (seen[0] - self.first[0] - hand[0], seen[1] - self.first[1] - hand[1],
                     seen[2] - self.first[2] - hand[2])
                elbows, excess = self.elbows(u)
                missed = min(missed, excess) if not elbows else missed
                for t2, t3, up, elbow_merged in elbows:
                    solutions.append((q1, t2, s3 * t3, s4 * (t234 - t2 - t3), q5, q6))
                    keys.append((right, up, noflip, _parts(shoulder_merged, elbow_merged,
                                                           straight)))
        return _answer(solutions, keys, missed, 'joint 4 is {:.3g} m beyond the reach of '
                       'joints 2 and 3')


# ------------------------------------------------------------------ recognition
def _structure(robot):
    """
    Return the closed-form solver of ``robot`` read off its axes at q = 0, or None.

    None unless the robot has six joints, 4 to 6 revolute, in one of the two families.
    """
    if robot.dof != 6 or not robot.is_revolute[[0, 1, 3, 4, 5]].all():
        return None
    h, r, tool = joint_axes(robot)
    tolerance = _STRUCTURE * (1.0 + robot.reach + float(np.abs(r).max()))
    centre = _meeting_point(h[3:], r[3:], tolerance)
    shoulder = _meeting_point(h[:2], r[:2], tolerance)
    if centre is not None and shoulder is not None:
        solver = _SphericalWrist(robot, h, r, tool, shoulder, centre)
        return None if solver.degenerate() else solver
    signs = (_parallel(h, 1, 2), _parallel(h, 1, 3))
    if not robot.is_revolute[2] or 0 in signs or _parallel(h, 0, 1):
        return None
    centre = _meeting_point(h[4:], r[4:], tolerance)
    if centre is None:
        return None
    solver = _ThreeParallel(robot, h, r, tool, signs, centre)
    return None if solver.degenerate() else solver


def _solves_back(robot, solver):
    """Return whether ``solver`` finds _CHECKS random configurations of ``robot`` again."""
    rng = np.random.default_rng(0)
    for q in rng.uniform(robot.lower, robot.upper, (_CHECKS, robot.dof)):
        target = robot.fk(q)
        found = _solutions(solver, target.tolist())
        if not len(found):
            return False
        gap = np.where(robot.is_revolute, np.mod(found.q - q + math.pi, _TWO_PI) - math.pi,
                       found.q - q)
        reached = robot.fk_batch(found.q)
        if (np.abs(gap).max(axis=1).min() > 1e-6
                or np.abs(reached - target).max() > 1e-9 * (1.0 + robot.reach)):
            return False
    return True


# id(robot) -> (a weak reference to the robot, its closed-form solver or None)
_SOLVERS = {}


def closed_form(robot):
    """
    Return the closed-form solver of ``robot``, or None when its table admits none.

    Recognised at the first call and kept here for as long as the robot lives, keyed
    weakly (a Robot being unhashable), as ik.shared_start_table keeps the start tables.
    A structure is taken only when it solves random configurations back exactly.
    """
    key = id(robot)
    entry = _SOLVERS.get(key)
    if entry is not None and entry[0]() is robot:
        return entry[1]
    solver = _structure(robot)
    if solver is not None and not _solves_back(robot, solver):
        solver = None
    _SOLVERS[key] = (weakref.ref(robot, lambda _, key=key: _forget(key)), solver)
    return solver


def _forget(key):
    """Drop the solver under ``key`` once its robot is gone."""
    entry = _SOLVERS.get(key)
    if entry is not None and entry[0]() is None:
        _SOLVERS.pop(key, None)


def family(robot):
    """Return SPHERICAL_WRIST or THREE_PARALLEL for ``robot``, or None: no closed form."""
    solver = closed_form(robot)
    return None if solver is None else solver.family


# ------------------------------------------------------------------ solving
def target_rows(target, who):
    """
    Return the 4x4 ``target`` as four lists of four floats, or raise ValueError.

    The reason names ``who`` (the caller): not 4x4, NaN or inf, a rotation that is not
    orthonormal with det +1, or a last row other than 0 0 0 1 (each within 1e-6).
    """
    try:
        t = np.asarray(target, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'{who}: the target is not a finite 4x4 rigid transform: not numbers')
    if t.shape != (4, 4):
        raise ValueError(f'{who}: the target is not a finite 4x4 rigid transform: shape '
                         f'{t.shape}')
    rows = t.tolist()
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), bottom = rows
    if not math.isfinite(r00 + r01 + r02 + px + r10 + r11 + r12 + py + r20 + r21 + r22 + pz
                         + bottom[0] + bottom[1] + bottom[2] + bottom[3]) and not all(
                             math.isfinite(v) for row in rows for v in row):
        raise ValueError(f'{who}: the target is not a finite 4x4 rigid transform: it holds '
                         'NaN or inf')
    determinant = (r00 * (r11 * r22 - r12 * r21) - r01 * (r10 * r22 - r12 * r20)
                   + r02 * (r10 * r21 - r11 * r20))
    if max(abs(r00 * r00 + r10 * r10 + r20 * r20 - 1.0), abs(r01 * r01 + r11 * r11 + r21 * r21
                                                             - 1.0),
           abs(r02 * r02 + r12 * r12 + r22 * r22 - 1.0), abs(r00 * r01 + r10 * r11 + r20 * r21),
           abs(r00 * r02 + r10 * r12 + r20 * r22), abs(r01 * r02 + r11 * r12 + r21 * r22),
           abs(determinant - 1.0)) > 1e-6:
        raise ValueError(f'{who}: the target is not a finite 4x4 rigid transform: its '
                         'rotation is not orthonormal with det +1')
    if max(abs(bottom[0]), abs(bottom[1]), abs(bottom[2]), abs(bottom[3] - 1.0)) > 1e-6:
        raise ValueError(f'{who}: the target is not a finite 4x4 rigid transform: its last '
                         'row is not 0 0 0 1')
    return rows


def _solutions(solver, rows):
    """Return the Solutions of ``solver`` for a target given as rows (target_rows)."""
    base, keys, distance, reason = solver.solve(rows)
    if not base:
        return Solutions(np.empty((0, len(solver.lower))), (), (), 0, distance, reason,
                         solver.family)
    q, rows_of = solver.inside(base)
    kinds = tuple(_branch(*key) for key in keys)
    if not len(rows_of):
        reason = f'outside the limits: {len(base)} solutions, none inside'
    return Solutions(q, rows_of, kinds, len(base), 0.0, reason, solver.family)


def solve_all(robot, target):
    """
    Return every solution of ``robot`` reaching ``target`` inside the limits, or None.

    ``target``: a 4x4 world <- tool pose (m). A Solutions (possibly empty: then its
    ``distance`` and ``reason`` say why), or None when the table admits no closed form.
    ValueError, with the reason, for a target that is not a finite rigid transform.
    """
    rows = target_rows(target, 'ik_all')
    solver = closed_form(robot)
    return None if solver is None else _solutions(solver, rows)


def solutions_for(solver, rows):
    """Return the Solutions of a closed-form ``solver`` for target_rows of a pose."""
    return _solutions(solver, rows)


__all__ = ['Branch', 'closed_form', 'family', 'joint_axes', 'solutions_for', 'solve_all',
           'Solutions', 'SPHERICAL_WRIST', 'target_rows', 'THREE_PARALLEL']

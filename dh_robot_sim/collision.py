"""
Collision checks of the link capsules: with each other, the floor and obstacles.

Every figure is a signed distance in m, as coal's GJK/EPA gives it: the gap between two
bodies or, when they overlap, minus their penetration depth, the length of the shortest
translation that separates them. A capsule's is its segment's less its radius, so each
check is one of a segment's with another segment, a point (a sphere's centre), a box or a
cylinder. For two convex bodies, min(n.b) - max(n.a) over b in one and a in the other is
at most their signed distance along any unit n, and equal to it along the best n: a box's
depth, and a cylinder's figure either way, is the greatest such bound over the few
directions that hold the best; a box's gap is the least of a piecewise quadratic along
the segment. All in closed form but a cylinder's few angles, which Newton's method finds
in a bracket. Vectorised over any leading axes, so one call checks a configuration or a
batch of them. Never imports rclpy.
"""

from dataclasses import dataclass
import itertools
import math
import time
from typing import NamedTuple

import numpy as np

BOX, SPHERE, CYLINDER = 'box', 'sphere', 'cylinder'
OBSTACLE_SHAPES = (BOX, SPHERE, CYLINDER)
SMALLEST_OBSTACLE = 1e-4  # m: a thinner scale is refused
LARGEST_OBSTACLE = 1e3  # m: a larger scale is refused
MAX_OBSTACLES = 100  # every check costs in proportion; more are refused
BATCH_ELEMENTS = 450  # values of a batch's self pairs computed at a time: small arrays
DEEPER = 1e-9  # m: a pair that overlaps more than this further has gone deeper
# What one sweep may check, in units of a segment pair's check (about 0.25 us here in a
# batch): a box's costs BOX_COST of them, a cylinder's CYLINDER_COST. About 5 ms.
CHECK_BUDGET = 20000
SWEEP_SECONDS = 0.005  # of checking more parts of one move, in one call
MAX_SWEEP_CHECKS = 2 ** 53  # of one move: below it, k / count steps evenly in a float
BOX_COST = 12
CYLINDER_COST = 14
ALONG = 1e-200  # m: a segment's part across an axis below which it runs along the axis
NEAR_ROWS = 500  # pairs with a solid above which spheres bound one configuration first: faster
ARC_CELLS = 16  # of an ellipse's half, where the angle of a nearest point is bracketed
NEWTON_STEPS = 6  # from that bracket: 3e-12 m at most from 30 steps, on 200,000 tries

# coordinates as _box_bound takes them: x y z, then rolled once (y z x) and twice (z x y)
_ROLL = np.array([0, 1, 2, 1, 2, 0, 2, 0, 1])
# the 27 ways a point lies beside a box: per axis within (0), above (1) or below (-1) it
_SIDES = np.array(list(itertools.product((0.0, 1.0, -1.0), repeat=3))).T  # (3, 27)
_BESIDE = np.abs(_SIDES)
_ARC = np.linspace(0.0, math.pi, ARC_CELLS + 1)
_ARC_COS, _ARC_SIN = np.cos(_ARC), np.sin(_ARC)
_START_END = np.array([[1.0], [-1.0]])  # signs: of the start and the end, the top and bottom
_CORNERS = np.array([[1.0, 0.0], [-1.0, 0.0]])  # a flat ellipse's ends, by its major axis


def _dot(u, v):
    return np.sum(u * v, axis=-1)


def point_segment_distance(point, start, end):
    """Return the distance (m) from ``point`` to the segment start-end; arrays (..., 3)."""
    direction = end - start
    with np.errstate(invalid='ignore', divide='ignore'):
        t = _dot(point - start, direction) / _dot(direction, direction)
    t = np.fmin(np.fmax(t, 0.0), 1.0)  # a point (nan) is its start
    return np.linalg.norm(start + t[..., None] * direction - point, axis=-1)


def _segment_gap(p1, q1, p2, q2):
    """Return the distance (m) between segments p1-q1 and p2-q2; arrays (..., 3)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    c, b = _dot(d1, r), _dot(d1, d2)
    with np.errstate(invalid='ignore', divide='ignore'):
        # on the lines, then clamped; a parallel or zero-length one gives nan, then 0
        s = np.fmin(np.fmax((b * f - c * e) / (a * e - b * b), 0.0), 1.0)
        t = np.fmin(np.fmax((b * s + f) / e, 0.0), 1.0)
        s = np.fmin(np.fmax((b * t - c) / a, 0.0), 1.0)  # the nearest to that t
    gap = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(_dot(gap, gap))


def segment_segment_distance(p1, q1, p2, q2):
    """
    Return the distance (m) between segments p1-q1 and p2-q2; arrays (..., 3).

    The closest points by Ericson's clamping (Real-Time Collision Detection, 5.1.9),
    degenerate (zero-length and parallel) segments included: the second segment's point is
    clamped, then the first's is the nearest to it, which is no farther.
    """
    return _segment_gap(*(np.asarray(x, dtype=float) for x in (p1, q1, p2, q2)))


def _box_bound(start, end, half, half_rolled):
    """
    Return a lower bound (m) of segments' signed distances from boxes, exact when <= 0.

    Boxes centred at their frames' origins. ``start``, ``end`` (..., 9, N): the ends'
    coordinates in their box's frame, x y z then rolled (_ROLL); ``half`` (3, N): the
    half extents, ``half_rolled`` (9, N) rolled likewise. N, the pairs, runs innermost, so
    that numpy's loops are long and contiguous. Returns (..., N): the greatest bound along
    the facet normals of box - segment, the axes and d x each axis (d = end - start). It
    is negative only when the origin is inside every facet: they overlap, by its opposite.
    """
    direction = end - start
    s, e = start[..., :3, :], end[..., :3, :]
    faces = np.maximum(np.minimum(s, e), -np.maximum(s, e)) - half
    size = np.abs(direction)
    support = half_rolled[3:6] * size[..., 6:9, :] + half_rolled[6:9] * size[..., 3:6, :]
    moment = np.abs(start[..., 3:6, :] * direction[..., 6:9, :]
                    - start[..., 6:9, :] * direction[..., 3:6, :])
    across = np.hypot(direction[..., 3:6, :], direction[..., 6:9, :])
    # d along an axis: no such facet; nearly so, subnormal figures are too coarse for one
    edges = np.full(across.shape, -np.inf)
    np.divide(moment - support, across, out=edges, where=across > ALONG)
    return np.maximum.reduce(np.maximum(faces, edges), axis=-2)


def _box_gap(start, direction, half):
    """
    Return the distance (m) of segments from boxes centred at their frames' origins.

    ``start``, ``direction`` (..., 3, N): the start and end - start in the box's frame;
    ``half`` (3, N): the half extents. The squared distance along a segment is convex and
    piecewise quadratic, least at the stationary point of one of the 27 ways a point lies
    beside the box (below, within or above each slab), clipped to the segment. 0 when it
    enters the box.
    """
    d, along = direction, direction * start
    with np.errstate(invalid='ignore', divide='ignore'):
        t = (_SIDES.T @ (d * half) - _BESIDE.T @ along) / (_BESIDE.T @ (d * d))  # (..., 27, N)
    t = np.fmin(np.fmax(t, 0.0, out=t), 1.0, out=t)  # nan (within every slab, d = 0): start
    outside = t[..., :, None, :] * d[..., None, :, :]  # (..., 27, 3, N)
    outside += start[..., None, :, :]
    outside = np.abs(outside, out=outside)
    outside -= half
    outside = np.maximum(outside, 0.0, out=outside)
    outside *= outside
    squared = outside[..., 0, :]
    squared += outside[..., 1, :]
    squared += outside[..., 2, :]
    return np.sqrt(np.minimum.reduce(squared, axis=-2))


def segment_box_distance(start, end, half):
    """
    Return the signed distance (m) of the segment start-end from a box; arrays (..., 3).

    The box is centred at the origin of the points' frame, ``half`` its half extents. In
    that frame, box - segment is a zonotope whose facets are normal to the axes and to
    d x each axis (d = end - start); they overlap when the origin is inside all of them,
    and then the least of its support along those normals is the penetration depth. Apart,
    the exact distance: the squared distance along the segment is convex and piecewise
    quadratic, least at the stationary point of one of the 27 ways a point lies beside the
    box (below, within or above each slab), clipped to the segment.
    """
    start, end, half = (np.asarray(x, dtype=float) for x in (start, end, half))
    shape = np.broadcast_shapes(start.shape, end.shape, half.shape)
    start, end, half = (np.broadcast_to(x, shape).reshape(-1, 3).T for x in (start, end, half))
    bound = _box_bound(start[_ROLL], end[_ROLL], half, half[_ROLL])
    return np.where(bound < 0.0, bound, _box_gap(start, end - start, half)).reshape(shape[:-1])


def _arc_nearest(major, minor, point):
    """
    Return the angle t in [0, pi] of an interior local minimum of |p(t) - point|, or any t.

    p(t) = (major cos t, minor sin t), major >= minor >= 0, the upper half of an ellipse;
    ``point`` (..., 2). The distance's derivative is -2 g(t), g = (major^2 - minor^2) sin t
    cos t - major point_u sin t + minor point_v cos t; there is one minimum or none inside,
    where g goes from + to -: bracketed in one of ARC_CELLS cells, then Newton's method.
    """
    alpha = major * major - minor * minor
    beta, gamma = -major * point[..., 0], minor * point[..., 1]
    g = (alpha[..., None] * _ARC_COS + beta[..., None]) * _ARC_SIN + gamma[..., None] * _ARC_COS
    cell = np.argmax((g[..., :-1] > 0.0) & (g[..., 1:] <= 0.0), axis=-1)
    g_low = np.take_along_axis(g, cell[..., None], axis=-1)[..., 0]
    g_high = np.take_along_axis(g, cell[..., None] + 1, axis=-1)[..., 0]
    low = cell * (math.pi / ARC_CELLS)
    high = low + math.pi / ARC_CELLS
    with np.errstate(invalid='ignore', divide='ignore'):
        t = np.fmin(np.fmax(low + (high - low) * g_low / (g_low - g_high), low), high)
        for _ in range(NEWTON_STEPS):
            sin, cos = np.sin(t), np.cos(t)
            step = (((alpha * cos + beta) * sin + gamma * cos)
                    / (alpha * (cos * cos - sin * sin) + beta * cos - gamma * sin))
            t = np.fmin(np.fmax(t - step, low), high)  # nan (a flat g): the bracket's end
    return t


def segment_cylinder_distance(start, end, radius, half_height):
    """
    Return the signed distance (m) of the segment start-end from a cylinder; arrays (..., 3).

    The cylinder's axis is the z axis of the points' frame, centred at its origin. Apart or
    not, it is the greatest over unit n of min(n.start, n.end) - h(n), h(n) = radius |n_xy|
    + half_height |n_z| the cylinder's support; the best n is normal to a cap (+-z), to the
    side along the segment (+-z x d, d = end - start), to the side or a rim at an end, or,
    normal to d, to a rim swept along d. Along d the cylinder projects to the hull of two
    ellipses and the segment to a point, and that n is an ellipse's normal at the point of
    its outer half nearest it (_arc_nearest), or, for d level, where the ellipses are flat,
    from an end of one.
    """
    start, end = (np.asarray(x, dtype=float) for x in (start, end))
    shape = np.broadcast_shapes(start.shape[:-1], end.shape[:-1], np.shape(radius),
                                np.shape(half_height))
    start, end = np.broadcast_to(start, shape + (3,)), np.broadcast_to(end, shape + (3,))
    radius = np.broadcast_to(np.asarray(radius, dtype=float), shape)
    half_height = np.broadcast_to(np.asarray(half_height, dtype=float), shape)
    u, v, minor = _projection_axes(end - start, radius, shape)
    outward, to_rims = _rim_normals(start, end, radius, half_height, u, shape)
    arcs = _swept_rim_normals(start, radius, half_height, u, v, minor, shape)
    z = np.broadcast_to(np.array([0.0, 0.0, 1.0]), shape + (1, 3))
    horizontal = np.concatenate([outward, np.zeros(shape + (2, 1))], axis=-1)
    normals = np.concatenate([z, u[..., None, :], horizontal, to_rims.reshape(shape + (4, 3)),
                              arcs], axis=-2)
    normals = np.concatenate([normals, -normals], axis=-2)  # (..., 28, 3)
    lowest = np.minimum(_dot(normals, start[..., None, :]), _dot(normals, end[..., None, :]))
    bounds = (lowest - radius[..., None] * np.hypot(normals[..., 0], normals[..., 1])
              - half_height[..., None] * np.abs(normals[..., 2]))
    return np.fmax.reduce(bounds, axis=-1)  # nan: a direction undefined here


def _projection_axes(d, radius, shape):
    """
    Return (u, v, minor) of a segment along ``d`` beside a cylinder of ``radius`` (m).

    u: horizontal and normal to d (x when d is vertical); v = d x u / |d|, v_z >= 0; minor:
    the half-axis along v of a cap's ellipse seen along d. nan for a point.
    """
    across, length = np.hypot(d[..., 0], d[..., 1]), np.sqrt(_dot(d, d))
    upright = across <= ALONG
    u = np.zeros(shape + (3,))
    u[..., 0] = np.where(upright, 1.0, -d[..., 1] / np.where(upright, 1.0, across))
    u[..., 1] = np.where(upright, 0.0, d[..., 0] / np.where(upright, 1.0, across))
    with np.errstate(invalid='ignore', divide='ignore'):
        v = np.cross(d, u) / length[..., None]  # nan for a point, whose n are all below
        minor = radius * np.abs(d[..., 2]) / length
    return u, v, minor


def _rim_normals(start, end, radius, half_height, u, shape):
    """
    Return (outward, to_rims): the side's normals at each end, and normals to its rims.

    outward: (..., 2, 2), each end's horizontal direction from the axis (for one on it,
    along d at the start, against it at the end); to_rims: (..., 2, 2, 3), from the points
    of the top and bottom rims nearest each end, to the end (nan for an end on a rim).
    """
    ends = np.stack([start, end], axis=-2)  # (..., 2, 3)
    # each end's direction from the axis; on it, one along d (start) or against it (end)
    along = np.stack([u[..., 1], -u[..., 0]], axis=-1)[..., None, :] * _START_END
    off_axis = np.hypot(ends[..., 0], ends[..., 1])[..., None]
    with np.errstate(invalid='ignore', divide='ignore'):
        outward = np.where(off_axis > ALONG, ends[..., :2] / off_axis, along)
    # the points of the rims nearest each end: (..., top or bottom, start or end, 3)
    rims = np.empty(shape + (2, 2, 3))
    rims[..., :2] = radius[..., None, None, None] * outward[..., None, :, :]
    rims[..., 2] = _START_END * half_height[..., None, None]
    to_rims = ends[..., None, :, :] - rims
    with np.errstate(invalid='ignore', divide='ignore'):
        to_rims = to_rims / np.max(np.abs(to_rims), axis=-1, keepdims=True)  # no underflow
        to_rims = to_rims / np.sqrt(_dot(to_rims, to_rims))[..., None]  # nan: on a rim
    return outward, to_rims


def _swept_rim_normals(start, radius, half_height, u, v, minor, shape):
    """
    Return (..., 6, 3) candidate normals to a rim swept along d, each normal to d.

    Along d the cylinder projects to the hull of two ellipses and the segment to a point:
    an ellipse's normal at the point of its outer half nearest it, and, for d level, where
    the ellipses are flat, from an end of one.
    """
    # the projection along d: the ends at (a, b); the caps' centres at (0, +-half_height v_z)
    a, b = _dot(u, start), _dot(v, start)
    lift = half_height * v[..., 2]
    # the point from the upper cap's centre, and from the lower's, reflected onto the upper
    arc_points = np.empty(shape + (2, 2))
    arc_points[..., 0] = a[..., None]
    arc_points[..., 1] = _START_END[:, 0] * b[..., None] - lift[..., None]
    t = _arc_nearest(radius[..., None], minor[..., None], arc_points)
    normal_u, normal_v = minor[..., None] * np.cos(t), radius[..., None] * np.sin(t)
    with np.errstate(invalid='ignore', divide='ignore'):
        scale = np.hypot(normal_u, normal_v)
        normal_u, normal_v = normal_u / scale, normal_v / scale * _START_END[:, 0]
    # a flat ellipse (d horizontal) is a segment, whose ends' normals the angles miss: from
    # its ends, (+-radius, 0) about the cap's centre, to the point
    corners = arc_points[..., None, :] - radius[..., None, None, None] * _CORNERS
    with np.errstate(invalid='ignore', divide='ignore'):
        corners = corners / np.hypot(corners[..., 0], corners[..., 1])[..., None]
    normal_u = np.concatenate([normal_u, corners[..., 0].reshape(shape + (4,))], axis=-1)
    normal_v = np.concatenate([normal_v, (corners[..., 1] * _START_END).reshape(shape + (4,))],
                              axis=-1)
    return normal_u[..., None] * u[..., None, :] + normal_v[..., None] * v[..., None, :]


@dataclass(frozen=True, slots=True, eq=False)
class Obstacle:
    """
    A solid in the cell: ``shape`` (box, sphere or cylinder) at ``pose`` (4x4 world <- body).

    ``size``: a box's full extents (x, y, z); a sphere's diameter three times; a cylinder's
    diameter twice and its height, as an RViz marker's scale (m). ``label``: ns/id.
    """

    label: str
    shape: str
    pose: np.ndarray
    size: tuple


def obstacle_problem(label, shape, pose, size):
    """Return why these cannot make an Obstacle, or None."""
    if shape not in OBSTACLE_SHAPES:
        return f'obstacle {label}: a {shape} is not a solid (CUBE, SPHERE or CYLINDER)'
    size = np.asarray(size, dtype=float)
    if not np.all(np.isfinite(size)):
        return f'obstacle {label}: its scale {size.tolist()} is not finite'
    if np.any(size < SMALLEST_OBSTACLE) or np.any(size > LARGEST_OBSTACLE):
        return (f'obstacle {label}: its scale {size.tolist()} is outside '
                f'{SMALLEST_OBSTACLE:g} to {LARGEST_OBSTACLE:g} m')
    if shape == SPHERE and not size[0] == size[1] == size[2]:
        return f'obstacle {label}: a sphere of scale {size.tolist()} is an ellipsoid'
    if shape == CYLINDER and not size[0] == size[1]:
        return f'obstacle {label}: a cylinder of scale {size.tolist()} is elliptic'
    pose = np.asarray(pose, dtype=float)
    if not np.all(np.isfinite(pose)) or np.any(np.abs(pose[:3, 3]) > LARGEST_OBSTACLE):
        return f'obstacle {label}: its pose is not finite or is beyond {LARGEST_OBSTACLE:g} m'
    return None


class ObstacleSet:
    """
    The obstacles of the cell, keyed by (ns, id) as RViz keys markers; at most MAX_OBSTACLES.

    ``version`` counts the changes, so a checker knows when to be rebuilt.
    """

    def __init__(self):
        self._held = {}
        self.version = 0

    def __len__(self):
        """Return how many obstacles are held."""
        return len(self._held)

    def copy(self):
        """Return a copy to change apart from this one; it counts its changes on from here."""
        copied = ObstacleSet()
        copied._held = dict(self._held)
        copied.version = self.version
        return copied

    def values(self):
        """Return the obstacles, in the order they were first added."""
        return list(self._held.values())

    def refusal(self, key):
        """Return why an obstacle ``key`` (ns, id) cannot be added now, or None."""
        if key not in self._held and len(self._held) >= MAX_OBSTACLES:
            return (f'obstacle {key[0][:64]}/{key[1]}: {MAX_OBSTACLES} obstacles are held, the '
                    'most; delete some first')
        return None

    def add(self, key, obstacle):
        """Add or replace the obstacle ``key``; return why it cannot be held, or None."""
        problem = self.refusal(key)
        if problem:
            return problem
        self._held[key] = obstacle
        self.version += 1
        return None

    def delete(self, key):
        """Delete the obstacle ``key``, if held."""
        if self._held.pop(key, None) is not None:
            self.version += 1

    def delete_all(self, ns=None):
        """Delete every obstacle, or those of namespace ``ns``."""
        kept = {key: o for key, o in self._held.items() if ns is not None and key[0] != ns}
        if len(kept) != len(self._held):
            self._held = kept
            self.version += 1


class Contact(NamedTuple):
    """One checked pair: the two bodies' names, its signed distance (m), the robot's bodies."""

    first: str
    second: str
    distance: float
    bodies: tuple


class Clearance(NamedTuple):
    """
    What one configuration's check found.

    ``distance``: the smallest signed distance of every checked pair (m; inf when nothing
    is checked); ``closest``: that pair (Contact) or None; ``collisions``: the overlapping
    pairs, deepest first; ``colliding``: indices of the robot's bodies in them.
    """

    distance: float
    closest: object
    collisions: tuple
    colliding: frozenset

    def depths(self):
        """Return {(first, second): depth (m)} of the overlapping pairs."""
        return {(c.first, c.second): -c.distance for c in self.collisions}


def _as_index(indices):
    """Return ``indices`` (ascending ints) as a slice when they run one by one, else as is."""
    indices = np.asarray(indices, dtype=int)
    if len(indices) and np.array_equal(indices, np.arange(indices[0], indices[0] + len(indices))):
        return slice(int(indices[0]), int(indices[0]) + len(indices))
    return indices


class CollisionChecker:
    """
    The bodies of ``model`` (a BodyModel) against each other, the floor and obstacles.

    ``floor``: the plane z = 0 of the world frame is solid below, for the bodies not rigid
    in frame 0. ``obstacles``: a sequence of Obstacle.
    """

    def __init__(self, model, floor=False, obstacles=()):
        self.model = model
        self.floor = bool(floor)
        self.obstacles = tuple(obstacles)
        self._radius = model.radius
        self._boxes = [o for o in self.obstacles if o.shape == BOX]
        self._spheres = [o for o in self.obstacles if o.shape == SPHERE]
        self._cylinders = [o for o in self.obstacles if o.shape == CYLINDER]
        # Pairs in the order of distances(): the self pairs, the floor's, then each body
        # against each sphere, box and cylinder. Named only when asked for (pair()): a
        # 100-joint arm has 4,851 self pairs.
        self._solids = self._spheres + self._boxes + self._cylinders
        self._floor_pairs = len(model.floor_bodies) if self.floor else 0
        count = len(model)
        bodies = np.arange(count)
        # the robot's bodies of each pair; -1: the other is the floor or an obstacle
        self._pair_bodies = np.concatenate(
            [model.self_pairs.reshape(-1, 2)]
            + [np.stack([firsts, np.full(len(firsts), -1)], axis=1) for firsts in (
                model.floor_bodies if self.floor else bodies[:0],
                *(np.repeat(bodies, len(group))
                  for group in (self._spheres, self._boxes, self._cylinders)))]).astype(int)
        self.pair_count = len(self._pair_bodies)
        # what checking one configuration costs, in CHECK_BUDGET units (at least 1)
        self.cost = max(1, self.pair_count + count * (
            (BOX_COST - 1) * len(self._boxes) + (CYLINDER_COST - 1) * len(self._cylinders)))
        self._prepare(model)

    def _prepare(self, model):
        """Make the arrays distances() takes each configuration through."""
        count = len(model)
        # each body's ends in its frame, homogeneous: (B, 2, 4)
        self._ends = np.concatenate([np.stack([model.starts, model.ends], axis=1),
                                     np.ones((count, 2, 1))], axis=-1)
        self._frames = _as_index(model.frames)
        self._self_first, self._self_second = model.self_pairs.T
        self._floor_bodies = _as_index(model.floor_bodies) if self._floor_pairs else None
        # every solid's frame <- world, the rows of x y z rolled twice: (K * 9, 4)
        inverses = [np.linalg.inv(np.asarray(o.pose, dtype=float))[:3] for o in self._solids]
        self._into_solids = np.array(inverses).reshape(-1, 3, 4)[:, _ROLL, :].reshape(-1, 4)
        solids, spheres, boxes = len(self._solids), len(self._spheres), len(self._boxes)
        # the pairs with a solid in pair() order, group after group, body after body
        groups = ((0, spheres), (spheres, spheres + boxes), (spheres + boxes, solids))
        self._solid_of = np.array([k for first, last in groups for _ in range(count)
                                   for k in range(first, last)], dtype=int)
        self._body_of = np.array([b for first, last in groups for b in range(count)
                                  for _ in range(first, last)], dtype=int)
        # where coordinate c of end p of each pair is in the solids' rows (K * 9) by the
        # bodies' ends (B * 2), flattened: (2, 9, pairs with a solid)
        self._gather = ((self._solid_of * 9 + np.arange(9)[:, None]) * (2 * count)
                        + 2 * self._body_of + np.arange(2)[:, None, None])
        # a sphere is its centre, a point; a cylinder is first bounded below by its box
        halves = np.array([np.zeros(3)] * spheres + [np.array(o.size) / 2.0 for o in self._boxes]
                          + [np.array(o.size)[[0, 0, 2]] / 2.0 for o in self._cylinders])
        half = halves.reshape(-1, 3)[self._solid_of]
        self._half, self._half_rolled = half.T, half[:, _ROLL].T
        ball = np.array([o.size[0] / 2.0 if o.shape == SPHERE else 0.0 for o in self._solids])
        self._less = self._radius + ball[self._solid_of]
        # a stack (or many pairs) is first bounded by spheres about the solids and segments
        self._centres = np.array([np.asarray(o.pose, dtype=float)[:3, 3]
                                  for o in self._solids]).reshape(-1, 3)[self._solid_of]
        lengths = np.linalg.norm(model.ends - model.starts, axis=-1)
        bounding = np.array([np.linalg.norm(o.size) / 2.0 if o.shape == BOX
                             else math.hypot(o.size[0], o.size[2]) / 2.0 if o.shape == CYLINDER
                             else 0.0 for o in self._solids])
        self._reach = lengths[self._body_of] / 2.0 + self._less + bounding[self._solid_of]
        # the self pairs and the floor's come first; the cylinders' pairs last
        self._self_floor = len(model.self_pairs) + self._floor_pairs
        self._first_cylinder = count * (spheres + boxes)
        self._is_cylinder = self._solid_of >= spheres + boxes
        self._cylinder_radius = np.where(self._is_cylinder, half[:, 0], 0.0)
        self._cylinder_half = np.where(self._is_cylinder, half[:, 2], 0.0)

    @property
    def checks_anything(self):
        """Return whether any pair is checked."""
        return self.pair_count > 0

    def pair(self, index):
        """Return (first name, second name, bodies: indices of the robot's) of pair ``index``."""
        names = self.model.names
        if not 0 <= index < self.pair_count:
            raise IndexError(f'pair {index} of {self.pair_count}')
        j, k = (int(i) for i in self._pair_bodies[index])
        if k >= 0:
            return names[j], names[k], (j, k)
        index -= len(self.model.self_pairs) + self._floor_pairs
        if index < 0:
            return names[j], 'the floor', (j,)
        # each group: body after body, each against every solid of the group
        for group in (self._spheres, self._boxes, self._cylinders):
            if index < len(names) * len(group):
                return names[j], f'obstacle {group[index % len(group)].label}', (j,)
            index -= len(names) * len(group)

    @property
    def pairs(self):
        """Return every pair() in the order of distances()."""
        return [self.pair(index) for index in range(self.pair_count)]

    def distances(self, frames, exact=False):
        """
        Return the signed distance (m) of every checked pair, (..., pairs), in pair() order.

        ``frames``: robot.frames(q) or a stack of them, (..., dof+1, 4, 4). A solid
        farther from a link than the nearest pair known exactly (and than touching), by a
        lower bound (one along a few directions; a cylinder's bounding box's; in a stack,
        first bounding spheres'), is not measured: its pair gets that bound, which changes
        neither the smallest distance nor any verdict. ``exact``: measure every pair all the
        same.
        """
        frames = np.asarray(frames, dtype=float)
        out = np.empty(frames.shape[:-3] + (self.pair_count,))
        if not self.pair_count:
            return out
        # the bodies' ends in the world, homogeneous: (..., B, 2, 4)
        ends = self._ends @ frames[..., self._frames, :, :].swapaxes(-1, -2)
        at = len(self._self_first)
        if at:
            self._self_distances(ends, out[..., :at])
        if self._floor_pairs:
            heights = ends[..., self._floor_bodies, :, 2]
            np.subtract(np.minimum(heights[..., 0], heights[..., 1]), self._radius,
                        out=out[..., at:at + self._floor_pairs])
        if self._solids:
            self._solid_distances(ends, out, exact)
        return out

    @staticmethod
    def _threshold(known, bounds):
        """
        Return how far (m) a pair may be and be measured: (..., 1), or a float for one.

        The least of ``known`` (..., k), the distances known exactly, and at least 0; 0 when
        one of ``bounds`` (..., n), the box bounds of the boxes and spheres, is at or below
        0: that pair overlaps or touches, exactly so. A pair above it is neither the
        nearest nor overlapping.
        """
        if known.ndim == 1:  # one configuration: as numbers, a few numpy calls fewer
            closest = known.min() if len(known) else math.inf
            if closest <= 0.0 or (len(bounds) and bounds.min() <= 0.0):
                return 0.0
            return float(closest)
        closest = known.min(axis=-1) if known.shape[-1] else np.full(known.shape[:-1], np.inf)
        touching = np.any(bounds <= 0.0, axis=-1)
        return np.where(touching, 0.0, np.maximum(closest, 0.0))[..., None]

    def _self_distances(self, ends, out):
        """Write the self pairs' signed distances (m) into ``out`` (..., P)."""
        starts, stops = ends[..., 0, :3], ends[..., 1, :3]
        first, second = self._self_first, self._self_second
        batch = ends.shape[:-3]
        rows = max(16, BATCH_ELEMENTS // (3 * int(np.prod(batch, dtype=int)))) if batch \
            else max(len(first), 1)
        for at in range(0, len(first), rows):
            j, k = first[at:at + rows], second[at:at + rows]
            np.subtract(_segment_gap(starts[..., j, :], stops[..., j, :], starts[..., k, :],
                                     stops[..., k, :]), 2.0 * self._radius,
                        out=out[..., at:at + rows])

    def _solid_distances(self, ends, out, exact):
        """
        Write the pairs with a solid into ``out`` (..., pairs), after the self's and floor's.

        ``ends`` (..., B, 2, 4): the bodies' ends in the world, homogeneous (m). A pair
        gets its box bound (_box_bound), and is measured when that is positive but not
        above the threshold (_threshold); a cylinder's by its bounding box first. In a stack,
        or beyond NEAR_ROWS such pairs, a pair is first bounded by spheres about the segment
        and the solid (_near), and keeps that bound when it is above the threshold of the
        self pairs and the floor's.
        """
        lead, rows = ends.shape[:-3], len(self._less)
        known = out[..., :self._self_floor]
        chosen = None  # every pair of every configuration
        if not exact and (lead or rows > NEAR_ROWS):
            values, chosen, local = self._near(ends, known)
            row = chosen % rows
        elif not lead:
            local, row = self._local(ends), slice(None)
        else:  # every configuration's pairs in a row: (2, 9, configurations * pairs)
            local = self._local(ends).reshape(-1, 2, 9, rows).transpose(1, 2, 0, 3).reshape(
                2, 9, -1)
            row = np.tile(np.arange(rows), local.shape[-1] // rows)
        half, less = self._half[:, row], self._less[row]
        bound = _box_bound(local[0], local[1], half, self._half_rolled[:, row])
        every = not lead and chosen is None
        picked = np.subtract(bound, less, out=out[self._self_floor:] if every else None)
        if exact:
            near = np.ones(bound.shape, dtype=bool)
        else:
            bounds = bound
            if chosen is not None:
                bounds = np.full(values.shape, np.inf)
                bounds[chosen] = bound
            threshold = self._threshold(known, bounds.reshape(lead + (rows,))[
                ..., :self._first_cylinder])
            if chosen is not None:
                threshold = np.reshape(threshold, -1)[chosen // rows]
            near = picked <= threshold
        if near.any():
            self._measure(picked, near, bound, local, (half, less, row),
                          None if exact else np.broadcast_to(threshold, picked.shape))
        if chosen is not None:
            values[chosen] = picked
            picked = values
        if not every:
            out[..., self._self_floor:] = picked.reshape(lead + (rows,))

    def _measure(self, picked, near, bound, local, rows, limit):
        """
        Write into ``picked`` the distances (m) of the pairs ``near`` marks, measured.

        A box's or sphere's when ``bound`` is above 0, a cylinder's when its box's gap is not
        above ``limit`` (None: any); ``rows``: the pairs' (half extents, radii less, rows).
        """
        half, less, row = rows
        at = np.flatnonzero(near & (bound > 0.0))
        if len(at):
            start = local[0, :3][:, at]
            picked[at] = _box_gap(start, local[1, :3][:, at] - start, half[:, at]) - less[at]
        if not self._cylinders:
            return
        at = np.flatnonzero(near & self._is_cylinder[row])
        if limit is not None:
            at = at[picked[at] <= limit[at]]
        if len(at):
            within = local[:, :3][..., at].transpose(0, 2, 1)  # (2, n, 3)
            picked[at] = segment_cylinder_distance(
                within[0], within[1], self._cylinder_radius[row][at],
                self._cylinder_half[row][at]) - self._radius

    def _local(self, ends):
        """Return every pair's segment in its solid's frame, (..., 2, 9, pairs), as rolled."""
        # every body's ends in every solid's frame, (..., K * 9, B * 2), then gathered
        local = self._into_solids @ ends.reshape(ends.shape[:-3] + (-1, 4)).swapaxes(-1, -2)
        return local.reshape(local.shape[:-2] + (-1,))[..., self._gather]

    def _near(self, ends, known):
        """
        Return the pairs of a stack bounded by spheres (flat), those near and their segments.

        ``ends`` (..., B, 2, 4): the bodies' ends in the world; ``known`` (..., k): the
        distances known exactly. Returns (the bound of every pair (m), flat, configuration
        after configuration; the indices of those at or below the threshold of ``known``;
        their segments in their solids' frames, (2, 9, those), as _box_bound takes them).
        """
        midpoints = (ends[..., 0, :3] + ends[..., 1, :3]) * 0.5
        offset = midpoints[..., self._body_of, :] - self._centres
        bound = np.sqrt(_dot(offset, offset)) - self._reach
        chosen = np.flatnonzero(bound <= self._threshold(known, bound[..., :0]))
        configuration, row = np.divmod(chosen, len(self._less))
        body = ends.reshape((-1,) + ends.shape[-3:])[configuration, self._body_of[row]]
        solid = self._into_solids.reshape(-1, 9, 4)[self._solid_of[row]]
        local = (solid @ body.swapaxes(-1, -2)).transpose(2, 1, 0)  # (2, 9, those)
        return bound.reshape(-1), chosen, np.ascontiguousarray(local)

    def clearance(self, frames):
        """Return the Clearance of one configuration, ``frames`` = robot.frames(q)."""
        return self.verdict(self.distances(frames))

    def overlaps(self, distances):
        """
        Return (the overlapping pairs' indices, deepest first; the robot's bodies in them).

        ``distances``: one configuration's, in pair() order (m). No pair is named.
        """
        overlapping = np.flatnonzero(distances < 0.0)
        deepest_first = overlapping[np.argsort(distances[overlapping], kind='stable')]
        bodies = self._pair_bodies[overlapping]
        return deepest_first, frozenset(bodies[bodies >= 0].tolist())

    def verdict(self, distances):
        """Return the Clearance of one configuration whose pairs are ``distances`` (m)."""
        if not len(distances):
            return Clearance(math.inf, None, (), frozenset())
        deepest_first, colliding = self.overlaps(distances)
        collisions = tuple(self.contact(distances, int(k)) for k in deepest_first)
        closest = self.contact(distances, int(np.argmin(distances)))
        return Clearance(closest.distance, closest, collisions, colliding)

    def contact(self, distances, index):
        """Return the Contact of pair ``index`` given ``distances`` in pair() order."""
        first, second, bodies = self.pair(index)
        return Contact(first, second, float(distances[index]), bodies)

    def smallest_distances(self, frames):
        """Return the smallest signed distance (m) of each configuration of a stack, (...)."""
        distances = self.distances(frames)
        if distances.shape[-1] == 0:
            return np.full(distances.shape[:-1], math.inf)
        return distances.min(axis=-1)


SELF_CHECK_SLICE = 1000  # configurations whose frames are made at once


def self_collision_free(model):
    """
    Return keep(configurations): for an N x dof array, which rows are free of self-collision.

    ``model``: the BodyModel of the robot; N can be large, the frames are made a slice at a
    time.
    """
    checker = CollisionChecker(model)
    robot = model.robot

    def keep(configurations):
        kept = np.ones(len(configurations), dtype=bool)
        if not checker.checks_anything:
            return kept
        for start in range(0, len(configurations), SELF_CHECK_SLICE):
            part = configurations[start:start + SELF_CHECK_SLICE]
            kept[start:start + len(part)] = checker.smallest_distances(
                robot.frames_batch(part)) >= 0.0
        return kept
    return keep


def travel_bound(robot, start, end):
    """
    Return how far (m) any point of a body may move on the straight path start -> end.

    A revolute joint moves a point at most its distance from the axis, which the reach and
    the tool offset bound, per rad; a prismatic joint moves it 1 m per m.
    """
    lever = robot.reach + float(np.linalg.norm(robot.tool[:3, 3]))
    return float(np.sum(np.abs(np.subtract(end, start))
                        * np.where(robot.is_revolute, lever, 1.0)))


def sweep_checks(robot, radius, start, end):
    """
    Return how many configurations the straight joint-space path start -> end is checked at.

    Enough that no point of a body moves more than ``radius`` (m) from one to the next, and
    at most MAX_SWEEP_CHECKS, which a radius of 2.2e-308 m (or 0) would pass: sweep() stops
    after SWEEP_SECONDS in any case. A travel that is not finite is checked at its end.
    """
    travel = travel_bound(robot, start, end)
    if not math.isfinite(travel):
        return 1
    steps = travel / radius if radius > 0.0 else math.inf if travel > 0.0 else 0.0
    return MAX_SWEEP_CHECKS if steps >= MAX_SWEEP_CHECKS else max(1, math.ceil(steps))


def first_blocked(distances, before):
    """
    Return the index of the first configuration that a protective stop forbids, or None.

    ``distances`` (N, pairs): signed distances along the way; ``before`` (pairs,): where it
    starts. A configuration is forbidden when a pair overlaps in it and overlaps deeper
    than in the configuration before: a new collision, or going further into one. Moving
    out of a collision, or along it no deeper, is allowed.
    """
    previous = np.vstack([before[None, :], distances[:-1]])
    forbidden = np.any((distances < 0.0) & (distances < previous - DEEPER), axis=1)
    hits = np.flatnonzero(forbidden)
    return int(hits[0]) if len(hits) else None


class Sweep(NamedTuple):
    """
    A protective stop's check of a straight move: how far it may go.

    ``q``: the last allowed configuration checked; ``blocked``: the Contact that forbade
    the next one (None when none did); ``complete``: whether ``q`` is the move's end;
    ``distances``: the signed distances at ``q`` (pairs,), or None when the move was far
    enough from everything not to need them.
    """

    q: np.ndarray
    blocked: object
    complete: bool
    distances: np.ndarray


def sweep(robot, checker, start, end, before=None, seconds=SWEEP_SECONDS):
    """
    Return the Sweep of the straight move start -> end of ``robot`` under ``checker``.

    Checked at sweep_checks() configurations, in parts of at most CHECK_BUDGET / cost, for
    as long as ``seconds`` of wall time after the first part: a longer move is checked that
    far, and ``complete`` is False. ``before``: the distances at ``start``, when known.
    """
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    if before is None:
        before = checker.distances(robot.frames(start))
    # Two bodies come closer by at most twice what a point travels: farther apart than that,
    # nothing on the way can touch, and the end is not even measured (distances None).
    if len(before) and before.min() > 2.0 * travel_bound(robot, start, end):
        return Sweep(end, None, True, None)
    needed = sweep_checks(robot, checker.model.radius, start, end)
    part = min(needed, max(1, CHECK_BUDGET // checker.cost))
    deadline = time.perf_counter() + seconds
    done, reached = 0, start
    while True:
        count = min(part, needed - done)
        fractions = np.arange(done + 1, done + count + 1) / needed
        configurations = start + fractions[:, None] * (end - start)
        if done + count == needed:
            configurations[-1] = end
        distances = checker.distances(robot.frames_batch(configurations))
        blocked = first_blocked(distances, before)
        if blocked is not None:
            row = distances[blocked]
            previous = before if blocked == 0 else distances[blocked - 1]
            culprit = int(np.argmin(np.where((row < 0.0) & (row < previous - DEEPER), row,
                                             np.inf)))
            q = reached if blocked == 0 else configurations[blocked - 1]
            return Sweep(q, checker.contact(row, culprit), False, previous)
        done += count
        if done == needed or time.perf_counter() > deadline:
            return Sweep(configurations[-1], None, done == needed, distances[-1])
        reached, before = configurations[-1], distances[-1]


__all__ = ['BOX', 'CHECK_BUDGET', 'Clearance', 'CollisionChecker', 'Contact', 'CYLINDER',
           'first_blocked', 'MAX_OBSTACLES', 'MAX_SWEEP_CHECKS', 'Obstacle', 'obstacle_problem',
           'ObstacleSet',
           'OBSTACLE_SHAPES', 'point_segment_distance', 'segment_box_distance',
           'segment_cylinder_distance', 'segment_segment_distance', 'self_collision_free',
           'SPHERE', 'Sweep', 'sweep', 'sweep_checks', 'travel_bound']

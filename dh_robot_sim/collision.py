"""
Collision checks of the link capsules: with each other, the floor and obstacles.

Every figure is a signed distance in m: the gap between two bodies, negative when they
overlap (then minus the depth). A capsule's distance is its segment's less its radius, so
each check is one of a segment's with another segment, a point (a sphere's centre), a box
or a cylinder, all in closed form but the cylinder's, whose distance along the segment is
minimised by golden-section search (it is convex). Vectorised over any leading axes, so
one call checks a configuration or a batch of them. Never imports rclpy.
"""

from dataclasses import dataclass
import math
import time
from typing import NamedTuple

import numpy as np

BOX, SPHERE, CYLINDER = 'box', 'sphere', 'cylinder'
OBSTACLE_SHAPES = (BOX, SPHERE, CYLINDER)
SMALLEST_OBSTACLE = 1e-4  # m: a thinner scale is refused
LARGEST_OBSTACLE = 1e3  # m: a larger scale is refused
MAX_OBSTACLES = 100  # every check costs in proportion; more are refused
SLICE_ELEMENTS = 450  # numpy keeps the interpreter's lock through loops of up to 500
DEEPER = 1e-9  # m: a pair that overlaps more than this further has gone deeper
# What one sweep may check, in units of a segment pair's check (about 0.25 us here in a
# batch): a box's costs BOX_COST of them, a cylinder's CYLINDER_COST. About 5 ms.
CHECK_BUDGET = 20000
SWEEP_SECONDS = 0.005  # of checking more parts of one move, in one call
BOX_COST = 12
CYLINDER_COST = 14
GOLDEN_STEPS = 32  # of golden-section search: the bracket shrinks to 2e-7 of the segment
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def _dot(u, v):
    return np.einsum('...i,...i->...', u, v)


def _ratio(numerator, denominator):
    """Return numerator / denominator, 0 where the denominator is 0."""
    safe = np.where(denominator > 0.0, denominator, 1.0)
    return np.where(denominator > 0.0, numerator / safe, 0.0)


def point_segment_distance(point, start, end):
    """Return the distance (m) from ``point`` to the segment start-end; arrays (..., 3)."""
    direction = end - start
    t = np.clip(_ratio(_dot(point - start, direction), _dot(direction, direction)), 0.0, 1.0)
    return np.linalg.norm(start + t[..., None] * direction - point, axis=-1)


def segment_segment_distance(p1, q1, p2, q2):
    """
    Return the distance (m) between segments p1-q1 and p2-q2; arrays (..., 3).

    The closest points by Ericson's clamping (Real-Time Collision Detection, 5.1.9),
    degenerate (zero-length and parallel) segments included.
    """
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    c, b = _dot(d1, r), _dot(d1, d2)
    denominator = a * e - b * b
    s = np.clip(_ratio(b * f - c * e, denominator), 0.0, 1.0)
    t = _ratio(b * s + f, e)
    below, above = (t < 0.0) | (e == 0.0), t > 1.0
    s = np.where(below, np.clip(_ratio(-c, a), 0.0, 1.0),
                 np.where(above, np.clip(_ratio(b - c, a), 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p1 + s[..., None] * d1 - p2 - t[..., None] * d2, axis=-1)


def segment_box_distance(start, end, half):
    """
    Return the signed distance (m) of the segment start-end from a box; arrays (..., 3).

    The box is centred at the origin of the points' frame, ``half`` its half extents. Apart,
    the exact distance: the squared distance along the segment is piecewise quadratic and
    convex, so its least value is at one piece's stationary point, clipped into the piece.
    When the segment enters the box, minus the depth of its deepest point.
    """
    start, end = np.broadcast_arrays(start, end)
    half = np.broadcast_to(half, start.shape)
    direction = end - start
    with np.errstate(divide='ignore', invalid='ignore'):
        crossings = np.concatenate([(half - start) / direction, (-half - start) / direction],
                                   axis=-1)
    crossings = np.where(np.isfinite(crossings), np.clip(crossings, 0.0, 1.0), 0.0)
    ends = np.broadcast_to(np.array([0.0, 1.0]), crossings.shape[:-1] + (2,))
    breaks = np.sort(np.concatenate([ends, crossings], axis=-1), axis=-1)  # (..., 8)
    low, high = breaks[..., :-1], breaks[..., 1:]  # the pieces, (..., 7)
    at_middle = start[..., None, :] + (0.5 * (low + high))[..., None] * direction[..., None, :]
    slope = np.where(np.abs(at_middle) > half[..., None, :], direction[..., None, :], 0.0)
    offset = start[..., None, :] - np.sign(at_middle) * half[..., None, :]
    curvature = np.einsum('...i,...i->...', slope, slope)
    stationary = np.clip(_ratio(-np.einsum('...i,...i->...', slope, offset), curvature),
                         low, high)
    points = start[..., None, :] + stationary[..., None] * direction[..., None, :]
    outside = np.maximum(np.abs(points) - half[..., None, :], 0.0)
    apart = np.sqrt(np.min(np.einsum('...i,...i->...', outside, outside), axis=-1))
    entered = apart == 0.0
    if np.any(entered):
        apart = np.array(apart)
        apart[entered] = -_deepest(start[entered], direction[entered], half[entered])
    return apart


def _deepest(start, direction, half):
    """Return the depth (m) inside the box of the segment's deepest point, 0 if none inside."""
    # inside, the depth is -max_k(|p_k| - h_k): six affine functions of t; its least value
    # is at an end or where two of them cross
    offsets = np.concatenate([start - half, -start - half], axis=-1)  # (..., 6)
    slopes = np.concatenate([direction, -direction], axis=-1)
    j, k = np.triu_indices(6, 1)
    with np.errstate(divide='ignore', invalid='ignore'):
        crossings = (offsets[..., k] - offsets[..., j]) / (slopes[..., j] - slopes[..., k])
    crossings = np.where(np.isfinite(crossings), np.clip(crossings, 0.0, 1.0), 0.0)
    ends = np.broadcast_to(np.array([0.0, 1.0]), crossings.shape[:-1] + (2,))
    candidates = np.concatenate([ends, crossings], axis=-1)  # (..., 17)
    levels = np.max(offsets[..., None, :] + candidates[..., None] * slopes[..., None, :],
                    axis=-1)
    return np.maximum(-np.min(levels, axis=-1), 0.0)


def _cylinder_sdf(points, radius, half_height):
    """Return the signed distance (m) of points (..., 3) from a z-axis cylinder at the origin."""
    radial = np.hypot(points[..., 0], points[..., 1]) - radius
    axial = np.abs(points[..., 2]) - half_height
    outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
    return outside + np.minimum(np.maximum(radial, axial), 0.0)


def segment_cylinder_distance(start, end, radius, half_height):
    """
    Return the signed distance (m) of the segment start-end from a cylinder; arrays (..., 3).

    The cylinder's axis is the z axis of the points' frame, centred at its origin. The
    signed distance of a convex body is convex along the segment, so its least value is
    bracketed and the bracket shrunk until it is 2e-7 of the segment long: by golden-section
    search, or, for a few pairs, where each numpy call costs more than its arithmetic, by
    GRID_POINTS points at a time. Apart, the distance is smooth (that of a convex body is
    differentiable outside it), so its error is of the order of the bracket squared.
    """
    direction = end - start
    shape = np.broadcast_shapes(start.shape[:-1], np.shape(radius))

    def at(t):
        return _cylinder_sdf(start[..., None, :] + t[..., None] * direction[..., None, :],
                             np.asarray(radius)[..., None], np.asarray(half_height)[..., None])

    ends = at(np.broadcast_to(np.array([0.0, 1.0]), shape + (2,))).min(axis=-1)
    if int(np.prod(shape)) * GRID_POINTS <= GRID_SIZE:
        inside = _grid_search(at, shape)
    else:
        inside = _golden_search(at, shape)
    return np.minimum(inside, ends)


GRID_POINTS = 16
GRID_SIZE = 4096  # elements of one evaluation up to which the grid search is taken
_GRID_ROUNDS = math.ceil(math.log(2e-7) / math.log(2.0 / (GRID_POINTS - 1)))


def _grid_search(at, shape):
    """Return the least value on [0, 1] of convex ``at`` (t of shape + (k,) -> values)."""
    low, width = np.zeros(shape), np.ones(shape)
    steps = np.linspace(0.0, 1.0, GRID_POINTS)
    best = np.full(shape, np.inf)
    for _ in range(_GRID_ROUNDS):
        t = low[..., None] + width[..., None] * steps
        values = at(t)
        k = np.argmin(values, axis=-1)
        best = np.minimum(best, np.take_along_axis(values, k[..., None], axis=-1)[..., 0])
        spacing = width / (GRID_POINTS - 1)
        low = np.clip(low + (k - 1) * spacing, 0.0, 1.0)
        width = np.minimum(2.0 * spacing, 1.0 - low)
    return best


def _golden_search(at, shape):
    """Return the least value on [0, 1] of convex ``at``, by golden-section search."""
    low, high = np.zeros(shape), np.ones(shape)
    inner = high - _GOLDEN * (high - low)
    outer = low + _GOLDEN * (high - low)
    f_inner, f_outer = at(inner[..., None])[..., 0], at(outer[..., None])[..., 0]
    for _ in range(GOLDEN_STEPS):
        left = f_inner < f_outer  # the least value is in [low, outer]
        high = np.where(left, outer, high)
        low = np.where(left, low, inner)
        inner, outer, f_keep = (np.where(left, high - _GOLDEN * (high - low), outer),
                                np.where(left, inner, low + _GOLDEN * (high - low)),
                                np.where(left, f_inner, f_outer))
        f_new = at(np.where(left, inner, outer)[..., None])[..., 0]
        f_inner, f_outer = np.where(left, f_new, f_keep), np.where(left, f_keep, f_new)
    return np.minimum(f_inner, f_outer)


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


def _into(inverses, points):
    """Return points (n, 3) in the frames of inverses (n, 4, 4), one each."""
    return np.squeeze(inverses[:, :3, :3] @ points[:, :, None], axis=-1) + inverses[:, :3, 3]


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
        self._box_inverse = np.array([np.linalg.inv(o.pose)
                                      for o in self._boxes]).reshape(-1, 4, 4)
        self._box_half = np.array([o.size for o in self._boxes]).reshape(-1, 3) / 2.0
        self._sphere_centre = np.array([o.pose[:3, 3] for o in self._spheres]).reshape(-1, 3)
        self._sphere_radius = np.array([o.size[0] / 2.0 for o in self._spheres])
        self._cylinder_inverse = np.array([np.linalg.inv(o.pose)
                                           for o in self._cylinders]).reshape(-1, 4, 4)
        self._cylinder_radius = np.array([o.size[0] / 2.0 for o in self._cylinders])
        self._cylinder_half = np.array([o.size[2] / 2.0 for o in self._cylinders])
        # the radius of each solid's bounding sphere, about its centre
        self._box_reach = np.linalg.norm(self._box_half, axis=-1)
        self._cylinder_reach = np.hypot(self._cylinder_radius, self._cylinder_half)
        # Pairs in the order of distances(): the self pairs, the floor's, then each body
        # against each sphere, box and cylinder. Named only when asked for (pair()): a
        # 100-joint arm has 4,851 self pairs.
        self._solids = self._spheres + self._boxes + self._cylinders
        self._floor_pairs = len(model.floor_bodies) if self.floor else 0
        bodies = np.arange(len(model))
        # the robot's bodies of each pair; -1: the other is the floor or an obstacle
        self._pair_bodies = np.concatenate(
            [model.self_pairs.reshape(-1, 2)]
            + [np.stack([firsts, np.full(len(firsts), -1)], axis=1) for firsts in (
                model.floor_bodies if self.floor else bodies[:0],
                *(np.repeat(bodies, len(group))
                  for group in (self._spheres, self._boxes, self._cylinders)))]).astype(int)
        self.pair_count = len(self._pair_bodies)
        # what checking one configuration costs, in CHECK_BUDGET units (at least 1)
        self.cost = max(1, self.pair_count + len(model) * (
            (BOX_COST - 1) * len(self._boxes) + (CYLINDER_COST - 1) * len(self._cylinders)))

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

        ``frames``: robot.frames(q) or a stack of them, (..., dof+1, 4, 4). A box or a
        cylinder farther from a link than the smallest distance found (and than touching),
        by its bounding sphere, is not measured: its pair gets that lower bound, which
        changes neither the smallest distance nor any verdict. ``exact``: measure every
        pair all the same.
        """
        segments = self.model.segments(frames)  # (..., B, 2, 3)
        if not self.pair_count:
            return np.zeros(segments.shape[:-3] + (0,))
        starts, ends = segments[..., 0, :], segments[..., 1, :]
        radius = self._radius
        parts = []
        j, k = self.model.self_pairs.T
        if len(j):
            # In slices that numpy runs through without letting the interpreter's lock go:
            # each time it does, a helper busy in Python (a dense ~/workspace) may keep it up
            # to the switch interval, and a 2 ms check of 4,851 pairs took 230 ms beside one.
            rows = max(16, SLICE_ELEMENTS // (3 * int(np.prod(starts.shape[:-2], dtype=int))))
            parts.append(np.concatenate([segment_segment_distance(
                starts[..., j[at:at + rows], :], ends[..., j[at:at + rows], :],
                starts[..., k[at:at + rows], :], ends[..., k[at:at + rows], :]) - 2.0 * radius
                for at in range(0, len(j), rows)], axis=-1))
        if self.floor and len(self.model.floor_bodies):
            lifted = self.model.floor_bodies
            parts.append(np.minimum(starts[..., lifted, 2], ends[..., lifted, 2]) - radius)
        if self._spheres:
            parts.append((point_segment_distance(self._sphere_centre, starts[..., :, None, :],
                                                 ends[..., :, None, :])
                          - self._sphere_radius - radius).reshape(starts.shape[:-2] + (-1,)))
        solids = [(self._box_inverse, self._box_reach, self._box_exact),
                  (self._cylinder_inverse, self._cylinder_reach, self._cylinder_exact)]
        centred = [(inverse, reach, measure, point_segment_distance(
            self._centre(inverse), starts[..., :, None, :], ends[..., :, None, :]) - radius)
            for inverse, reach, measure in solids if len(inverse)]
        # every pair's distance is at most its distance to the solid's centre
        known = [part.min(axis=-1) for part in parts] + [
            near.reshape(near.shape[:-2] + (-1,)).min(axis=-1) for *_, near in centred]
        threshold = np.maximum(np.min(known, axis=0), 0.0) if known else None
        for inverse, reach, measure, near in centred:
            values = near - reach
            wanted = np.ones(values.shape, dtype=bool) if exact else (
                values <= threshold[..., None, None])
            if np.any(wanted):
                chosen = np.nonzero(wanted)
                values[chosen] = measure(inverse[chosen[-1]], starts[chosen[:-1]],
                                         ends[chosen[:-1]], chosen[-1]) - radius
            parts.append(values.reshape(starts.shape[:-2] + (-1,)))
        return np.concatenate(parts, axis=-1)

    @staticmethod
    def _centre(inverse):
        """Return the centres (K, 3) of solids given their inverse poses (K, 4, 4)."""
        rotation = inverse[:, :3, :3]
        return -np.squeeze(rotation.transpose(0, 2, 1) @ inverse[:, :3, 3:4], axis=-1)

    def _box_exact(self, inverse, starts, ends, which):
        a, b = _into(inverse, starts), _into(inverse, ends)
        return segment_box_distance(a, b, self._box_half[which])

    def _cylinder_exact(self, inverse, starts, ends, which):
        a, b = _into(inverse, starts), _into(inverse, ends)
        return segment_cylinder_distance(a, b, self._cylinder_radius[which],
                                         self._cylinder_half[which])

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

    Enough that no point of a body moves more than ``radius`` (m) from one to the next.
    """
    travel = travel_bound(robot, start, end)
    if not math.isfinite(travel):
        return 1
    return max(1, math.ceil(travel / radius))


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
           'first_blocked', 'MAX_OBSTACLES', 'Obstacle', 'obstacle_problem', 'ObstacleSet',
           'OBSTACLE_SHAPES', 'point_segment_distance', 'segment_box_distance',
           'segment_cylinder_distance', 'segment_segment_distance', 'self_collision_free',
           'SPHERE', 'Sweep', 'sweep', 'sweep_checks', 'travel_bound']

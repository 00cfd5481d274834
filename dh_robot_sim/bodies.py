"""
The robot's solid bodies: one capsule per link, rigid in one D-H frame.

A capsule is a segment swept by a ball of ``radius``. Each link is the segment between
consecutive frame origins, in the frame it is rigid in, so that the markers, the URDF's
``<visual>`` and ``<collision>`` and the collision checker all pose the same bodies:

- a revolute row's link joins origin i-1 to origin i. Standard D-H: rigid in frame i, or in
  frame i-1 when a_i = 0 (both ends lie on the joint's axis); modified: rigid in frame i-1.
- a prismatic row's link changes length with q, which no rigid body does. It is two bodies
  rigid in the frame before the joint: the rail along the joint's axis over the whole
  stroke (and back to the axis's foot), and the fixed offset a. A standard row's offset
  follows the carriage, so it is rigid in frame i.
- the tool's offset, origin n to the tool point, is rigid in frame n.

Zero-length segments are left out. Frames and points are in m; bodies are named by the
URDF link (``link<k>``) of their frame. Never imports rclpy.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from .kinematics import rot_x, translation
from .robot import STANDARD

LINK_RADIUS_PER_SIZE = 0.0125  # of max(reach, 0.2): the markers' link lines, 2.5% wide
JOINT_RADIUS_PER_SIZE = 0.04  # a revolute joint's cylinder
JOINT_LENGTH_PER_SIZE = 0.12
CARRIAGE_PER_JOINT_RADIUS = 1.6  # a prismatic joint's cube: its edge
SMALLEST_SIZE = 0.2  # m: the size of any robot smaller than this, as the markers take it
SHORTEST_LINK = 1e-9  # m: a shorter segment is no body


def robot_size(robot):
    """Return the robot's drawing size (m): its reach, at least SMALLEST_SIZE."""
    return max(robot.reach, SMALLEST_SIZE)


def default_link_radius(robot):
    """Return the capsule radius (m) the markers draw the links with: 1.25% of the size."""
    return LINK_RADIUS_PER_SIZE * robot_size(robot)


@dataclass(frozen=True, slots=True, eq=False)
class Capsule:
    """
    One link body: the segment ``start`` - ``end`` (3,) in D-H frame ``frame``, swept by a ball.

    ``name`` is the URDF link of that frame, ``link<frame>``; ``radius`` in m.
    """

    name: str
    frame: int
    start: np.ndarray
    end: np.ndarray
    radius: float

    @property
    def length(self):
        """Return the length of the segment (m)."""
        return float(np.linalg.norm(self.end - self.start))


def _segments(robot):
    """Yield (frame, start, end) of every link segment of ``robot``, base to tool: start first."""
    origin = np.zeros(3)
    standard = robot.convention == STANDARD
    for i in range(robot.dof):
        d, a, alpha = robot.d[i], robot.a[i], robot.alpha[i]
        offset = robot.joint_offset[i]
        if robot.is_revolute[i]:
            if not standard:
                # origin i in frame i-1, whatever theta_i: Rx(alpha) Tx(a) Rz(theta) Tz(d)
                yield i, origin, (rot_x(alpha) @ translation(a, 0.0, d))[:3, 3]
            elif a == 0.0:
                yield i, origin, np.array([0.0, 0.0, d])
            else:
                # origin i-1 in frame i, whatever theta_i: (Rz(theta) Tz(d) Tx(a) Rx(alpha))^-1
                yield i + 1, (rot_x(-alpha) @ translation(-a, 0.0, -d))[:3, 3], origin
            continue
        stroke = (min(0.0, robot.lower[i] + offset), max(0.0, robot.upper[i] + offset))
        if standard:
            yield i, np.array([0.0, 0.0, stroke[0]]), np.array([0.0, 0.0, stroke[1]])
            yield i + 1, origin, np.array([-a, 0.0, 0.0])
        else:
            foot = np.array([a, 0.0, 0.0])
            axis = rot_x(alpha)[:3, 2]
            yield i, origin, foot
            yield i, foot + stroke[0] * axis, foot + stroke[1] * axis
    yield robot.dof, origin, np.asarray(robot.tool[:3, 3], dtype=float)


def link_capsules(robot, radius=None):
    """
    Return the robot's link bodies (Capsule), base to tool, zero-length ones left out.

    ``radius`` in m; default_link_radius(robot) when None.
    """
    radius = default_link_radius(robot) if radius is None else float(radius)
    return [Capsule(f'link{frame}', frame, np.asarray(start, dtype=float),
                    np.asarray(end, dtype=float), radius)
            for frame, start, end in _segments(robot)
            if np.linalg.norm(np.subtract(end, start)) > SHORTEST_LINK]


class Shape(NamedTuple):
    """
    One URDF primitive: ``kind`` 'cylinder', 'sphere' or 'box' in URDF link ``link``.

    ``origin``: 4x4 link <- shape, a cylinder along its z; ``size``: a cylinder's
    (radius, length), a sphere's (radius,), a box's (x, y, z) edges, in m.
    """

    link: str
    kind: str
    origin: np.ndarray
    size: tuple


def frame_along(start, end):
    """Return the 4x4 frame at the midpoint of start-end whose z runs from start to end."""
    (x0, y0, z0), (x1, y1, z1) = start.tolist(), end.tolist()
    length = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2)
    a = ((x1 - x0) / length, (y1 - y0) / length, (z1 - z0) / length)
    # x: the axis least along the segment, crossed with it and made unit
    least = min(range(3), key=lambda i: abs(a[i]))
    h = tuple(1.0 if i == least else 0.0 for i in range(3))
    x = (h[1] * a[2] - h[2] * a[1], h[2] * a[0] - h[0] * a[2], h[0] * a[1] - h[1] * a[0])
    norm = math.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2)
    x = (x[0] / norm, x[1] / norm, x[2] / norm)
    y = (a[1] * x[2] - a[2] * x[1], a[2] * x[0] - a[0] * x[2], a[0] * x[1] - a[1] * x[0])
    return np.array([[x[0], y[0], a[0], (x0 + x1) / 2.0],
                     [x[1], y[1], a[1], (y0 + y1) / 2.0],
                     [x[2], y[2], a[2], (z0 + z1) / 2.0],
                     [0.0, 0.0, 0.0, 1.0]])


def _at(point):
    frame = np.eye(4)
    frame[:3, 3] = point
    return frame


def capsule_shapes(capsule):
    """Return a capsule as URDF primitives, which have no capsule: a cylinder, two spheres."""
    return [Shape(capsule.name, 'cylinder', frame_along(capsule.start, capsule.end),
                  (capsule.radius, capsule.length)),
            Shape(capsule.name, 'sphere', _at(capsule.start), (capsule.radius,)),
            Shape(capsule.name, 'sphere', _at(capsule.end), (capsule.radius,))]


def joint_shapes(robot):
    """
    Return each joint's drawing as a Shape, in the URDF link it is rigid in, at its origin.

    A revolute joint: a cylinder about its axis, at the origin of the frame it turns about
    (frame i-1 standard, frame i modified). A prismatic joint: a cube, the carriage, in the
    link that slides (standard: link<i-1>_<joint name>; modified: frame i).
    """
    size = robot_size(robot)
    radius = JOINT_RADIUS_PER_SIZE * size
    edge = CARRIAGE_PER_JOINT_RADIUS * radius
    shapes = []
    for i, name in enumerate(robot.joint_names):
        standard = robot.convention == STANDARD
        if robot.is_revolute[i]:
            link = f'link{i}' if standard else f'link{i + 1}'
            shapes.append(Shape(link, 'cylinder', np.eye(4),
                                (radius, JOINT_LENGTH_PER_SIZE * size)))
        else:
            link = f'link{i}_{name}' if standard else f'link{i + 1}'
            shapes.append(Shape(link, 'box', np.eye(4), (edge, edge, edge)))
    return shapes


class BodyModel:
    """
    The link capsules of a robot as arrays, and which of them may collide.

    ``self_pairs`` (P x 2 indices into ``capsules``): bodies two or more moving joints
    apart (their frames differ by two or more) that are not consecutive in the chain,
    since consecutive bodies share the joint point between them. ``floor_bodies``: the
    bodies not rigid in frame 0, which stands on the floor.
    """

    def __init__(self, robot, radius=None):
        self.robot = robot
        self.capsules = link_capsules(robot, radius)
        self.radius = default_link_radius(robot) if radius is None else float(radius)
        self.names = [capsule.name for capsule in self.capsules]
        count = len(self.capsules)
        self.frames = np.array([capsule.frame for capsule in self.capsules], dtype=int)
        self.starts = np.array([capsule.start for capsule in self.capsules]).reshape(count, 3)
        self.ends = np.array([capsule.end for capsule in self.capsules]).reshape(count, 3)
        j, k = np.triu_indices(count, 2)
        apart = np.abs(self.frames[k] - self.frames[j]) >= 2
        self.self_pairs = np.stack([j[apart], k[apart]], axis=1).reshape(-1, 2)
        self.floor_bodies = np.flatnonzero(self.frames != 0)

    def __len__(self):
        """Return the number of bodies."""
        return len(self.capsules)

    def segments(self, frames):
        """
        Return the bodies' segments in the world, (..., B, 2, 3) in m.

        ``frames`` is robot.frames(q), (dof+1) x 4 x 4, or a stack of them (..., dof+1, 4, 4).
        """
        frames = np.asarray(frames, dtype=float)[..., self.frames, :, :]
        rotation, origin = frames[..., :3, :3], frames[..., :3, 3]
        starts = np.einsum('...ij,...j->...i', rotation, self.starts) + origin
        ends = np.einsum('...ij,...j->...i', rotation, self.ends) + origin
        return np.stack([starts, ends], axis=-2)


__all__ = ['BodyModel', 'Capsule', 'capsule_shapes', 'default_link_radius', 'joint_shapes',
           'link_capsules', 'robot_size', 'Shape']

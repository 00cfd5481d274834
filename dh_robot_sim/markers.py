"""
The seed's drawing of a robot as plain data: one MarkerSpec per RViz marker.

Cylinders for revolute joints, prisms (with their rail) for prismatic joints, thick
lines between frame origins, a green cone under frame 0, a gripper at the end effector,
the red end-effector point projected onto the ground and two back walls, the room
itself, optional frame axes and the n/o/a/P readout. All coordinates are in the world
frame (the node's frame_id), in meters. Never imports rclpy.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence

import numpy as np

from .bodies import (BodyModel, CARRIAGE_PER_JOINT_RADIUS, JOINT_LENGTH_PER_SIZE,
                     JOINT_RADIUS_PER_SIZE, robot_size)
from .kinematics import rot_z, STANDARD

GREEN = (0.1, 0.65, 0.2, 1.0)
RED = (0.9, 0.05, 0.05, 1.0)
DARK_RED = (0.55, 0.0, 0.0, 0.9)
REVOLUTE_BLUE = (0.2, 0.4, 0.85, 1.0)
PRISMATIC_ORANGE = (1.0, 0.55, 0.1, 1.0)
RAIL_GREY = (0.35, 0.35, 0.35, 0.8)
LINK_GREY = (0.6, 0.6, 0.62, 1.0)
COLLIDING_RED = (1.0, 0.1, 0.1, 1.0)
GRIPPER_GREY = (0.25, 0.25, 0.28, 1.0)
ROOM_GREY = (0.55, 0.55, 0.55, 0.5)
TEXT_WHITE = (1.0, 1.0, 1.0, 1.0)
AXIS_COLOURS = ((1.0, 0.0, 0.0, 1.0), (0.0, 0.8, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0))
AXIS_POINT_COLOURS = tuple(c for c in AXIS_COLOURS for _ in range(2))  # x, y, z line pairs
CONE_SEGMENTS = 24
MARKER_KINDS = ('CYLINDER', 'CUBE', 'SPHERE', 'SPHERE_LIST', 'LINE_LIST', 'TRIANGLE_LIST',
                'TEXT_VIEW_FACING', 'POINTS')  # visualization_msgs/Marker type names used
IDENTITY = np.eye(4)


@dataclass(frozen=True, slots=True, eq=False)
class MarkerSpec:
    """
    One marker as plain data.

    kind: an RViz marker type name ('CYLINDER', 'CUBE', 'SPHERE', 'SPHERE_LIST',
    'LINE_LIST', 'TRIANGLE_LIST', 'TEXT_VIEW_FACING', 'POINTS'); pose: 4x4 world <- marker;
    scale: (x, y, z) in m; color: (r, g, b, a); points: K x 3 in the marker frame, or None;
    text: str or None;
    moving_points: True when the points change with q (otherwise only the pose does);
    colors: one (r, g, b, a) per point, or None for ``color`` throughout; static: True when
    nothing about it changes with q (the room, the base), so a move need not resend it.
    """

    ns: str
    id: int  # noqa: A003 - the field of visualization_msgs/Marker
    kind: str
    pose: np.ndarray
    scale: tuple
    color: tuple
    points: Optional[np.ndarray] = None
    text: Optional[str] = None
    moving_points: bool = False
    colors: Optional[Sequence] = None
    static: bool = False

    def __post_init__(self):
        """Hold the scale as three floats."""
        object.__setattr__(self, 'scale', tuple(float(v) for v in self.scale))

    def __repr__(self):
        """Return ns/id and kind."""
        return f'MarkerSpec({self.ns}/{self.id} {self.kind})'


def readout_text(transform):
    """Return the seed's n, o, a, P panel of a 4x4 pose, 3 decimals, one vector a line."""
    shown = np.round(transform[:3, :], 3) + 0.0  # + 0.0 turns -0.000 into 0.000
    return '\n'.join(f'{name}: {shown[0, k]: .3f} {shown[1, k]: .3f} {shown[2, k]: .3f}'
                     for k, name in enumerate(('n', 'o', 'a', 'P')))


def world_points(spec):
    """Return a MarkerSpec's points in the world frame (K x 3, m)."""
    return spec.points @ spec.pose[:3, :3].T + spec.pose[:3, 3]


def room_of(specs):
    """
    Return the room box (min, max corners, m) of standing markers.

    The box of the 'room' lines when there are any, else of every point and marker origin,
    padded by 5%; a unit box around the origin when there is nothing.
    """
    room = [world_points(s) for s in specs if s.ns == 'room' and s.points is not None]
    points = room or [world_points(s) if s.points is not None else s.pose[None, :3, 3]
                      for s in specs]
    if not points:
        return -np.ones(3), np.ones(3)
    cloud = np.vstack(points)
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    pad = 0.05 * max(float(np.max(high - low)), 0.1)
    return (low, high) if room else (low - pad, high + pad)


ROBOT_PARTS = ('base', 'joints', 'links', 'end_effector')


def robot_view(specs):
    """
    Return (centre (3,), distance) of a camera that frames the robot's own parts, in m.

    The parts are the cone, joints, links and tool (not the room, the projections or the
    readout); the distance is about two and a half times their largest extent, so that a
    small arm fills a fair part of the view. None when no part is standing.
    """
    points = [world_points(s) if s.points is not None else s.pose[None, :3, 3]
              for s in specs if s.ns in ROBOT_PARTS]
    if not points:
        return None
    cloud = np.vstack(points)
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    return (low + high) / 2.0, 2.5 * max(float(np.max(high - low)), 0.1)


def _translated(transform, offset):
    """Return ``transform`` moved by ``offset`` (3,) expressed in its own frame."""
    moved = transform.copy()
    moved[:3, 3] = transform[:3, :3] @ offset + transform[:3, 3]
    return moved


def _at(position):
    """Return the 4x4 pure translation to ``position``."""
    transform = np.eye(4)
    transform[:3, 3] = position
    return transform


def cone_triangles(radius, height, segments=CONE_SEGMENTS):
    """
    Return a closed cone as a TRIANGLE_LIST: (6 * segments) x 3 points, outward winding.

    Apex at the origin, base disc at z = -height; every triangle's vertices run
    counter-clockwise seen from outside, so its right-hand normal points out.
    """
    angles = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    rim = np.column_stack([radius * np.cos(angles), radius * np.sin(angles),
                           np.full(segments + 1, -height)])
    apex = np.zeros(3)
    centre = np.array([0.0, 0.0, -height])
    triangles = []
    for k in range(segments):
        triangles += [rim[k], rim[k + 1], apex]
        triangles += [centre, rim[k + 1], rim[k]]
    return np.array(triangles)


class RobotScene:
    """
    The marker set of one robot: sizes and room fixed at construction, poses per q.

    ``markers(q)`` always returns the same markers (ns, id, kind) in the same order for a
    given robot and options; only poses, points and text change with q.
    """

    def __init__(self, robot, show_frames=False, show_readout=True, bodies=None):
        self.robot = robot
        self.show_frames = show_frames
        self.show_readout = show_readout
        self.bodies = BodyModel(robot) if bodies is None else bodies
        size = robot_size(robot)
        self.size = size
        self.joint_radius = JOINT_RADIUS_PER_SIZE * size
        self.joint_length = JOINT_LENGTH_PER_SIZE * size
        self.link_width = 2.0 * self.bodies.radius
        self.cone_height = 0.15 * size
        self.cone = cone_triangles(0.12 * size, self.cone_height)
        self.gripper = 0.08 * size
        origin = robot.base[:3, 3]
        half = 1.1 * size
        self.ground_z = origin[2] - self.cone_height
        self.room_min = np.array([origin[0] - half, origin[1] - half, self.ground_z])
        self.room_max = np.array([origin[0] + half, origin[1] + half, origin[2] + half])
        self.room_lines = self._room_lines()

    # ------------------------------------------------------------------ fixed geometry
    def _room_lines(self):
        """Return the ground grid and the two back walls (x = min, y = max) as line pairs."""
        (x0, y0, z0), (x1, y1, z1) = self.room_min, self.room_max
        steps = np.linspace(0.0, 1.0, 11)
        lines = []
        for t in steps:
            x, y, z = x0 + t * (x1 - x0), y0 + t * (y1 - y0), z0 + t * (z1 - z0)
            lines += [(x, y0, z0), (x, y1, z0), (x0, y, z0), (x1, y, z0)]  # ground grid
            lines += [(x0, y, z0), (x0, y, z1), (x0, y0, z), (x0, y1, z)]  # wall x = x0
            lines += [(x, y1, z0), (x, y1, z1), (x0, y1, z), (x1, y1, z)]  # wall y = y1
        return np.array(lines)

    def projections(self, point):
        """Return the projections of ``point`` onto the ground, wall x = min and wall y = max."""
        ground = np.array([point[0], point[1], self.ground_z])
        back = np.array([self.room_min[0], point[1], point[2]])
        side = np.array([point[0], self.room_max[1], point[2]])
        return ground, back, side

    # ------------------------------------------------------------------ per configuration
    def joint_axes(self, frames, q):
        """
        Return, per joint, the 4x4 frame whose z is the joint's axis and whose origin is on it.

        Standard D-H: joint i moves about z_{i-1} at origin i-1; modified: about z_i at
        origin i. For a prismatic joint the origin is the carriage (the moving end).
        """
        robot = self.robot
        axes = []
        for i in range(robot.dof):
            if robot.convention == STANDARD:
                axis = frames[i].copy()
                if not robot.is_revolute[i]:
                    d = q[i] + robot.joint_offset[i]
                    axis = _translated(axis @ rot_z(robot.theta[i]), np.array([0, 0, d]))
            else:
                axis = frames[i + 1]
            axes.append(axis)
        return axes

    def markers(self, q, colliding=frozenset()):
        """
        Return the list of MarkerSpec of the robot at configuration ``q`` (rad / m).

        The links are the bodies of ``self.bodies``; those whose index is in ``colliding``
        are drawn red.
        """
        robot = self.robot
        frames = robot.frames(q)
        tool = frames[-1] @ robot.tool
        specs = self._joint_markers(frames, q)
        specs.append(self._links_marker(frames, colliding))
        specs.append(MarkerSpec('base', 0, 'TRIANGLE_LIST', robot.base, (1.0, 1.0, 1.0),
                                GREEN, self.cone, static=True))
        specs.extend(self._gripper_markers(tool))
        specs.extend(self._projection_markers(tool[:3, 3]))
        specs.append(MarkerSpec('room', 0, 'LINE_LIST', IDENTITY, (0.003 * self.size,) * 3,
                                ROOM_GREY, self.room_lines, static=True))
        if self.show_frames:
            specs.append(self._frame_axes_marker(frames))
        if self.show_readout:
            specs.append(self._readout_marker(tool))
        return specs

    def _joint_markers(self, frames, q):
        """
        Return the joints' markers at ``q``, from the D-H ``frames`` (world, m).

        A blue cylinder along a revolute joint's axis; an orange cube at a prismatic
        joint's carriage, and its rail from joint_min to joint_max (ids dof + i).
        """
        robot = self.robot
        specs = []
        for i, axis in enumerate(self.joint_axes(frames, q)):
            if robot.is_revolute[i]:
                specs.append(MarkerSpec('joints', i, 'CYLINDER', axis,
                                        (2 * self.joint_radius, 2 * self.joint_radius,
                                         self.joint_length), REVOLUTE_BLUE))
                continue
            cube = CARRIAGE_PER_JOINT_RADIUS * self.joint_radius
            specs.append(MarkerSpec('joints', i, 'CUBE', axis, (cube, cube, cube),
                                    PRISMATIC_ORANGE))
            offset = robot.joint_offset[i]
            rail_frame = _translated(axis, np.array([0.0, 0.0, -(q[i] + offset)]))
            rail = np.array([[0.0, 0.0, robot.lower[i] + offset],
                             [0.0, 0.0, robot.upper[i] + offset]])
            specs.append(MarkerSpec('joints', robot.dof + i, 'LINE_LIST', rail_frame,
                                    (0.3 * self.link_width,) * 3, RAIL_GREY, rail))
        return specs

    def _links_marker(self, frames, colliding):
        """Return the links as one LINE_LIST in the world, those in ``colliding`` red."""
        link_points = self.bodies.segments(frames).reshape(-1, 3)
        link_colours = [COLLIDING_RED if k in colliding else LINK_GREY
                        for k in range(len(self.bodies)) for _ in range(2)]
        return MarkerSpec('links', 0, 'LINE_LIST', IDENTITY, (self.link_width,) * 3,
                          LINK_GREY, link_points, moving_points=True, colors=link_colours)

    def _gripper_markers(self, tool):
        """Return the gripper at the 4x4 tool pose ``tool``: its palm and two fingers (cubes)."""
        size = self.gripper
        palm = ((0.0, 0.0, 0.1 * size), (0.25 * size, 1.0 * size, 0.2 * size))
        finger_scale = (0.2 * size, 0.12 * size, 0.8 * size)
        left = ((0.0, 0.4 * size, 0.6 * size), finger_scale)
        right = ((0.0, -0.4 * size, 0.6 * size), finger_scale)
        return [MarkerSpec('end_effector', k, 'CUBE', _translated(tool, np.array(offset)),
                           scale, GRIPPER_GREY)
                for k, (offset, scale) in enumerate((palm, left, right))]

    def _projection_markers(self, point):
        """
        Return the end-effector ``point`` (world, m) in red, and its shadows on the room.

        One marker for the three shadows: each marker costs rclpy about as much as its
        points do, and a move resends them all; one more for the lines from the point.
        """
        shadows = self.projections(point)
        return [
            MarkerSpec('projection', 0, 'SPHERE', _at(point), (0.06 * self.size,) * 3, RED),
            MarkerSpec('projection', 1, 'SPHERE_LIST', IDENTITY, (0.035 * self.size,) * 3,
                       DARK_RED, np.array(shadows), moving_points=True),
            MarkerSpec('projection', 2, 'LINE_LIST', IDENTITY, (0.004 * self.size,) * 3,
                       DARK_RED, np.array([p for s in shadows for p in (point, s)]),
                       moving_points=True)]

    def _frame_axes_marker(self, frames):
        """Return every D-H frame's x, y, z axes as red, green, blue line pairs in the world."""
        length = 0.1 * self.size
        tips = frames[:, :3, 3][:, None, :] + length * frames[:, :3, :3].transpose(0, 2, 1)
        starts = np.repeat(frames[:, None, :3, 3], 3, axis=1)
        axis_points = np.stack([starts, tips], axis=2).reshape(-1, 3)
        return MarkerSpec('frames', 0, 'LINE_LIST', IDENTITY, (0.006 * self.size,) * 3,
                          AXIS_COLOURS[0], axis_points, moving_points=True,
                          colors=AXIS_POINT_COLOURS * len(frames))

    def _readout_marker(self, tool):
        """Return the n, o, a, P readout of the 4x4 tool pose, in the room's top back corner."""
        corner = np.array([self.room_min[0], self.room_max[1], self.room_max[2]])
        return MarkerSpec('readout', 0, 'TEXT_VIEW_FACING', _at(corner),
                          (0.045 * self.size,) * 3, TEXT_WHITE, text=readout_text(tool))


__all__ = ['MARKER_KINDS', 'MarkerSpec', 'RobotScene', 'cone_triangles', 'readout_text']

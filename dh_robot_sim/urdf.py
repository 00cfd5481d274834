"""
URDF from a D-H table, and the poses of its joints: TF for every D-H frame.

dh_sim_node publishes /tf from these joints itself; robot_state_publisher gives the same
from the URDF text.

Links: ``<root>`` (the world frame), ``link0`` (D-H frame 0), ..., ``link<n>``
(D-H frame n), ``tool``. Each D-H row becomes one revolute or prismatic joint with
the row's joint name and limits; its origin absorbs the joint offset, so the URDF joint
position is the joint value q. A standard row moves before its constant part, so it
gets one extra link, ``link<i-1>_<joint name>``, between the moving joint and the fixed
joint Tx(a) Rx(alpha); a modified row moves last and needs none.
"""

import re
from typing import NamedTuple, Optional
from xml.sax.saxutils import quoteattr

import numpy as np

from .bodies import BodyModel, capsule_shapes, joint_shapes
from .kinematics import matrix_to_quaternion, matrix_to_rpy, rot_x, rot_z, translation
from .markers import LINK_GREY, PRISMATIC_ORANGE, REVOLUTE_BLUE
from .robot import STANDARD


_IDENTITY_RPY = '0.0 0.0 0.0'


def _origin(transform):
    """Return the URDF <origin> element of a 4x4 transform (xyz in m, rpy in rad)."""
    xyz = ' '.join(map(repr, transform[:3, 3].tolist()))
    rotation = transform[:3, :3]
    if (rotation == np.eye(3)).all():  # the spheres and joints of the links
        rpy = _IDENTITY_RPY
    else:
        rpy = ' '.join(map(repr, np.asarray(matrix_to_rpy(rotation), dtype=float).tolist()))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


MATERIALS = (('link_grey', LINK_GREY), ('revolute_blue', REVOLUTE_BLUE),
             ('prismatic_orange', PRISMATIC_ORANGE))


def _geometry(shape):
    """Return the URDF <geometry> of a Shape."""
    if shape.kind == 'cylinder':
        radius, length = shape.size
        return f'<geometry><cylinder radius="{radius!r}" length="{length!r}"/></geometry>'
    if shape.kind == 'sphere':
        return f'<geometry><sphere radius="{shape.size[0]!r}"/></geometry>'
    return '<geometry><box size="{}"/></geometry>'.format(' '.join(map(repr, shape.size)))


def _link(name, visuals=(), collisions=()):
    """Return a URDF <link> with (Shape, material name) ``visuals`` and Shape ``collisions``."""
    if not visuals and not collisions:
        return f'  <link name={quoteattr(name)}/>'
    lines = [f'  <link name={quoteattr(name)}>']
    lines += [f'    <visual>{_origin(shape.origin)}{_geometry(shape)}'
              f'<material name="{material}"/></visual>' for shape, material in visuals]
    lines += [f'    <collision>{_origin(shape.origin)}{_geometry(shape)}</collision>'
              for shape in collisions]
    return '\n'.join(lines + ['  </link>'])


def _joint_element(joint, limits=None):
    """Return the URDF <joint> of ``joint``; a moving one's ``limits`` = (lower, upper, v, e)."""
    lines = [f'  <joint name={quoteattr(joint.name)} type="{joint.kind}">',
             f'    <parent link={quoteattr(joint.parent)}/><child link={quoteattr(joint.child)}/>',
             f'    {_origin(joint.origin)}']
    if limits is not None:
        lower, upper, velocity, effort = (repr(float(value)) for value in limits)
        lines += ['    <axis xyz="0 0 1"/>',
                  f'    <limit lower="{lower}" upper="{upper}" effort="{effort}" '
                  f'velocity="{velocity}"/>']
    return '\n'.join(lines + ['  </joint>'])


class UrdfJoint(NamedTuple):
    """One joint of the URDF: ``origin`` is parent <- child at joint value 0 (4x4, m)."""

    name: str
    kind: str  # 'fixed', 'revolute' or 'prismatic' (about or along the child's z)
    parent: str
    child: str
    origin: np.ndarray
    row: Optional[int]  # the D-H row (0-based) of a moving joint; None for a fixed one


def urdf_joints(robot, root_link='world'):
    """
    Return the joints of the URDF of ``robot`` (UrdfJoint), from ``root_link`` outwards.

    Each moving joint's origin carries the constant part of its D-H row and its axis is z,
    so that composing them at joint positions q gives robot.fk(q) (root_link <- tool), in
    both conventions. A standard row moves before its constant part, so its moving joint
    ends in an extra link and a fixed joint carries Tx(a) Rx(alpha).
    """
    joints = [UrdfJoint('base_joint', 'fixed', root_link, 'link0', robot.base, None)]
    for i in range(robot.dof):
        revolute = bool(robot.is_revolute[i])
        offset = float(robot.joint_offset[i])
        along_z = (translation(0.0, 0.0, robot.d[i]) @ rot_z(offset) if revolute
                   else rot_z(robot.theta[i]) @ translation(0.0, 0.0, offset))
        twist = translation(robot.a[i], 0.0, 0.0) @ rot_x(robot.alpha[i])
        parent, child, kind = f'link{i}', f'link{i + 1}', robot.joint_types[i]
        if robot.convention == STANDARD:
            moved = f'link{i}_{robot.joint_names[i]}'
            joints += [UrdfJoint(robot.joint_names[i], kind, parent, moved, along_z, i),
                       UrdfJoint(f'link{i + 1}_fixed', 'fixed', moved, child, twist, None)]
        else:
            joints.append(UrdfJoint(robot.joint_names[i], kind, parent, child,
                                    twist @ along_z, i))
    joints.append(UrdfJoint('tool_joint', 'fixed', f'link{robot.dof}', 'tool', robot.tool,
                            None))
    return joints


FRAME_ID = re.compile(r'[A-Za-z_][A-Za-z0-9_]{0,63}(/[A-Za-z_][A-Za-z0-9_]{0,63}){0,3}')


def link_names(robot):
    """Return the names of the links robot_to_urdf makes for ``robot``, the root excepted."""
    names = {f'link{i}' for i in range(robot.dof + 1)} | {'tool'}
    if robot.convention == STANDARD:
        names |= {f'link{i}_{joint}' for i, joint in enumerate(robot.joint_names)}
    return names


def frame_problem(name, value):
    """Return why ``value`` (parameter ``name``) is not a TF frame name, or None."""
    if not isinstance(value, str) or not FRAME_ID.fullmatch(value):
        return (f'{name} {str(value)[:70]!r} is not a frame name (letters, digits and _, '
                'not starting with a digit, up to four parts joined by /)')
    return None


def root_link_problem(robot, root_link):
    """Return why ``root_link`` (the node's frame_id) cannot root robot's URDF, or None."""
    problem = frame_problem('frame_id', root_link)
    if problem:
        return problem
    if root_link in link_names(robot):
        return f"frame_id '{root_link}' is the name of one of the robot's own links"
    return None


URDF_VELOCITY = 1.0  # rad/s or m/s: a joint's <limit velocity> without max_joint_velocity
URDF_EFFORT = 100.0  # N m or N: every moving joint's <limit effort>; the simulator has no load


def urdf_velocities(limits, dof):
    """Return each joint's URDF velocity limit: ``limits`` (rad/s or m/s) where finite."""
    if limits is None:
        return np.full(dof, URDF_VELOCITY)
    limits = np.broadcast_to(np.asarray(limits, dtype=float), (dof,))
    return np.where(np.isfinite(limits) & (limits > 0.0), limits, URDF_VELOCITY)


def link_shapes(robot, bodies=None):
    """
    Return {URDF link: ([(Shape, material)] visuals, [Shape] collisions)} of ``robot``.

    The collisions are the link capsules of ``bodies`` (a bodies.BodyModel of ``robot``;
    BodyModel(robot), at the markers' radius, when None); the visuals are those and each
    joint's cylinder or cube.
    """
    shapes = {}
    for capsule in (BodyModel(robot) if bodies is None else bodies).capsules:
        visuals, collisions = shapes.setdefault(capsule.name, ([], []))
        parts = capsule_shapes(capsule)
        visuals += [(shape, 'link_grey') for shape in parts]
        collisions += parts
    for shape in joint_shapes(robot):
        material = 'revolute_blue' if shape.kind == 'cylinder' else 'prismatic_orange'
        shapes.setdefault(shape.link, ([], []))[0].append((shape, material))
    return shapes


def robot_to_urdf(robot, name='dh_robot', root_link='world', velocity_limits=None,
                  bodies=None):
    """
    Return the URDF (XML text) of ``robot``, rooted at ``root_link``.

    The joints are urdf_joints(robot, root_link), so the URDF pose of ``tool`` at joint
    positions q equals robot.fk(q). Each moving joint's <limit> holds the table's limits,
    ``velocity_limits`` (rad/s or m/s, per joint; URDF_VELOCITY where none) and URDF_EFFORT.
    The links hold link_shapes(robot, bodies): capsules as <collision> and <visual>, the
    joints' drawings as <visual>.
    """
    velocities = urdf_velocities(velocity_limits, robot.dof)
    shapes = link_shapes(robot, bodies)
    used = {material for visuals, _ in shapes.values() for _, material in visuals}
    materials = [f'  <material name="{material}"><color rgba="{" ".join(map(repr, rgba))}"/>'
                 '</material>' for material, rgba in MATERIALS if material in used]
    parts = [f'<?xml version="1.0"?>\n<robot name={quoteattr(name)}>', *materials,
             _link(root_link)]
    for joint in urdf_joints(robot, root_link):
        limits = None if joint.row is None else (
            robot.lower[joint.row], robot.upper[joint.row], velocities[joint.row], URDF_EFFORT)
        parts += [_link(joint.child, *shapes.get(joint.child, ((), ()))),
                  _joint_element(joint, limits)]
    return '\n'.join(parts + ['</robot>\n'])


def joint_transforms(joints, q):
    """
    Return (parent, child, 4x4 parent <- child) of each joint in ``joints`` at q (rad / m).

    Fixed joints give their origin; a revolute one its origin @ Rz(q), a prismatic one its
    origin @ Tz(q).
    """
    moved = []
    for joint in joints:
        transform = joint.origin
        if joint.kind == 'revolute':
            transform = transform @ rot_z(q[joint.row])
        elif joint.kind == 'prismatic':
            transform = transform @ translation(0.0, 0.0, q[joint.row])
        moved.append((joint.parent, joint.child, transform))
    return moved


class MovingJoints:
    """The moving joints of urdf_joints(), posed at q by arrays: what /tf carries."""

    def __init__(self, joints):
        moving = [joint for joint in joints if joint.row is not None]
        self.parents = [joint.parent for joint in moving]
        self.children = [joint.child for joint in moving]
        self._rows = np.array([joint.row for joint in moving], dtype=int)
        self._revolute = np.array([joint.kind == 'revolute' for joint in moving])
        self._xyz = np.array([joint.origin[:3, 3] for joint in moving]).reshape(-1, 3)
        self._axis = np.array([joint.origin[:3, 2] for joint in moving]).reshape(-1, 3)
        self._quaternion = np.array([matrix_to_quaternion(joint.origin[:3, :3])
                                     for joint in moving]).reshape(-1, 4)

    def poses(self, q):
        """
        Return the translations (n, 3; m) and quaternions (n, 4; x, y, z, w) at q.

        Each is parent <- child of one moving joint, in the order of ``parents``: the
        origin composed with Rz(q) for a revolute joint, Tz(q) for a prismatic one.
        """
        values = np.asarray(q, dtype=float)[self._rows]
        xyz = self._xyz + np.where(self._revolute, 0.0, values)[:, None] * self._axis
        half = np.where(self._revolute, 0.5 * values, 0.0)
        sine, cosine = np.sin(half), np.cos(half)
        x, y, z, w = self._quaternion.T  # origin (x, y, z, w) times (0, 0, sin, cos)
        quaternion = np.stack([x * cosine + y * sine, y * cosine - x * sine,
                               z * cosine + w * sine, w * cosine - z * sine], axis=1)
        return xyz, quaternion


__all__ = ['frame_problem', 'joint_transforms', 'link_names', 'link_shapes', 'robot_to_urdf',
           'MovingJoints', 'root_link_problem', 'URDF_EFFORT', 'URDF_VELOCITY', 'urdf_joints',
           'UrdfJoint', 'urdf_velocities']

"""
Messages to arrays and back: poses, transforms, markers and trajectories.

The one place where the node, ``dh_sim_snapshot --live`` and the tests turn ROS messages
into the core's numpy values (m, rad; 4x4 transforms world <- frame) and back.
"""

import math

from geometry_msgs.msg import Point, Pose
import numpy as np
from rclpy.serialization import deserialize_message
from std_msgs.msg import ColorRGBA, Float64MultiArray, MultiArrayDimension
from visualization_msgs.msg import Marker

from ..collision import BOX, CYLINDER, Obstacle, obstacle_problem, SPHERE
from ..kinematics import matrix_to_quaternion, quaternion_to_matrix
from ..markers import MARKER_KINDS, MarkerSpec

MARKER_TYPES = {name: getattr(Marker, name) for name in MARKER_KINDS}
MARKER_KIND_NAMES = {number: name for name, number in MARKER_TYPES.items()}
MATRIX_LAYOUT = (MultiArrayDimension(label='rows', size=4, stride=16),
                 MultiArrayDimension(label='cols', size=4, stride=4))
# numpy's tolist holds the GIL throughout: 200,000 rows took 57 ms, the whole of every other
# thread's, the command path's too. Rows are converted this many at a time.
ROWS_PER_CONVERSION = 4096


# ---------------------------------------------------------------------- poses
def pose_to_matrix(pose):
    """Return the 4x4 transform of a geometry_msgs/Pose (m); the quaternion is normalised."""
    o, p = pose.orientation, pose.position
    transform = np.eye(4)
    transform[:3, :3] = quaternion_to_matrix([o.x, o.y, o.z, o.w])
    transform[:3, 3] = p.x, p.y, p.z
    return transform


def fill_pose(pose, transform):
    """Write a 4x4 rigid transform (m) into geometry_msgs/Pose ``pose``; return it."""
    position, orientation = pose.position, pose.orientation
    position.x, position.y, position.z = transform[:3, 3].tolist()
    orientation.x, orientation.y, orientation.z, orientation.w = \
        matrix_to_quaternion(transform[:3, :3]).tolist()
    return pose


def matrix_to_pose(transform):
    """Return a new geometry_msgs/Pose of a 4x4 rigid transform (m)."""
    return fill_pose(Pose(), transform)


def transform_message(transform):
    """Return a 4x4 as Float64MultiArray, row-major, dims rows (4, stride 16), cols (4, 4)."""
    message = Float64MultiArray()
    message.layout.dim = list(MATRIX_LAYOUT)
    message.data = np.asarray(transform, dtype=float).ravel().tolist()
    return message


def answer_trigger(response, success, message):
    """Fill a std_srvs/Trigger response; return it."""
    response.success = success
    response.message = message
    return response


def stamp_seconds(stamp):
    """Return a builtin_interfaces/Time (or Duration) as seconds (float)."""
    return stamp.sec + 1e-9 * stamp.nanosec


# ---------------------------------------------------------------------- markers
def array_rows(array):
    """Yield the rows of a 2-D array as lists of floats, ROWS_PER_CONVERSION at a time."""
    array = np.asarray(array, dtype=float)
    for start in range(0, len(array), ROWS_PER_CONVERSION):
        yield from array[start:start + ROWS_PER_CONVERSION].tolist()


def delete_all_marker(frame_id):
    """Return a DELETEALL Marker in ``frame_id``."""
    marker = Marker(action=Marker.DELETEALL)
    marker.header.frame_id = frame_id
    return marker


def marker_from_spec(spec, frame_id):
    """Return a new ADD Marker in ``frame_id`` for a MarkerSpec."""
    marker = Marker()
    marker.header.frame_id = frame_id
    marker.ns = spec.ns
    marker.id = spec.id
    marker.type = MARKER_TYPES[spec.kind]
    marker.action = Marker.ADD
    marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
    marker.color = ColorRGBA(r=spec.color[0], g=spec.color[1], b=spec.color[2],
                             a=spec.color[3])
    update_marker(marker, spec, spec.points is not None)
    return marker


def update_marker(marker, spec, with_points):
    """
    Copy the pose and text of ``spec`` into ``marker``; ``with_points``, its points too.

    The per-point colours go with the points.
    """
    fill_pose(marker.pose, spec.pose)
    if with_points:
        marker.points = [Point(x=x, y=y, z=z) for x, y, z in array_rows(spec.points)]
        if spec.colors is not None:
            marker.colors = [ColorRGBA(r=r, g=g, b=b, a=a)
                             for r, g, b, a in array_rows(spec.colors)]
    if spec.text is not None:
        marker.text = spec.text


def spec_from_marker(marker):
    """Return the MarkerSpec of a visualization_msgs/Marker; an unknown type is 'UNKNOWN'."""
    points = np.array([(p.x, p.y, p.z) for p in marker.points]) if marker.points else None
    colors = np.array([(c.r, c.g, c.b, c.a) for c in marker.colors]) if marker.colors else None
    color = marker.color
    return MarkerSpec(marker.ns, marker.id, MARKER_KIND_NAMES.get(marker.type, 'UNKNOWN'),
                      pose_to_matrix(marker.pose),
                      (marker.scale.x, marker.scale.y, marker.scale.z),
                      (color.r, color.g, color.b, color.a), points,
                      text=marker.text or None, colors=colors)


OBSTACLE_MARKER_SHAPES = {Marker.CUBE: BOX, Marker.SPHERE: SPHERE, Marker.CYLINDER: CYLINDER}


def obstacle_from_marker(marker, frame_id):
    """
    Return the Obstacle of an ADD marker in ``frame_id``, or the reason it is none (str).

    CUBE, SPHERE and CYLINDER are solids, as RViz draws them: the scale is the size (m).
    """
    label = f'{marker.ns[:64]}/{marker.id}'
    if marker.header.frame_id != frame_id:
        return (f'obstacle {label}: frame {marker.header.frame_id[:64]!r} is not '
                f'{frame_id!r}, the frame obstacles are in')
    shape = OBSTACLE_MARKER_SHAPES.get(marker.type)
    if shape is None:
        return (f'obstacle {label}: marker type {marker.type} is not a solid (CUBE, SPHERE '
                'or CYLINDER)')
    o = marker.pose.orientation
    norm = math.sqrt(o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w)
    if not 1e-6 < norm < 1e6:  # NaN fails this too
        return f'obstacle {label}: its orientation {(o.x, o.y, o.z, o.w)} is no rotation'
    pose = pose_to_matrix(marker.pose)
    size = (marker.scale.x, marker.scale.y, marker.scale.z)
    problem = obstacle_problem(label, shape, pose, size)
    if problem:
        return problem
    return Obstacle(label, shape, pose, size)


def markers_in_view(arrays):
    """
    Return the MarkerSpecs that MarkerArrays leave standing, applied in order, as RViz does.

    ADD / MODIFY set a marker by (ns, id), DELETE removes it, DELETEALL clears all.
    """
    standing = {}
    for array in arrays:
        for marker in array.markers:
            if marker.action == Marker.DELETEALL:
                standing.clear()
            elif marker.action == Marker.DELETE:
                standing.pop((marker.ns, marker.id), None)
            else:
                standing[(marker.ns, marker.id)] = spec_from_marker(marker)
    return list(standing.values())


# ---------------------------------------------------------------------- trajectories
def unpacked(serialized, message_type):
    """
    Return serialized (CDR) bytes as a message of ``message_type``, or None if they are not.

    rclpy raises its own RMWError for bytes that end too soon or hold another layout (a
    message of another ROS release), and a UnicodeDecodeError for a string that is no UTF-8.
    """
    try:
        return deserialize_message(serialized, message_type)
    except Exception:  # noqa: B902 - RMWError is rclpy's private type, and varies by distro
        return None


def trajectory_point_count(serialized):
    """
    Return how many points a serialized trajectory_msgs/JointTrajectory has, or None.

    Read from the CDR bytes before anything is unpacked: the encapsulation, the header's
    stamp and frame_id, the joint_names, then the points' count. None when the bytes end
    before the count or are not little- or big-endian CDR.
    """
    data = memoryview(serialized)
    if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
        return None
    order = 'little' if data[1] == 1 else 'big'
    offset = 4

    def uint32():
        nonlocal offset
        start = 4 + (offset - 4 + 3) // 4 * 4  # aligned to 4 after the encapsulation
        if start + 4 > len(data):
            raise IndexError
        offset = start + 4
        return int.from_bytes(data[start:offset], order)

    def skip_string():
        nonlocal offset
        length = uint32()  # counting the closing NUL
        offset += length
        if offset > len(data):
            raise IndexError
    try:
        offset += 8  # stamp: sec, nanosec
        skip_string()  # frame_id
        for _ in range(uint32()):  # joint_names
            skip_string()
        return uint32()
    except IndexError:
        return None


def trajectory_arrays(message):
    """
    Return a JointTrajectory as (names, times, positions, velocities, accelerations).

    names: list of str; times: each point's time_from_start (s); positions, velocities
    and accelerations: one list of floats per point, as given (the last two may be empty).
    """
    points = message.points
    return (list(message.joint_names),
            [stamp_seconds(p.time_from_start) for p in points],
            [list(p.positions) for p in points],
            [list(p.velocities) for p in points],
            [list(p.accelerations) for p in points])


__all__ = ['answer_trigger', 'delete_all_marker', 'fill_pose', 'MARKER_KIND_NAMES', 'MARKER_TYPES',
           'marker_from_spec', 'markers_in_view', 'matrix_to_pose', 'pose_to_matrix',
           'spec_from_marker', 'stamp_seconds', 'trajectory_arrays', 'trajectory_point_count',
           'transform_message', 'unpacked', 'update_marker']

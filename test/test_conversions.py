"""Messages to arrays and back (dh_robot_sim.ros.conversions): no DDS needed."""

from builtin_interfaces.msg import Duration, Time
from dh_robot_sim import load_preset
from dh_robot_sim.kinematics import xyz_rpy_to_transform
from dh_robot_sim.markers import MarkerSpec, RobotScene
from dh_robot_sim.ros.conversions import (array_rows, delete_all_marker, marker_from_spec,
                                          markers_in_view, matrix_to_pose, pose_to_matrix,
                                          ROWS_PER_CONVERSION, spec_from_marker, stamp_seconds,
                                          trajectory_arrays, trajectory_point_count,
                                          transform_message, update_marker)
from geometry_msgs.msg import Pose
from hypothesis import given, settings, strategies as st
import numpy as np
from rclpy.serialization import serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

angles = st.floats(-3.2, 3.2)
lengths = st.floats(-5.0, 5.0)


@settings(max_examples=200, deadline=None)
@given(st.tuples(lengths, lengths, lengths), st.tuples(angles, angles, angles))
def test_a_pose_round_trips_through_geometry_msgs(xyz, rpy):
    transform = xyz_rpy_to_transform(xyz, rpy)
    pose = matrix_to_pose(transform)
    assert isinstance(pose, Pose)
    q = pose.orientation
    assert abs(np.linalg.norm([q.x, q.y, q.z, q.w]) - 1.0) < 1e-12 and q.w >= 0.0
    np.testing.assert_allclose(pose_to_matrix(pose), transform, atol=1e-12)


def test_a_pose_of_known_values():
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = 1.0, 2.0, 3.0
    pose.orientation.z, pose.orientation.w = 2.0, 0.0  # not normalised: 180 deg about z
    np.testing.assert_allclose(pose_to_matrix(pose), [[-1, 0, 0, 1], [0, -1, 0, 2],
                                                      [0, 0, 1, 3], [0, 0, 0, 1]], atol=1e-15)


def test_the_transform_message_is_row_major_with_its_layout():
    transform = np.arange(16.0).reshape(4, 4)
    message = transform_message(transform)
    assert list(message.data) == list(range(16))
    assert [(d.label, d.size, d.stride) for d in message.layout.dim] == [
        ('rows', 4, 16), ('cols', 4, 4)]


def test_stamps_in_seconds():
    assert stamp_seconds(Time(sec=3, nanosec=500_000_000)) == 3.5
    assert stamp_seconds(Duration(sec=0, nanosec=1)) == 1e-9


def test_every_marker_of_the_scene_round_trips_through_a_marker_message():
    robot = load_preset('stanford')  # revolute and prismatic joints
    specs = RobotScene(robot, show_frames=True).markers(robot.home)
    kinds = set()
    for spec in specs:
        marker = marker_from_spec(spec, 'map')
        assert marker.header.frame_id == 'map' and marker.action == Marker.ADD
        again = spec_from_marker(marker)
        kinds.add(again.kind)
        assert (again.ns, again.id, again.kind, again.text) == (spec.ns, spec.id, spec.kind,
                                                                spec.text)
        np.testing.assert_allclose(again.pose, spec.pose, atol=1e-12)
        np.testing.assert_allclose(again.scale, spec.scale)
        np.testing.assert_allclose(again.color, spec.color, atol=1e-7)  # ColorRGBA is float32
        if spec.points is None:
            assert again.points is None
        else:
            np.testing.assert_allclose(again.points, spec.points, atol=1e-12)
        if spec.colors is not None:
            np.testing.assert_allclose(again.colors, spec.colors, atol=1e-7)
    assert kinds >= {'CYLINDER', 'CUBE', 'SPHERE', 'SPHERE_LIST', 'LINE_LIST',
                     'TRIANGLE_LIST', 'TEXT_VIEW_FACING'}


def test_a_cloud_longer_than_one_conversion_keeps_every_point_and_colour_in_order():
    count = 2 * ROWS_PER_CONVERSION + 7  # three slices, the last one short
    points = np.random.default_rng(3).normal(size=(count, 3))
    colors = np.random.default_rng(4).uniform(size=(count, 4))
    assert list(array_rows(points)) == points.tolist()
    spec = MarkerSpec('workspace', 0, 'POINTS', np.eye(4), (0.01,) * 3, (1.0,) * 4, points,
                      colors=colors)
    again = spec_from_marker(marker_from_spec(spec, 'world'))
    np.testing.assert_array_equal(again.points, points)
    np.testing.assert_allclose(again.colors, colors, atol=1e-7)  # ColorRGBA is float32


def test_update_marker_copies_the_pose_and_the_points_only_when_asked():
    robot = load_preset('puma560')
    scene = RobotScene(robot)
    links = next(s for s in scene.markers(robot.home) if s.ns == 'links')
    marker = marker_from_spec(links, 'world')
    moved = next(s for s in scene.markers(np.full(6, 0.4)) if s.ns == 'links')
    update_marker(marker, moved, with_points=False)
    np.testing.assert_allclose(spec_from_marker(marker).points, links.points)
    update_marker(marker, moved, with_points=True)
    np.testing.assert_allclose(spec_from_marker(marker).points, moved.points, atol=1e-12)


def test_markers_in_view_apply_add_delete_and_deleteall_in_order():
    def marker(ns, marker_id, action=Marker.ADD, text=''):
        return Marker(ns=ns, id=marker_id, action=action, type=Marker.TEXT_VIEW_FACING,
                      text=text)
    arrays = [MarkerArray(markers=[marker('a', 0, text='old'), marker('a', 1),
                                   marker('b', 0)]),
              MarkerArray(markers=[marker('a', 0, text='new'),
                                   marker('a', 1, action=Marker.DELETE)])]
    standing = {(s.ns, s.id): s.text for s in markers_in_view(arrays)}
    assert standing == {('a', 0): 'new', ('b', 0): None}
    arrays.append(MarkerArray(markers=[delete_all_marker('world'), marker('c', 2)]))
    assert [(s.ns, s.id) for s in markers_in_view(arrays)] == [('c', 2)]


def test_trajectory_arrays_keep_names_times_and_values():
    message = JointTrajectory(joint_names=['joint2', 'joint1'])
    message.points = [
        JointTrajectoryPoint(positions=[0.1, 0.2], time_from_start=Duration(sec=1)),
        JointTrajectoryPoint(positions=[0.3, 0.4], velocities=[0.0, 1.0],
                             accelerations=[2.0, -3.0],
                             time_from_start=Duration(sec=2, nanosec=250_000_000))]
    names, times, positions, velocities, accelerations = trajectory_arrays(message)
    assert names == ['joint2', 'joint1'] and times == [1.0, 2.25]
    assert positions == [[0.1, 0.2], [0.3, 0.4]] and velocities == [[], [0.0, 1.0]]
    assert accelerations == [[], [2.0, -3.0]]


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=12), st.lists(st.text(max_size=9), max_size=7),
       st.lists(st.lists(st.floats(allow_nan=False), max_size=3), max_size=40))
def test_the_point_count_read_from_the_bytes_is_the_message_s(frame, names, points):
    message = JointTrajectory(joint_names=names)
    message.header.frame_id = frame
    message.points = [JointTrajectoryPoint(positions=p) for p in points]
    serialized = serialize_message(message)
    assert trajectory_point_count(serialized) == len(points)
    assert trajectory_point_count(serialized[:4 + 8]) is None  # ends before the count
    assert trajectory_point_count(b'\x00\x07' + serialized[2:]) is None  # not CDR
    assert trajectory_point_count(b'') is None

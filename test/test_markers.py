"""The marker geometry, as plain data: what the seed draws, where it belongs."""

from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.kinematics import xyz_rpy_to_transform
from dh_robot_sim.markers import (COLLIDING_RED, cone_triangles, LINK_GREY, MARKER_KINDS,
                                  MarkerSpec, readout_text,
                                  robot_view, RobotScene, room_of, world_points)
import numpy as np
import pytest


def by_key(specs):
    return {(s.ns, s.id): s for s in specs}


@pytest.mark.parametrize('name', PRESETS)
def test_every_marker_is_well_formed_and_stable(name):
    robot = load_preset(name)
    scene = RobotScene(robot, show_frames=True)
    home = scene.markers(robot.home)
    moved = scene.markers(robot.random(np.random.default_rng(2)))
    assert [(s.ns, s.id, s.kind) for s in home] == [(s.ns, s.id, s.kind) for s in moved]
    assert len({(s.ns, s.id) for s in home}) == len(home)
    for spec in home + moved:
        assert spec.ns
        assert min(spec.scale) > 0 and spec.color[3] > 0
        assert np.all(np.isfinite(spec.pose))
        np.testing.assert_allclose(spec.pose[:3, :3] @ spec.pose[:3, :3].T, np.eye(3),
                                   atol=1e-9)
        if spec.points is not None:
            assert np.all(np.isfinite(spec.points))


def test_revolute_cylinders_lie_on_the_joint_axes():
    for name in ('puma560', 'puma560_modified'):
        robot = load_preset(name)
        q = robot.random(np.random.default_rng(4))
        frames = robot.frames(q)
        specs = by_key(RobotScene(robot).markers(q))
        for i in range(robot.dof):
            axis_frame = frames[i] if robot.convention == 'standard' else frames[i + 1]
            cylinder = specs[('joints', i)]
            assert cylinder.kind == 'CYLINDER'
            np.testing.assert_allclose(cylinder.pose[:3, 2], axis_frame[:3, 2], atol=1e-12)
            np.testing.assert_allclose(cylinder.pose[:3, 3], axis_frame[:3, 3], atol=1e-12)


def test_prismatic_joint_is_a_prism_on_its_rail():
    robot = load_preset('stanford')
    q = robot.home.copy()
    q[2] = 0.9
    frames = robot.frames(q)
    specs = by_key(RobotScene(robot).markers(q))
    prism, rail = specs[('joints', 2)], specs[('joints', robot.dof + 2)]
    assert prism.kind == 'CUBE' and rail.kind == 'LINE_LIST'
    # the carriage is at the end of the travel along z2, which is frame 3's origin here
    np.testing.assert_allclose(prism.pose[:3, 2], frames[2][:3, 2], atol=1e-12)
    ends = (rail.pose[:3, :3] @ rail.points.T).T + rail.pose[:3, 3]
    np.testing.assert_allclose(np.linalg.norm(ends[1] - ends[0]), robot.upper[2] - robot.lower[2])
    direction = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
    np.testing.assert_allclose(direction, frames[2][:3, 2], atol=1e-12)


def test_links_are_the_bodies_and_join_consecutive_frame_origins():
    robot = load_preset('puma560')
    q = robot.random(np.random.default_rng(5))
    scene = RobotScene(robot)
    links = by_key(scene.markers(q))[('links', 0)]
    frames = robot.frames(q)
    np.testing.assert_array_equal(links.points, scene.bodies.segments(frames).reshape(-1, 3))
    assert links.scale == (2 * scene.bodies.radius,) * 3
    origins = frames[:, :3, 3]  # the Puma is all revolute: its links run origin to origin
    joined = [(start, end) for start, end in zip(origins[:-1], origins[1:])
              if np.linalg.norm(end - start) > 0.0]
    assert len(links.points) == 2 * len(joined)
    for k, (start, end) in enumerate(joined):
        np.testing.assert_allclose(links.points[2 * k], start, atol=1e-12)
        np.testing.assert_allclose(links.points[2 * k + 1], end, atol=1e-12)


def test_colliding_bodies_are_drawn_red_and_the_rest_grey():
    robot = load_preset('ur5')
    scene = RobotScene(robot)
    links = by_key(scene.markers(robot.home, colliding=frozenset({1, 3})))[('links', 0)]
    colours = [tuple(c) for c in links.colors]
    assert len(colours) == len(links.points)
    for k in range(len(scene.bodies)):
        expected = COLLIDING_RED if k in (1, 3) else LINK_GREY
        assert colours[2 * k] == colours[2 * k + 1] == expected


def test_base_cone_is_green_closed_and_wound_outward():
    triangles = cone_triangles(0.1, 0.2)
    assert len(triangles) % 3 == 0
    centroid = triangles.mean(axis=0)
    for a, b, c in triangles.reshape(-1, 3, 3):
        normal = np.cross(b - a, c - a)
        assert np.dot(normal, (a + b + c) / 3 - centroid) > 0
    robot = load_preset('puma560')
    base = by_key(RobotScene(robot).markers(robot.home))[('base', 0)]
    assert base.kind == 'TRIANGLE_LIST'
    assert base.color[1] > 0.5 > max(base.color[0], base.color[2])


def test_projection_marks_the_end_effector_and_its_shadows():
    robot = load_preset('puma560')
    q = np.radians([-60, 30, -10, -20, 90, -180])
    scene = RobotScene(robot)
    specs = by_key(scene.markers(q))
    point = robot.fk(q)[:3, 3]
    red = specs[('projection', 0)]
    assert red.kind == 'SPHERE' and red.color[0] > 0.8 > red.color[1]
    np.testing.assert_allclose(red.pose[:3, 3], point, atol=1e-12)
    shadows = specs[('projection', 1)]
    assert shadows.kind == 'SPHERE_LIST' and np.allclose(shadows.pose, np.eye(4))
    ground, back, side = shadows.points
    np.testing.assert_allclose(ground, [point[0], point[1], scene.ground_z])
    np.testing.assert_allclose(back, [scene.room_min[0], point[1], point[2]])
    np.testing.assert_allclose(side, [point[0], scene.room_max[1], point[2]])
    reach = robot.reach
    assert np.all(scene.room_max[:2] - scene.room_min[:2] >= 2 * reach)


def test_gripper_follows_the_tool_and_readout_shows_n_o_a_p():
    robot = load_preset('puma560')
    q = np.radians([150, -45, 30, 45, 0, 90])
    specs = by_key(RobotScene(robot).markers(q))
    tool = robot.fk(q)
    palm = specs[('end_effector', 0)]
    np.testing.assert_allclose(palm.pose[:3, :3], tool[:3, :3], atol=1e-12)
    assert {('end_effector', k) for k in range(3)} <= set(specs)
    text = specs[('readout', 0)].text
    assert text.splitlines()[3] == 'P: -0.303  0.348  0.107'
    assert text.splitlines()[2].startswith('a: -0.224  0.129  0.966')


def test_readout_never_shows_negative_zero():
    # Corke's puma560 at home: n = (1, 0, 0) up to -1e-17 rounding noise.
    robot = load_preset('puma560')
    text = readout_text(robot.fk(robot.home))
    assert '-0.000' not in text
    assert text.splitlines()[0] == 'n:  1.000  0.000  0.000'


def test_frames_and_readout_follow_the_options():
    robot = load_preset('planar_3r')
    plain = {s.ns for s in RobotScene(robot, show_frames=False, show_readout=False)
             .markers(robot.home)}
    assert 'frames' not in plain and 'readout' not in plain
    q = np.array([0.3, -0.5, 1.1])
    full = RobotScene(robot, show_frames=True).markers(q)
    axes = [s for s in full if s.ns == 'frames']
    assert len(axes) == 1 and axes[0].kind == 'LINE_LIST'
    spec, frames = axes[0], robot.frames(q)
    assert len(spec.colors) == len(spec.points) == 6 * (robot.dof + 1)
    length = np.linalg.norm(spec.points[1] - spec.points[0])
    for k, frame in enumerate(frames):
        pairs = spec.points[6 * k:6 * k + 6].reshape(3, 2, 3)
        for axis, (start, tip) in enumerate(pairs):  # x red, y green, z blue, from the origin
            np.testing.assert_allclose(start, frame[:3, 3], atol=1e-12)
            np.testing.assert_allclose(tip - start, length * frame[:3, axis], atol=1e-12)
            assert spec.colors[6 * k + 2 * axis][:3] == ((1.0, 0.0, 0.0), (0.0, 0.8, 0.0),
                                                         (0.0, 0.0, 1.0))[axis]


def offset_robot():
    """Return the Stanford arm with frame 0 away from the origin and turned, x != y != z."""
    arm = load_preset('stanford')
    base = xyz_rpy_to_transform([0.3, -0.7, 1.1], [0.0, 0.0, 0.4])
    return Robot(arm.joint_types, arm.theta, arm.d, arm.a, arm.alpha, arm.lower, arm.upper,
                 arm.joint_names, base=base)


def test_the_room_ground_and_cone_sit_around_frame_0_in_the_seeds_proportions():
    robot = offset_robot()
    scene = RobotScene(robot)
    size = robot.reach
    origin = robot.base[:3, 3]
    np.testing.assert_allclose(scene.room_min, origin - [1.1 * size, 1.1 * size, 0.15 * size])
    np.testing.assert_allclose(scene.room_max, origin + 1.1 * size)
    assert scene.ground_z == pytest.approx(origin[2] - 0.15 * size)
    specs = by_key(scene.markers(robot.home))
    base = specs[('base', 0)]
    np.testing.assert_array_equal(base.pose, robot.base)
    np.testing.assert_allclose(base.points, cone_triangles(0.12 * size, 0.15 * size))
    room = specs[('room', 0)].points
    np.testing.assert_allclose(room.min(axis=0), scene.room_min)
    np.testing.assert_allclose(room.max(axis=0), scene.room_max)
    assert len(room) == 11 * 12  # 11 lines each way on the ground and on both back walls
    ground, back, side = scene.projections(np.array([0.1, 0.2, 0.3]))
    np.testing.assert_allclose(ground, [0.1, 0.2, scene.ground_z])
    np.testing.assert_allclose(back, [scene.room_min[0], 0.2, 0.3])
    np.testing.assert_allclose(side, [0.1, scene.room_max[1], 0.3])


def test_the_pieces_have_the_seeds_proportions_of_the_robots_size():
    robot = offset_robot()
    size = robot.reach
    specs = by_key(RobotScene(robot).markers(robot.home))
    assert specs[('joints', 0)].scale == pytest.approx((0.08 * size, 0.08 * size, 0.12 * size))
    assert specs[('joints', 2)].scale == pytest.approx((0.064 * size,) * 3)  # the prism
    assert specs[('links', 0)].scale == pytest.approx((0.025 * size,) * 3)
    g = 0.08 * size
    assert specs[('end_effector', 0)].scale == pytest.approx((0.25 * g, g, 0.2 * g))
    assert specs[('projection', 0)].scale == pytest.approx((0.06 * size,) * 3)
    tool = robot.fk(robot.home)
    np.testing.assert_allclose(specs[('projection', 0)].pose[:3, 3], tool[:3, 3])
    np.testing.assert_allclose(specs[('end_effector', 0)].pose[:3, 3],
                               tool[:3, :3] @ [0.0, 0.0, 0.1 * g] + tool[:3, 3])
    tiny = Robot(['revolute'], [0.0], [0.0], [0.01], [0.0], [-1.0], [1.0])
    assert RobotScene(tiny).size == 0.2  # a floor on the size, for a robot smaller than that


def test_the_marker_kinds_and_namespaces_are_the_ones_rviz_and_the_node_know():
    robot = load_preset('stanford')
    specs = RobotScene(robot, show_frames=True).markers(robot.home)
    assert {s.kind for s in specs} <= set(MARKER_KINDS)
    kinds = {(s.ns, s.id): s.kind for s in specs}
    assert kinds[('joints', 0)] == 'CYLINDER' and kinds[('joints', 2)] == 'CUBE'
    assert kinds[('end_effector', 0)] == 'CUBE' and kinds[('room', 0)] == 'LINE_LIST'
    assert kinds[('projection', 1)] == 'SPHERE_LIST' and kinds[('projection', 2)] == 'LINE_LIST'
    assert kinds[('readout', 0)] == 'TEXT_VIEW_FACING' and kinds[('base', 0)] == 'TRIANGLE_LIST'
    assert {s.ns for s in specs} == {'joints', 'links', 'base', 'end_effector', 'projection',
                                     'room', 'frames', 'readout'}


def test_the_readout_is_the_seeds_panel_line_by_line():
    transform = np.array([[0.0, -1.0, 0.0, 0.1234], [1.0, 0.0, 0.0, -2.0],
                          [0.0, 0.0, 1.0, 0.5], [0.0, 0.0, 0.0, 1.0]])
    assert readout_text(transform).splitlines() == [
        'n:  0.000  1.000  0.000', 'o: -1.000  0.000  0.000', 'a:  0.000  0.000  1.000',
        'P:  0.123 -2.000  0.500']


def test_the_cone_is_the_whole_surface_of_its_size():
    radius, height, segments = 0.1, 0.2, 64
    triangles = cone_triangles(radius, height, segments).reshape(-1, 3, 3)
    assert len(triangles) == 2 * segments
    areas = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                          triangles[:, 2] - triangles[:, 0]), axis=1)
    lateral = np.pi * radius * np.hypot(radius, height)
    # a 64-gon falls short of the circle by (1 - sin(2 pi / 64) / (2 pi / 64)): 0.16%
    assert np.sum(areas) == pytest.approx(lateral + np.pi * radius ** 2, rel=0.003)
    rim = triangles.reshape(-1, 3)
    rim = rim[np.isclose(rim[:, 2], -height)]
    sectors = np.floor(np.mod(np.arctan2(rim[:, 1], rim[:, 0]), 2 * np.pi)
                       / (2 * np.pi / segments) + 1e-9).astype(int) % segments
    assert set(sectors) == set(range(segments))  # the rim goes all the way round


def test_the_last_link_reaches_the_tool_and_frames_are_off_by_default():
    puma = load_preset('puma560')
    tooled = Robot(puma.joint_types, puma.theta, puma.d, puma.a, puma.alpha, puma.lower,
                   puma.upper, tool=xyz_rpy_to_transform([0.0, 0.0, 0.2], [0.0, 0.0, 0.0]))
    q = np.radians([10.0, 20.0, -30.0, 40.0, 50.0, 60.0])
    specs = by_key(RobotScene(tooled).markers(q))
    links = specs[('links', 0)].points
    np.testing.assert_allclose(links[-2], tooled.frames(q)[-1][:3, 3], atol=1e-12)
    np.testing.assert_allclose(links[-1], tooled.fk(q)[:3, 3], atol=1e-12)
    assert not any(ns == 'frames' for ns, _ in specs)


def test_the_room_lines_lie_on_the_ground_and_the_two_back_walls():
    scene = RobotScene(load_preset('puma560'))
    lines = scene.room_lines
    (x0, _, z0), (x1, y1, z1) = scene.room_min, scene.room_max
    on_a_face = (np.isclose(lines[:, 2], z0) | np.isclose(lines[:, 0], x0)
                 | np.isclose(lines[:, 1], y1))
    inside = np.all((lines >= scene.room_min - 1e-12) & (lines <= scene.room_max + 1e-12), axis=1)
    assert on_a_face.all() and inside.all()
    ground = lines[np.isclose(lines[:, 2], z0)]
    # 11 lines each way, evenly spaced from one side of the box to the other
    np.testing.assert_allclose(np.unique(np.round(ground[:, 0], 12)),
                               np.round(np.linspace(x0, x1, 11), 12))
    np.testing.assert_allclose(np.unique(np.round(lines[np.isclose(lines[:, 0], x0)][:, 2], 12)),
                               np.round(np.linspace(z0, z1, 11), 12))


def scaled(robot, k):
    """Return ``robot`` with every length (a, d, slide travel, base and tool offsets) times k."""
    lengths = np.where(robot.is_revolute, 1.0, k)  # the D-H variable's unit per joint
    base, tool = robot.base.copy(), robot.tool.copy()
    base[:3, 3] *= k
    tool[:3, 3] *= k
    return Robot(robot.joint_types, robot.theta, robot.d * k, robot.a * k, robot.alpha,
                 robot.lower * lengths, robot.upper * lengths, robot.joint_names,
                 convention=robot.convention, base=base, tool=tool,
                 joint_offset=robot.joint_offset * lengths), lengths


@pytest.mark.parametrize('name', ['stanford', 'puma560_modified', 'example2'])
def test_a_robot_three_times_the_size_gives_every_marker_three_times_the_size(name):
    robot = offset_robot() if name == 'stanford' else load_preset(name)
    big, lengths = scaled(robot, 3.0)
    q = robot.random(np.random.default_rng(8))
    small_specs = RobotScene(robot, show_frames=True).markers(q)
    big_specs = RobotScene(big, show_frames=True).markers(q * lengths)
    assert RobotScene(robot).size > 0.2  # above the floor, where size follows the reach
    for small, large in zip(small_specs, big_specs):
        assert (small.ns, small.id) == (large.ns, large.id)
        np.testing.assert_allclose(large.pose[:3, :3], small.pose[:3, :3], atol=1e-12)
        np.testing.assert_allclose(large.pose[:3, 3], 3.0 * small.pose[:3, 3], atol=1e-12)
        if small.kind == 'TRIANGLE_LIST':  # RViz multiplies the points by the scale
            assert small.scale == large.scale == (1.0, 1.0, 1.0)
        else:
            np.testing.assert_allclose(large.scale, 3.0 * np.array(small.scale), rtol=1e-12)
        if small.points is not None:
            np.testing.assert_allclose(large.points, 3.0 * np.asarray(small.points),
                                       atol=1e-12)


@pytest.mark.parametrize('name', ['stanford', 'puma560'])
def test_moving_points_and_static_say_truly_what_a_move_changes(name):
    robot = load_preset(name)
    scene = RobotScene(robot, show_frames=True)
    rng = np.random.default_rng(6)
    first, second = scene.markers(robot.random(rng)), scene.markers(robot.random(rng))
    for a, b in zip(first, second):
        points_move = a.points is not None and not np.array_equal(a.points, b.points)
        assert a.moving_points == points_move, a
        unchanged = (np.array_equal(a.pose, b.pose) and a.scale == b.scale and a.text == b.text
                     and not points_move)
        assert a.static == (unchanged and a.ns in ('base', 'room')), a
        assert a.pose.shape == (4, 4) and len(a.scale) == 3


def test_a_slide_with_an_offset_has_its_carriage_and_rail_where_d_puts_them():
    arm = load_preset('stanford')
    offset = np.array([0.0, 0.0, 0.15, 0.0, 0.0, 0.0])
    robot = Robot(arm.joint_types, arm.theta, arm.d, arm.a, arm.alpha, arm.lower, arm.upper,
                  joint_offset=offset)
    q = robot.home.copy()
    q[2] = 0.4
    frames = robot.frames(q)
    specs = by_key(RobotScene(robot).markers(q))
    origin, z = frames[2][:3, 3], frames[2][:3, 2]
    d = q[2] + offset[2]
    np.testing.assert_allclose(specs[('joints', 2)].pose[:3, 3], origin + d * z, atol=1e-12)
    rail = specs[('joints', robot.dof + 2)]
    ends = (rail.pose[:3, :3] @ rail.points.T).T + rail.pose[:3, 3]
    np.testing.assert_allclose(ends, [origin + (robot.lower[2] + offset[2]) * z,
                                      origin + (robot.upper[2] + offset[2]) * z], atol=1e-12)


def test_the_frames_are_one_marker_with_x_red_y_green_z_blue():
    robot = load_preset('puma560')
    frames = by_key(RobotScene(robot, show_frames=True).markers(robot.home))[('frames', 0)]
    colours = np.asarray(frames.colors)
    assert len(colours) == len(frames.points) == 6 * (robot.dof + 1)
    for k, channel in enumerate((0, 1, 2)):  # RViz's convention: x red, y green, z blue
        for colour in colours[2 * k::6]:
            assert np.argmax(colour[:3]) == channel
    # a drawing of one colour a marker (the snapshot's lines) shows the x axis's red
    assert tuple(frames.color) == tuple(colours[0])


def test_the_frame_axes_are_a_tenth_of_the_robots_size_long():
    robot = offset_robot()
    frames = by_key(RobotScene(robot, show_frames=True).markers(robot.home))[('frames', 0)]
    lengths = np.linalg.norm(frames.points[1::2] - frames.points[0::2], axis=1)
    np.testing.assert_allclose(lengths, 0.1 * robot.reach)


def test_a_rounded_negative_entry_shows_as_zero_not_minus_zero():
    transform = np.eye(4)
    transform[0, 1], transform[2, 3] = -1e-4, -4e-4
    text = readout_text(transform)
    assert '-0.000' not in text and text.splitlines()[1] == 'o:  0.000  1.000  0.000'


def test_the_gripper_fingers_are_mirror_images_across_the_tool_xz_plane():
    robot = load_preset('puma560')
    q = robot.random(np.random.default_rng(9))
    tool = robot.fk(q)
    specs = by_key(RobotScene(robot).markers(q))
    left, right = (np.linalg.solve(tool, specs[('end_effector', k)].pose) for k in (1, 2))
    np.testing.assert_allclose(left[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(left[:3, 3], right[:3, 3] * [1.0, -1.0, 1.0], atol=1e-12)
    assert left[1, 3] > 0.0 and left[0, 3] == pytest.approx(0.0, abs=1e-12)


def test_a_link_to_the_tool_is_drawn_only_when_there_is_a_tool():
    plain = load_preset('puma560')
    q = plain.random(np.random.default_rng(14))
    links = by_key(RobotScene(plain).markers(q))[('links', 0)]
    frames = plain.frames(q)
    # the Puma's last link ends at the wrist centre, origin 4 = 5 = 6: no tool offset
    np.testing.assert_allclose(links.points[-1], frames[-1][:3, 3], atol=1e-12)
    one = Robot(['revolute'], [0.0], [0.0], [0.5], [0.0], [-1.0], [1.0],
                tool=xyz_rpy_to_transform([0.0, 0.0, 0.2], [0.0, 0.0, 0.0]))
    links = by_key(RobotScene(one).markers([0.3]))[('links', 0)]
    frames = one.frames([0.3])
    np.testing.assert_allclose(links.points, [frames[0][:3, 3], frames[1][:3, 3],
                                              frames[1][:3, 3], one.fk([0.3])[:3, 3]],
                               atol=1e-12)


def test_world_points_put_a_markers_points_in_the_world():
    pose = xyz_rpy_to_transform([1.0, -2.0, 0.5], [0.3, -0.2, 1.1])
    points = np.array([[0.1, 0.2, 0.3], [-1.0, 0.0, 2.0]])
    spec = MarkerSpec('x', 0, 'LINE_LIST', pose, (1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0), points)
    np.testing.assert_allclose(world_points(spec), [pose[:3, :3] @ p + pose[:3, 3]
                                                    for p in points], atol=1e-15)


def test_the_room_is_the_box_of_the_room_lines_else_of_everything_padded():
    robot = offset_robot()
    scene = RobotScene(robot)
    specs = scene.markers(robot.home)
    low, high = room_of(specs)
    np.testing.assert_allclose(low, scene.room_min, atol=1e-12)
    np.testing.assert_allclose(high, scene.room_max, atol=1e-12)
    colour = (1.0, 1.0, 1.0, 1.0)
    spread = [MarkerSpec('a', 0, 'SPHERE', xyz_rpy_to_transform([0.0, 0.0, 0.0], [0, 0, 0]),
                         (1, 1, 1), colour),
              MarkerSpec('b', 0, 'LINE_LIST', np.eye(4), (1, 1, 1), colour,
                         np.array([[2.0, 1.0, -1.0], [1.0, 3.0, 0.5]]))]
    low, high = room_of(spread)  # x 0..2, y 0..3, z -1..0.5, padded by 5% of 3 m
    np.testing.assert_allclose(low, [-0.15, -0.15, -1.15], atol=1e-12)
    np.testing.assert_allclose(high, [2.15, 3.15, 0.65], atol=1e-12)
    point = [MarkerSpec('a', 0, 'SPHERE', xyz_rpy_to_transform([1.0, 2.0, 3.0], [0, 0, 0]),
                        (1, 1, 1), colour)]
    low, high = room_of(point)  # a single point: padded by 5% of 0.1 m
    np.testing.assert_allclose(low, [0.995, 1.995, 2.995], atol=1e-12)
    np.testing.assert_allclose(high, [1.005, 2.005, 3.005], atol=1e-12)
    low, high = room_of([])
    np.testing.assert_array_equal(low, -np.ones(3))
    np.testing.assert_array_equal(high, np.ones(3))


@pytest.mark.parametrize('preset', ['scara', 'ur3e', 'puma560', 'ur10e'])
def test_the_first_view_frames_the_robot_not_its_room(preset):
    robot = load_preset(preset)
    specs = RobotScene(robot).markers(robot.home)
    centre, distance = robot_view(specs)
    low, high = room_of(specs)
    parts = np.vstack([world_points(s) if s.points is not None else s.pose[None, :3, 3]
                       for s in specs if s.ns in ('base', 'joints', 'links', 'end_effector')])
    extent = float(np.max(parts.max(axis=0) - parts.min(axis=0)))
    assert np.all(parts.min(axis=0) <= centre) and np.all(centre <= parts.max(axis=0))
    np.testing.assert_allclose(centre, (parts.min(axis=0) + parts.max(axis=0)) / 2.0)
    assert distance == pytest.approx(2.5 * extent)
    # the robot spans 1 / 2.5 of the distance: at a 75 degree field of view, over half of it
    assert extent / (2 * distance * np.tan(np.radians(37.5))) > 0.25
    assert distance < 2.5 * float(np.max(high - low))
    assert robot_view([s for s in specs if s.ns == 'room']) is None


def test_a_scene_draws_the_link_capsules_it_is_given():
    robot = load_preset('puma560')
    bodies = BodyModel(robot, radius=0.05)
    assert bodies.radius != BodyModel(robot).radius
    links = by_key(RobotScene(robot, bodies=bodies).markers(robot.home))[('links', 0)]
    assert links.scale == (0.1, 0.1, 0.1)  # a line as wide as the capsules
    np.testing.assert_allclose(links.points, bodies.segments(robot.frames(robot.home))
                               .reshape(-1, 3))


def test_the_gripper_fingers_stand_on_the_palm_within_its_width():
    robot = load_preset('puma560')
    q = robot.random(np.random.default_rng(11))
    tool = robot.fk(q)
    specs = by_key(RobotScene(robot).markers(q))
    palm = specs[('end_effector', 0)]
    palm_centre = np.linalg.solve(tool, palm.pose)[:3, 3]
    palm_half = np.array(palm.scale) / 2.0
    for k in (1, 2):
        finger = specs[('end_effector', k)]
        centre = np.linalg.solve(tool, finger.pose)[:3, 3]
        half = np.array(finger.scale) / 2.0
        # in the tool frame: x across the palm, y along it, z out of it toward the object
        assert centre[2] - half[2] == pytest.approx(palm_centre[2] + palm_half[2])
        assert half[0] <= palm_half[0]
        assert palm_centre[1] - palm_half[1] <= centre[1] - half[1]
        assert centre[1] + half[1] <= palm_centre[1] + palm_half[1]


def test_thin_parts_are_thinner_than_what_they_mark():
    robot = load_preset('stanford')
    specs = by_key(RobotScene(robot, show_frames=True).markers(robot.home))
    link = specs[('links', 0)].scale[0]
    assert specs[('joints', robot.dof + 2)].scale[0] < link  # the slide's rail
    assert specs[('frames', 0)].scale[0] < link
    point, shadows = specs[('projection', 0)], specs[('projection', 1)]
    assert shadows.scale[0] < point.scale[0]
    assert specs[('projection', 2)].scale[0] < shadows.scale[0]  # the lines to the shadows


def test_the_readout_stands_in_the_rooms_top_back_corner_and_fits_its_height():
    robot = offset_robot()
    scene = RobotScene(robot)
    readout = by_key(scene.markers(robot.home))[('readout', 0)]
    np.testing.assert_allclose(readout.pose[:3, 3],
                               [scene.room_min[0], scene.room_max[1], scene.room_max[2]])
    lines = len(readout.text.splitlines())
    assert lines == 4
    # RViz's scale.z of a text is the height of a capital letter
    assert lines * readout.scale[2] < scene.room_max[2] - scene.room_min[2]

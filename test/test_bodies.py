"""The link bodies (dh_robot_sim.bodies): one model for the checker, the URDF and the markers."""

import io

from dh_robot_sim import load_preset, PRESETS
from dh_robot_sim.bodies import BodyModel, default_link_radius, link_capsules
from dh_robot_sim.markers import RobotScene
from dh_robot_sim.urdf import robot_to_urdf
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from strategies import robots
from urdf_capsules import capsule_elements
import yourdfpy


def distance_to_bodies(point, segments):
    """Return the distance (m) from ``point`` to the nearest of segments (B, 2, 3)."""
    start, end = segments[:, 0], segments[:, 1]
    direction = end - start
    t = np.clip(np.einsum('ij,ij->i', point - start, direction)
                / np.maximum(np.einsum('ij,ij->i', direction, direction), 1e-300), 0.0, 1.0)
    return np.min(np.linalg.norm(start + t[:, None] * direction - point, axis=1))


@settings(max_examples=100, deadline=None)
@given(robots(max_dof=7), st.integers(0, 2 ** 32 - 1))
def test_every_frame_origin_and_the_tool_lie_on_the_bodies(robot, seed):
    q = robot.random(np.random.default_rng(seed))
    frames = robot.frames(q)
    segments = BodyModel(robot).segments(frames)
    points = [*frames[:, :3, 3], robot.fk(q)[:3, 3]]
    scale = 1e-9 * max(1.0, robot.reach)
    if not len(segments):  # every link of zero length: the points are one
        np.testing.assert_allclose(points, [points[0]] * len(points), atol=scale)
    for point in points if len(segments) else ():
        assert distance_to_bodies(point, segments) < scale


@settings(max_examples=100, deadline=None)
@given(robots(max_dof=7), st.integers(0, 2 ** 32 - 1))
def test_a_revolute_rows_body_joins_the_two_origins_of_its_row(robot, seed):
    q = robot.random(np.random.default_rng(seed))
    frames = robot.frames(q)
    segments = BodyModel(robot).segments(frames)
    origins = frames[:, :3, 3]
    scale = 1e-9 * max(1.0, robot.reach)
    for i in np.flatnonzero(robot.is_revolute):
        start, end = origins[i], origins[i + 1]
        if np.linalg.norm(end - start) > scale:
            assert any(np.allclose(s, [start, end], atol=scale) for s in segments)


@settings(max_examples=40, deadline=None)
@given(robots(max_dof=6), st.integers(0, 2 ** 32 - 1),
       st.one_of(st.none(), st.floats(0.001, 0.2)))
def test_the_urdfs_collision_elements_are_the_checkers_capsules(robot, seed, radius):
    model = BodyModel(robot, radius)
    urdf = yourdfpy.URDF.load(io.StringIO(robot_to_urdf(robot, bodies=model)),
                              build_scene_graph=True, load_meshes=False)
    q = robot.random(np.random.default_rng(seed))
    urdf.update_cfg(dict(zip(robot.joint_names, q)))
    segments = model.segments(robot.frames(q))
    for capsule, (start, end), (cylinder, first, second) in zip(
            model.capsules, segments, capsule_elements(urdf, model)):
        link_pose = urdf.get_transform(capsule.name, 'world')
        pose = link_pose @ cylinder.origin
        half = cylinder.geometry.cylinder.length / 2.0
        np.testing.assert_allclose(pose[:3, 3] - half * pose[:3, 2], start, atol=1e-7)
        np.testing.assert_allclose(pose[:3, 3] + half * pose[:3, 2], end, atol=1e-7)
        for sphere, centre in ((first, start), (second, end)):
            np.testing.assert_allclose((link_pose @ sphere.origin)[:3, 3], centre, atol=1e-7)
            assert sphere.geometry.sphere.radius == model.radius
        assert cylinder.geometry.cylinder.radius == model.radius


@pytest.mark.parametrize('name', PRESETS)
def test_the_markers_links_are_the_bodies_at_their_radius(name):
    robot = load_preset(name)
    q = robot.random(np.random.default_rng(2))
    scene = RobotScene(robot)
    links = next(s for s in scene.markers(q) if s.ns == 'links')
    np.testing.assert_array_equal(links.points.reshape(-1, 2, 3),
                                  BodyModel(robot).segments(robot.frames(q)))
    assert links.scale[0] == 2.0 * default_link_radius(robot)


def test_a_prismatic_joint_is_a_rail_over_its_whole_stroke_and_zero_links_are_left_out():
    robot = load_preset('stanford')  # joint 3 slides from 0.3048 to 1.27 m
    rail = next(c for c in link_capsules(robot) if c.frame == 2 and c.length > 0.5)
    np.testing.assert_allclose([rail.start, rail.end],
                               [[0.0, 0.0, 0.0], [0.0, 0.0, robot.upper[2]
                                                  + robot.joint_offset[2]]])
    assert all(c.length > 0.0 for c in link_capsules(load_preset('puma560')))
    # the Puma's wrist axes meet in one point: three bodies for six joints
    assert len(link_capsules(load_preset('puma560'))) == 3

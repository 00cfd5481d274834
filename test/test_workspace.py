"""The reachable workspace: sampled tool positions, their bounding box and height colours."""

import math

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.workspace import (height_colours, HIGH_COLOUR, LOW_COLOUR, MID_COLOUR,
                                    sample_workspace, SLICE, workspace_spec)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest


def test_planar_3r_fills_the_disc_of_its_link_lengths():
    # Full-turn joints: the reachable set of a planar 3R arm with links 0.4, 0.3, 0.2 is the
    # disc of radius 0.9 in the plane z = 0 (the inner radius is 0, since 0.4 < 0.3 + 0.2).
    workspace = sample_workspace(load_preset('planar_3r'), 20000, np.random.default_rng(1))
    radius = np.hypot(workspace.points[:, 0], workspace.points[:, 1])
    assert len(workspace) == 20000
    np.testing.assert_allclose(workspace.points[:, 2], 0.0, atol=1e-12)
    assert radius.max() <= 0.9 + 1e-12 and radius.max() > 0.88
    assert radius.min() < 0.05
    np.testing.assert_allclose(workspace.lower[:2], [-0.9, -0.9], atol=0.03)
    np.testing.assert_allclose(workspace.upper[:2], [0.9, 0.9], atol=0.03)


def test_cylindrical_arm_fills_its_hollow_cylinder():
    # Spong's RPP arm: z = d1 + d2, radius = d3, with d2 in [0, 0.6], d3 in [0.2, 0.8].
    points = sample_workspace(load_preset('cylindrical'), 20000,
                              np.random.default_rng(2)).points
    radius = np.hypot(points[:, 0], points[:, 1])
    assert radius.min() >= 0.2 - 1e-12 and radius.max() <= 0.8 + 1e-12
    assert points[:, 2].min() >= 0.5 - 1e-12 and points[:, 2].max() <= 1.1 + 1e-12
    assert radius.min() < 0.21 and radius.max() > 0.79
    assert points[:, 2].min() < 0.51 and points[:, 2].max() > 1.09


def test_every_sample_is_an_fk_pose_inside_the_reach_and_the_box_bounds_them():
    robot = load_preset('puma560')
    workspace = sample_workspace(robot, 500, np.random.default_rng(3))
    origin = robot.base[:3, 3]
    assert np.all(np.linalg.norm(workspace.points - origin, axis=1) <= robot.reach + 1e-9)
    np.testing.assert_array_equal(workspace.lower, workspace.points.min(axis=0))
    np.testing.assert_array_equal(workspace.upper, workspace.points.max(axis=0))
    again = sample_workspace(robot, 500, np.random.default_rng(3))
    np.testing.assert_array_equal(again.points, workspace.points)
    q = np.random.default_rng(3).uniform(robot.lower, robot.upper, size=(500, 6))
    np.testing.assert_allclose(workspace.points[7], robot.fk(q[7])[:3, 3], atol=1e-12)


def test_describe_gives_the_count_and_the_box():
    workspace = sample_workspace(load_preset('planar_3r'), 100, np.random.default_rng(4))
    text = workspace.describe()
    assert text.startswith('100 samples; bounding box (m): x [')
    assert f'z [{0.0:.3f}, {0.0:.3f}]' in text


@pytest.mark.parametrize('samples', [0, -5, 2.5, True, '100'])
def test_bad_sample_counts_are_refused_with_a_reason(samples):
    with pytest.raises(ValueError, match='workspace samples must be a whole number >= 1'):
        sample_workspace(load_preset('default'), samples)


def test_the_marker_is_points_coloured_from_blue_low_to_red_high():
    robot = load_preset('puma560')
    workspace = sample_workspace(robot, 2000, np.random.default_rng(5))
    spec = workspace_spec(workspace, robot.reach)
    assert (spec.ns, spec.id, spec.kind) == ('workspace', 0, 'POINTS')
    assert spec.points.shape == (2000, 3) and spec.colors.shape == (2000, 4)
    assert min(spec.scale) > 0
    z = workspace.points[:, 2]
    np.testing.assert_allclose(spec.colors[np.argmin(z)], LOW_COLOUR)
    np.testing.assert_allclose(spec.colors[np.argmax(z)], HIGH_COLOUR)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=1, max_size=50))
def test_height_colours_get_less_blue_with_height(heights):
    colours = height_colours(heights)
    order = np.argsort(heights, kind='stable')
    assert np.all(np.diff(colours[order, 2]) <= 1e-12)
    assert np.all((colours >= 0.0) & (colours <= 1.0))
    if max(heights) == min(heights):
        np.testing.assert_allclose(colours, np.tile(MID_COLOUR, (len(heights), 1)))


def test_one_prismatic_joint_of_zero_travel_gives_one_point():
    robot = Robot(['prismatic'], [0.0], [0.3], [0.0], [math.pi / 2], [0.3], [0.3])
    workspace = sample_workspace(robot, 50)
    np.testing.assert_allclose(workspace.points, np.tile([0.0, 0.0, 0.3], (50, 1)))


def test_height_colours_at_known_heights():
    # blue at the bottom, green half way, red at the top, linear in between
    colours = height_colours([0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(colours[0], LOW_COLOUR)
    np.testing.assert_allclose(colours[1], (LOW_COLOUR + MID_COLOUR) / 2)
    np.testing.assert_allclose(colours[2], MID_COLOUR)
    np.testing.assert_allclose(colours[3], (MID_COLOUR + HIGH_COLOUR) / 2)
    np.testing.assert_allclose(colours[4], HIGH_COLOUR)
    np.testing.assert_allclose(height_colours([3.0, 3.0]), [MID_COLOUR, MID_COLOUR])  # flat
    np.testing.assert_allclose(height_colours([-2.0, 6.0])[1], HIGH_COLOUR)  # any scale


def test_the_workspace_marker_is_in_the_world_with_dots_of_a_fixed_share_of_the_room():
    robot = load_preset('puma560')
    workspace = sample_workspace(robot, 50, np.random.default_rng(2))
    spec = workspace_spec(workspace, 2.5)
    np.testing.assert_array_equal(spec.pose, np.eye(4))
    assert spec.scale == pytest.approx((0.02, 0.02, 0.02))  # 0.8% of the room's size
    np.testing.assert_array_equal(spec.points, workspace.points)


def test_height_colours_scale_to_any_span_and_take_an_empty_cloud():
    np.testing.assert_allclose(height_colours([-2.0, 2.0, 6.0, 0.0]),
                               [LOW_COLOUR, MID_COLOUR, HIGH_COLOUR,
                                (LOW_COLOUR + MID_COLOUR) / 2], atol=1e-15)
    assert height_colours([]).shape == (0, 4)


def test_one_sample_and_a_count_past_one_slice_are_sampled_exactly():
    robot = load_preset('puma560')
    assert sample_workspace(robot, 1).points.shape == (1, 3)
    assert sample_workspace(robot, SLICE + 7).points.shape == (SLICE + 7, 3)


def test_the_workspace_marker_is_green_where_no_colour_of_its_own_is_given():
    spec = workspace_spec(sample_workspace(load_preset('puma560'), 5), 1.0)
    assert spec.color == tuple(MID_COLOUR)


def test_kept_samples_are_those_keep_takes_and_none_kept_leaves_the_home_position():
    robot = load_preset('planar_3r')
    rng = np.random.default_rng(4)
    upper_half = sample_workspace(robot, 3000, rng, keep=lambda qs: qs[:, 0] > 0.0)
    assert 0 < len(upper_half) < 3000
    drawn = np.random.default_rng(4).uniform(robot.lower, robot.upper, size=(3000, robot.dof))
    taken = drawn[drawn[:, 0] > 0.0]
    assert len(upper_half) == len(taken)
    np.testing.assert_allclose(upper_half.points, robot.fk_batch(taken)[:, :3, 3], atol=1e-12)
    none = sample_workspace(robot, 50, rng, keep=lambda qs: np.zeros(len(qs), dtype=bool))
    np.testing.assert_allclose(none.points, [robot.fk(robot.home)[:3, 3]])

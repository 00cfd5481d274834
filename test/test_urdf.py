"""The URDF generator, read back by an independent parser (yourdfpy)."""

import io
import xml.etree.ElementTree as ET

from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.bodies import BodyModel, link_capsules
from dh_robot_sim.kinematics import quaternion_to_matrix
from dh_robot_sim.markers import LINK_GREY, PRISMATIC_ORANGE, REVOLUTE_BLUE
from dh_robot_sim.urdf import (joint_transforms, link_names, MovingJoints, robot_to_urdf,
                               root_link_problem, URDF_EFFORT, urdf_joints, URDF_VELOCITY)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from strategies import robots
import yourdfpy


@pytest.mark.parametrize('name', PRESETS)
def test_urdf_pose_equals_fk(name):
    robot = load_preset(name)
    urdf = yourdfpy.URDF.load(io.StringIO(robot_to_urdf(robot)), build_scene_graph=True,
                              load_meshes=False)
    moving = [j for j in urdf.robot.joints if j.type != 'fixed']
    assert [j.name for j in moving] == list(robot.joint_names)
    assert [j.type for j in moving] == list(robot.joint_types)
    for joint, low, high in zip(moving, robot.lower, robot.upper):
        assert (joint.limit.lower, joint.limit.upper) == (low, high)
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = robot.random(rng)
        urdf.update_cfg(dict(zip(robot.joint_names, q)))
        np.testing.assert_allclose(urdf.get_transform('tool', 'world'), robot.fk(q), atol=1e-9)
        frames = robot.frames(q)
        for i in range(robot.dof + 1):
            np.testing.assert_allclose(urdf.get_transform(f'link{i}', 'world'), frames[i],
                                       atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(robots(max_dof=6), st.integers(0, 2 ** 32 - 1))
def test_urdf_of_any_robot_with_offsets_gives_fk(robot, seed):
    urdf = yourdfpy.URDF.load(io.StringIO(robot_to_urdf(robot)), build_scene_graph=True,
                              load_meshes=False)
    rng = np.random.default_rng(seed)
    for q in (robot.home, robot.random(rng)):
        urdf.update_cfg(dict(zip(robot.joint_names, q)))  # URDF joint positions are q
        # trimesh's scene graph under yourdfpy takes a transform within ~1e-8 of the
        # identity as the identity, so this parser checks to 2e-8 (a tiny alpha, say)
        np.testing.assert_allclose(urdf.get_transform('tool', 'world'), robot.fk(q), atol=2e-8)


def test_every_origin_has_three_numbers_and_the_links_carry_the_capsules_of_their_bodies():
    robot = load_preset('gen3')
    root = ET.fromstring(robot_to_urdf(robot, root_link='map'))
    joint_origins = [j.find('origin') for j in root.findall('joint')]
    assert len(joint_origins) == 2 + 2 * robot.dof  # base, tool, and two per standard row
    for origin in root.findall('.//origin'):
        assert len(origin.get('xyz').split()) == 3 and len(origin.get('rpy').split()) == 3
    capsules = link_capsules(robot)
    # a capsule is a cylinder and a sphere at each end, in <collision> and in <visual>
    for element in ('collision', 'visual'):
        spheres = [float(s.get('radius')) for s in root.findall(f'.//{element}//sphere')]
        assert spheres == pytest.approx([0.0125 * robot.reach] * 2 * len(capsules))
    assert len(root.findall('.//collision')) == 3 * len(capsules)
    joints = root.findall('.//visual/geometry/cylinder') + root.findall('.//visual//box')
    assert len(joints) == len(capsules) + robot.dof  # the capsules' and each joint's
    assert root.find('link').get('name') == 'map'
    assert root.find("joint[@name='base_joint']/parent").get('link') == 'map'


def test_the_generated_joints_and_links_have_their_documented_names():
    robot = load_preset('scara')
    root = ET.fromstring(robot_to_urdf(robot, name='cobra'))
    assert root.get('name') == 'cobra'
    joints = {j.get('name'): j.get('type') for j in root.findall('joint')}
    assert joints['base_joint'] == 'fixed' and joints['tool_joint'] == 'fixed'
    assert [n for n, t in joints.items() if t != 'fixed'] == list(robot.joint_names)
    links = [link.get('name') for link in root.findall('link')]
    assert links[:2] == ['world', 'link0'] and links[-1] == 'tool'
    assert {f'link{i}' for i in range(robot.dof + 1)} <= set(links)


def test_the_root_link_must_be_a_frame_name_and_not_one_of_the_robots_links():
    robot = load_preset('puma560')
    assert root_link_problem(robot, 'world') is None
    assert root_link_problem(robot, 'cell_2/world') is None
    for frame in ('link0', 'link6', 'tool', 'link0_joint1'):
        assert "is the name of one of the robot's own links" in root_link_problem(robot, frame)
    for frame in ('', '0world', 'a"b', 'x' * 200):
        assert 'is not a frame name' in root_link_problem(robot, frame)
    assert link_names(load_preset('puma560_modified')) == {f'link{i}' for i in range(7)} | {
        'tool'}
    for frame in ('world', 'cell_2/world'):  # and the XML is well-formed with it
        ET.fromstring(robot_to_urdf(robot, root_link=frame))


def test_the_urdf_holds_elements_only_and_names_each_twist_joint_from_one():
    root = ET.fromstring(robot_to_urdf(load_preset('puma560')))
    for element in root.iter():
        assert not (element.text or '').strip() and not (element.tail or '').strip()
    fixed = [j.get('name') for j in root.findall('joint') if j.get('type') == 'fixed']
    assert fixed == ['base_joint'] + [f'link{i}_fixed' for i in range(1, 7)] + ['tool_joint']


def test_a_small_robot_gets_capsules_of_a_floor_size_and_a_radius_can_be_chosen():
    tiny = Robot(['revolute'], [0.0], [0.0], [0.03], [0.0], [-1.0], [1.0])
    radii = {float(s.get('radius')) for s in ET.fromstring(robot_to_urdf(tiny)).iter('sphere')}
    assert radii == {0.2 * 0.0125}
    chosen = ET.fromstring(robot_to_urdf(tiny, bodies=BodyModel(tiny, 0.01)))
    assert {float(s.get('radius')) for s in chosen.iter('sphere')} == {0.01}


def test_a_bad_root_link_is_quoted_in_the_refusal():
    assert root_link_problem(load_preset('puma560'), '0world').startswith(
        "frame_id '0world' is not a frame name")


def test_the_robot_is_named_dh_robot_unless_named():
    assert ET.fromstring(robot_to_urdf(load_preset('scara'))).get('name') == 'dh_robot'


def test_each_link_of_a_modified_table_holds_the_bodies_rigid_in_its_frame():
    robot = load_preset('puma560_modified')
    root = ET.fromstring(robot_to_urdf(robot))
    held = {link.get('name'): len(link.findall('collision')) for link in root.findall('link')}
    expected = {}
    for capsule in link_capsules(robot):
        expected[capsule.name] = expected.get(capsule.name, 0) + 3
    assert {name: count for name, count in held.items() if count} == expected


@settings(max_examples=40, deadline=None)
@given(robots(max_dof=6), st.integers(0, 2 ** 32 - 1))
def test_each_joints_transform_and_tf_pose_are_the_urdfs_parent_to_child(robot, seed):
    urdf = yourdfpy.URDF.load(io.StringIO(robot_to_urdf(robot)), build_scene_graph=True,
                              load_meshes=False)
    joints = urdf_joints(robot)
    moving = MovingJoints(joints)
    assert [(j.parent, j.child) for j in joints] == [(j.parent, j.child)
                                                     for j in urdf.robot.joints]
    assert moving.parents == [j.parent for j in urdf.robot.joints if j.type != 'fixed']
    assert moving.children == [j.child for j in urdf.robot.joints if j.type != 'fixed']
    q = robot.random(np.random.default_rng(seed))
    urdf.update_cfg(dict(zip(robot.joint_names, q)))
    posed = {child: transform for _, child, transform in joint_transforms(joints, q)}
    assert set(posed) == {link.name for link in urdf.robot.links} - {'world'}
    for joint in urdf.robot.joints:  # the 2e-8 of the test above: trimesh's scene graph
        np.testing.assert_allclose(posed[joint.child],
                                   urdf.get_transform(joint.child, joint.parent), atol=2e-8)
    xyz, quaternion = moving.poses(q)
    for child, translation, rotation in zip(moving.children, xyz, quaternion):
        np.testing.assert_allclose(translation, posed[child][:3, 3], atol=1e-12)
        np.testing.assert_allclose(quaternion_to_matrix(rotation), posed[child][:3, :3],
                                   atol=1e-12)
        assert np.linalg.norm(rotation) == pytest.approx(1.0, abs=1e-12)


def test_each_moving_joints_limit_carries_its_speed_limit_or_the_default_and_an_effort():
    robot = load_preset('puma560')
    limits = np.array([0.5, 0.5, np.inf, 2.0, 2.0, 2.0])  # inf: no limit
    for velocity_limits, expected in ((None, [URDF_VELOCITY] * 6),
                                      (limits, [0.5, 0.5, URDF_VELOCITY, 2.0, 2.0, 2.0]),
                                      ([0.0, -1.0, 0.5, 0.5, 0.5, 0.5],  # none: the default
                                       [URDF_VELOCITY, URDF_VELOCITY, 0.5, 0.5, 0.5, 0.5])):
        urdf = yourdfpy.URDF.load(io.StringIO(robot_to_urdf(
            robot, velocity_limits=velocity_limits)), load_meshes=False)
        moving = [joint for joint in urdf.robot.joints if joint.type != 'fixed']
        assert [joint.limit.velocity for joint in moving] == expected
        assert all(joint.limit.effort == URDF_EFFORT > 0.0 for joint in moving)


def test_the_links_are_grey_the_revolute_joints_blue_and_the_prismatic_ones_orange():
    robot = load_preset('stanford')  # RRPRRR
    root = ET.fromstring(robot_to_urdf(robot))
    for element in root.iter():  # a box too is elements only
        assert not (element.text or '').strip() and not (element.tail or '').strip()
    colours = {material.get('name'): tuple(map(float, material.find('color').get('rgba').split()))
               for material in root.findall('material')}
    assert sorted(colours.values()) == sorted([LINK_GREY, REVOLUTE_BLUE, PRISMATIC_ORANGE])
    drawn = [(visual.find('geometry')[0].tag, colours[visual.find('material').get('name')])
             for visual in root.iter('visual')]
    capsules = len(link_capsules(robot))
    assert sorted(drawn) == sorted([('box', PRISMATIC_ORANGE)]
                                   + [('cylinder', REVOLUTE_BLUE)] * 5
                                   + [('cylinder', LINK_GREY), ('sphere', LINK_GREY),
                                      ('sphere', LINK_GREY)] * capsules)

"""The panel's controls as plain data: joints from a URDF, degrees, the D-H table, the IK."""

import math
import re

from dh_robot_sim import load_preset, PRESETS
from dh_robot_sim.markers import readout_text
from dh_robot_sim.panel.controls import (checked_cell, checked_joint_value, joint_controls,
                                         PoseSolutions, readout_markdown, Table, TableRow)
from dh_robot_sim.parameters import robot_from_parameters, robot_to_parameters
from dh_robot_sim.robot import MAX_JOINTS
from dh_robot_sim.urdf import robot_to_urdf
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from strategies import robots


@pytest.mark.parametrize('name', PRESETS)
def test_one_control_per_joint_with_its_name_type_and_limits(name):
    robot = load_preset(name)
    controls = joint_controls(robot_to_urdf(robot))
    assert [c.name for c in controls] == list(robot.joint_names)
    assert [c.joint_type for c in controls] == list(robot.joint_types)
    np.testing.assert_array_equal([c.lower for c in controls], robot.lower)
    np.testing.assert_array_equal([c.upper for c in controls], robot.upper)


def test_revolute_joints_are_shown_in_degrees_and_prismatic_in_meters():
    revolute, prismatic = joint_controls(robot_to_urdf(load_preset('stanford')))[2:4][::-1]
    assert (revolute.unit, prismatic.unit) == ('°', 'm')
    assert revolute.shown(math.pi / 2) == pytest.approx(90.0)
    assert revolute.taken(-45.0) == pytest.approx(-math.pi / 4)
    assert prismatic.shown(0.25) == 0.25 and prismatic.taken(0.25) == 0.25


@pytest.mark.parametrize('text, words', [
    ('not xml <', 'robot_description is not XML'),
    ('<html/>', 'the root element is <html>, not <robot>'),
    ('<robot><joint name="j" type="revolute"><limit lower="a" upper="1"/></joint></robot>',
     "joint 'j' has no numeric lower and upper limits"),
])
def test_a_description_that_is_not_a_urdf_is_refused_naming_what_is_wrong(text, words):
    with pytest.raises(ValueError, match=words):
        joint_controls(text)


def test_the_puma_table_is_shown_in_degrees_as_the_seed_does():
    table = Table.from_parameters(robot_to_parameters(load_preset('puma560')))
    assert [row.name for row in table.rows] == [f'joint{k}' for k in range(1, 7)]
    assert [round(row.alpha, 9) for row in table.rows] == [90.0, 0.0, -90.0, 90.0, -90.0, 0.0]
    assert (table.rows[0].joint_min, table.rows[0].joint_max) == pytest.approx((-160.0, 160.0))
    assert table.rows[1].a == pytest.approx(0.4318)
    assert table.rows[0].unit('joint_min') == '°' and table.rows[0].unit('d') == 'm'


@settings(max_examples=60, deadline=None)
@given(robots(max_dof=6), st.data())
def test_an_unedited_table_gives_back_the_same_robot_and_an_edit_only_its_cell(robot, data):
    parameters = robot_to_parameters(robot)
    table = Table.from_parameters(parameters)
    # not through degrees and back: limits equal to the home stay exactly equal
    assert robot_from_parameters(table.to_parameters()) == robot_from_parameters(parameters)
    row = data.draw(st.integers(0, robot.dof - 1))
    shown = data.draw(st.floats(-170.0, 170.0))
    edited = table.with_cell(row, 'alpha', shown).to_parameters()
    assert edited['alpha'][row] == math.radians(shown)
    assert [v for k, v in enumerate(edited['alpha']) if k != row] == [
        v for k, v in enumerate(parameters['alpha']) if k != row]


def test_rows_are_added_with_a_new_name_and_removed_down_to_one():
    table = Table((TableRow('joint1', theta=10.0), TableRow('joint3')))
    added = table.with_row_added()
    assert [row.name for row in added.rows] == ['joint1', 'joint3', 'joint4']
    assert added.rows[2].theta == 0.0 and added.rows[2].joint_type == 'revolute'
    assert Table((TableRow('only'),)).with_row_removed().rows == (TableRow('only'),)
    assert added.with_row_removed() == table
    full = Table(tuple(TableRow(f'j{k}') for k in range(MAX_JOINTS)))
    assert full.with_row_added() is full
    changed = table.with_cell(1, 'joint_type', 'prismatic')
    assert changed.rows[1].joint_type == 'prismatic' and changed.rows[0] == table.rows[0]


@given(st.lists(st.floats(-3.2, 3.2), min_size=6, max_size=6))
def test_the_readout_shows_the_seed_numbers_and_the_manipulability(q):
    puma = load_preset('puma560')
    pose = puma.fk(np.array(q))
    markdown = readout_markdown(pose, 0.0123456)
    seed = readout_text(pose).splitlines()  # 'n:  1.000 ...' one vector a line
    for column, line in enumerate(seed):
        values = [float(v) for v in line.split(':')[1].split()]
        rows = [r for r in markdown.splitlines() if r.startswith(('| x', '| y', '| z'))]
        assert [float(r.split('|')[2 + column]) for r in rows] == values
    assert markdown.endswith('manipulability: 0.01235')


# ---------------------------------------------------------------------- what a peer sends
def one_joint_urdf(lower, upper, name='j1'):
    return (f'<robot name="r"><link name="a"/><link name="b"/><joint name="{name}" '
            f'type="revolute"><parent link="a"/><child link="b"/>'
            f'<limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint></robot>')


@pytest.mark.parametrize('lower, upper, words', [
    ('nan', '1', "joint 'j1' has limits nan and 1, not finite numbers"),
    ('-inf', '1', "joint 'j1' has limits -inf and 1, not finite numbers"),
    ('2', '1', "joint 'j1' has its lower limit 2 above its upper 1"),
    ('-1e300', '1', 'not finite numbers')])
def test_a_spoofed_description_without_sound_limits_is_refused_naming_the_joint(lower, upper,
                                                                                words):
    with pytest.raises(ValueError, match=re.escape(words)):
        joint_controls(one_joint_urdf(lower, upper))


def test_a_description_too_long_or_with_a_joint_twice_is_refused():
    with pytest.raises(ValueError, match='more than the 1,048,576 a robot may have'):
        joint_controls('<robot>' + ' ' * (1 << 20) + '</robot>')
    twice = one_joint_urdf(-1, 1).replace('</robot>', one_joint_urdf(-1, 1)[
        one_joint_urdf(-1, 1).index('<joint'):])
    with pytest.raises(ValueError, match="joint 'j1' comes twice"):
        joint_controls(twice)


@given(st.one_of(st.none(), st.booleans(), st.text(max_size=5), st.floats(),
                 st.lists(st.floats(), max_size=4), st.integers(-10 ** 12, 10 ** 12)))
def test_a_slider_value_from_a_page_is_a_finite_joint_value_inside_the_limits_or_none(value):
    control = joint_controls(one_joint_urdf(-1.5, 1.5))[0]
    taken = checked_joint_value(control, value)
    if taken is not None:
        assert math.isfinite(taken) and -1.5 <= taken <= 1.5
    else:
        assert not (isinstance(value, (int, float)) and not isinstance(value, bool)
                    and math.isfinite(value) and abs(value) <= 1e9)


@pytest.mark.parametrize('field, value, taken', [
    ('base_xyz', (1, 2, 3), (1.0, 2.0, 3.0)), ('base_xyz', (1.0, 2.0), None),
    ('tool_rpy', [0.0, float('nan'), 0.0], None), ('tool_rpy', 'abc', None),
    ('convention', 'modified', 'modified'), ('convention', 'Standard', None),
    ('joint_type', 'prismatic', 'prismatic'), ('joint_type', 'Revolute', None),
    ('name', 'elbow', 'elbow'), ('name', '', None), ('name', 'x' * 65, None), ('name', 3, None),
    ('theta', 12, 12.0), ('theta', float('inf'), None), ('d', '1', None), ('a', True, None),
    ('joint_min', 1e10, None)])
def test_a_table_cell_from_a_page_is_taken_only_as_its_kind(field, value, taken):
    assert checked_cell(field, value) == taken


def test_a_table_whose_pose_is_not_three_numbers_is_refused_by_name():
    parameters = robot_to_parameters(load_preset('scara'))
    parameters['base_xyz'] = [0.0, 1.0]
    with pytest.raises(ValueError, match=re.escape('base_xyz is [0.0, 1.0], not three finite')):
        Table.from_parameters(parameters)


# a Puma 560 pose clear of its singularities, whose solutions the limits leave several of
PUMA_Q = np.radians([20.0, 30.0, -60.0, 10.0, 40.0, 30.0])


def test_the_solutions_of_the_shown_pose_hold_where_the_robot_is_and_step_round_them():
    puma = load_preset('puma560')
    q = PUMA_Q
    shown = PoseSolutions.of(puma, puma.joint_names, q, puma.fk(q))
    count = len(shown.solutions)
    assert count >= 2
    np.testing.assert_allclose(shown.solutions.q[shown.index], q, rtol=0.0, atol=1e-9)
    visited = [shown.step(by) for by in range(count)]
    np.testing.assert_array_equal(visited[0], shown.solutions.q[shown.index])
    np.testing.assert_array_equal(shown.step(count), visited[0])  # round the list
    np.testing.assert_array_equal(shown.step(-1), visited[-1])
    for other in visited:
        np.testing.assert_allclose(puma.fk(other), puma.fk(q), rtol=0.0, atol=1e-9)
    assert shown.markdown() == (f'{count} solutions of this pose; the robot is at '
                                f'{shown.index + 1}: {shown.solutions.branches[shown.index]}')


def test_no_solutions_are_shown_without_a_closed_form_or_for_another_robots_pose():
    puma = load_preset('puma560')
    q = PUMA_Q
    moved = puma.fk(q)
    moved[0, 3] += 1e-3  # the published pose is not this table's: another robot runs
    assert PoseSolutions.of(puma, puma.joint_names, q, moved) is None
    assert PoseSolutions.of(puma, puma.joint_names, q[:5], puma.fk(q)) is None
    three = load_preset('default')
    assert PoseSolutions.of(three, three.joint_names, three.home, three.fk(three.home)) is None
    assert PoseSolutions.of(None, puma.joint_names, q, puma.fk(q)) is None
    assert PoseSolutions.of(puma, puma.joint_names[::-1], q, puma.fk(q)) is None
    assert PoseSolutions.robot_of({'joint_types': 'revolute'}) is None  # refused by the node
    assert PoseSolutions.robot_of(robot_to_parameters(puma)) == puma

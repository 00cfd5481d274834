"""The robot model and its forward kinematics, against numbers from outside the project."""

import copy
from functools import reduce
import math
import pickle
import re

from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.kinematics import dh_transform, rot_z, translation, xyz_rpy_to_transform
from dh_robot_sim.robot import repeated_names
from hypothesis import given, settings, strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest
from strategies import robots

DEG = np.pi / 180.0

# Corke's Robotics Toolbox for Python 1.x, models.DH.Puma560().fkine(q).A at the seed's two
# comparison configurations, with the toolbox's 0.67183 m shoulder height taken out of z
# (the classic MATLAB table the seed used has d1 = 0).
PUMA_SEED_POSES = [
    ([-60, 30, -10, -20, 90, -180], [
        [0.171010071663, -0.974494583771, -0.145312978054, -0.007276496004],
        [-0.296198132726, -0.19151111078, 0.93572974764, -0.28749673922],
        [-0.939692620786, -0.116977778441, -0.321393804843, 0.628602282565]]),
    ([150, -45, 30, 45, 0, 90], [
        [0.237952960353, 0.945059741539, -0.224143868042, -0.30316402092],
        [-0.953878786642, 0.27086608475, 0.129409522551, 0.34829464487],
        [0.183012701892, 0.183012701892, 0.965925826289, 0.10650403706]]),
]

# The same toolbox: DHRobot of RevoluteMDH links (puma560_modified's table) at
# q = (10, 20, 30, 40, 50, 60) deg; Stanford() at (10, 20 deg, 0.5 m, 40, 50, 60 deg);
# Cobra600() at (10, 20 deg, 0.1 m, 40 deg).
TOOLBOX_POSES = [
    ('puma560_modified', [10 * DEG, 20 * DEG, 30 * DEG, 40 * DEG, 50 * DEG, 60 * DEG], [
        [-0.636562136212, 0.022715837625, -0.770890807743, 0.112748409101],
        [0.77118000595, 0.029595573325, -0.635928848585, -0.132484176557],
        [0.008369298961, -0.999303804036, -0.036357421173, 0.440790689946]]),
    ('stanford', [10 * DEG, 20 * DEG, 0.5, 40 * DEG, 50 * DEG, 60 * DEG], [
        [0.62219079172, 0.116916597547, 0.774085995169, 0.145195283063],
        [0.424966961152, 0.779980074865, -0.45938454996, 0.161364383885],
        [-0.657481331011, 0.614785809881, 0.435610729138, 0.881846310393]]),
    ('scara', [10 * DEG, 20 * DEG, 0.1, 40 * DEG], [
        [0.984807753012, -0.173648177667, 0.0, 0.55821950577],
        [-0.173648177667, -0.984807753012, 0.0, 0.193935657742],
        [0.0, 0.0, -1.0, 0.287]]),
]


def test_puma560_home_matches_corke():
    puma = load_preset('puma560')
    transform = puma.fk(puma.home)
    np.testing.assert_allclose(transform[:3, 3], [0.4521, -0.15005, 0.4318], atol=1e-12)
    np.testing.assert_allclose(transform[:3, 2], [0.0, 0.0, 1.0], atol=1e-12)


@pytest.mark.parametrize('degrees, expected', PUMA_SEED_POSES)
def test_puma560_seed_configurations_match_toolbox(degrees, expected):
    transform = load_preset('puma560').fk(np.array(degrees) * DEG)
    np.testing.assert_allclose(transform[:3], expected, atol=1e-9)


@pytest.mark.parametrize('preset, q, expected', TOOLBOX_POSES)
def test_presets_match_toolbox(preset, q, expected):
    np.testing.assert_allclose(load_preset(preset).fk(q)[:3], expected, atol=1e-9)


def test_toolbox_test_chain():
    # robotics-toolbox-python's own DHRobot test: prismatic (theta 0), revolute, prismatic
    # (theta 2), revolute, at q = (1, 2, 3, 4): R = Rz(8), p = (0, 0, 4).
    robot = Robot(['prismatic', 'revolute', 'prismatic', 'revolute'],
                  theta=[0, 0, 2, 0], d=[0, 0, 0, 0], a=[0, 0, 0, 0], alpha=[0, 0, 0, 0],
                  joint_min=[-10] * 4, joint_max=[10] * 4)
    expected = rot_z(8.0)
    expected[:3, 3] = (0.0, 0.0, 4.0)
    np.testing.assert_allclose(robot.fk([1, 2, 3, 4]), expected, atol=1e-12)


def test_modified_puma_is_the_standard_puma():
    standard, modified = load_preset('puma560'), load_preset('puma560_modified')
    qs = np.array([standard.random(np.random.default_rng(seed)) for seed in range(200)])
    np.testing.assert_allclose(modified.fk_batch(qs), standard.fk_batch(qs), atol=1e-12)


@pytest.mark.parametrize('name', PRESETS)
def test_fk_is_the_product_of_link_matrices(name):
    robot = load_preset(name)
    q = robot.random(np.random.default_rng(7))
    theta, d = robot.joint_parameters(q)
    links = [dh_transform(*row, robot.convention) for row in zip(theta, d, robot.a, robot.alpha)]
    expected = reduce(np.matmul, [robot.base] + links + [robot.tool])
    np.testing.assert_allclose(robot.fk(q), expected, atol=1e-12)


def test_base_and_tool_are_applied():
    base = xyz_rpy_to_transform([0.5, -0.2, 1.0], [0.1, 0.2, 0.3])
    tool = translation(0.0, 0.0, 0.1)
    plain = load_preset('puma560')
    placed = Robot(plain.joint_types, plain.theta, plain.d, plain.a, plain.alpha,
                   plain.lower, plain.upper, base=base, tool=tool)
    q = plain.random(np.random.default_rng(1))
    np.testing.assert_allclose(placed.fk(q), base @ plain.fk(q) @ tool, atol=1e-12)
    np.testing.assert_allclose(placed.frames(q)[0], base, atol=1e-15)
    np.testing.assert_allclose(placed.fk_batch(q[None])[0], placed.fk(q), atol=1e-12)


def test_defaults_and_attributes():
    robot = Robot(['revolute', 'prismatic'], [0.1, 0.0], [0.0, 0.3], [0.2, 0.0], [0.0, 0.0],
                  [-1.0, 0.0], [1.0, 0.5])
    assert robot.dof == 2
    assert robot.joint_names == ('joint1', 'joint2')
    assert robot.joint_types == ('revolute', 'prismatic')
    np.testing.assert_array_equal(robot.home, [0.1, 0.3])
    np.testing.assert_array_equal(robot.lower, [-1.0, 0.0])
    np.testing.assert_array_equal(robot.upper, [1.0, 0.5])
    assert robot.frames(robot.home).shape == (3, 4, 4)
    np.testing.assert_array_equal(robot.clamp([5.0, -1.0]), [1.0, 0.0])


def _table(**changes):
    table = {'joint_types': ['revolute', 'prismatic'], 'theta': [0.0, 0.0], 'd': [0.0, 0.2],
             'a': [0.3, 0.0], 'alpha': [0.0, 0.0], 'joint_min': [-1.0, 0.1],
             'joint_max': [1.0, 0.5], 'joint_names': ['shoulder', 'slide']}
    table.update(changes)
    return table


@pytest.mark.parametrize('changes, words', [
    ({'d': [0.0]}, ['d', '1 values for 2 joints']),
    ({'joint_names': ['a']}, ['joint_names', '1 names for 2 joints']),
    ({'joint_types': ['revolute', 'spherical']}, ["joint 2 ('slide')", 'spherical']),
    ({'joint_min': [2.0, 0.1]}, ["joint 1 ('shoulder')", 'joint_min', 'joint_max']),
    ({'theta': [1.5, 0.0]}, ["joint 1 ('shoulder')", 'home theta', 'outside']),
    ({'d': [0.0, 0.6]}, ["joint 2 ('slide')", 'home d', 'outside']),
    ({'a': [float('nan'), 0.0]}, ["joint 1 ('shoulder')", 'a', 'finite']),
    ({'alpha': [0.0, float('inf')]}, ["joint 2 ('slide')", 'alpha', 'finite']),
    ({'joint_max': [1.0, 'x']}, ["joint 2 ('slide')", 'joint_max', 'not a number']),
    ({'joint_types': [], 'theta': [], 'd': [], 'a': [], 'alpha': [], 'joint_min': [],
      'joint_max': [], 'joint_names': None}, ['no joints']),
    ({'joint_names': ['same', 'same']}, ["joint 2 ('same')", 'twice']),
    ({'convention': 'craig'}, ['convention', 'craig']),
    ({'base': np.ones((4, 4))}, ['base', 'rigid']),
    ({'tool': np.eye(3)}, ['tool', '4x4']),
    ({'tool': np.full((4, 4), np.nan)}, ['tool', 'NaN']),
])
def test_bad_tables_name_the_joint_and_field(changes, words):
    with pytest.raises(ValueError) as error:
        Robot(**_table(**changes))
    for word in words:
        assert word in str(error.value)


def test_wrong_configuration_shape_is_refused():
    robot = Robot(**_table())
    with pytest.raises(ValueError, match='expected 2 joint values'):
        robot.fk([0.0])
    with pytest.raises(ValueError, match='N x 2'):
        robot.fk_batch(np.zeros((3, 3)))


# ----------------------------------------------------------------------------- properties
@settings(max_examples=60, deadline=None)
@given(robots(), st.integers(1, 12), st.integers(0, 2 ** 32 - 1))
def test_fk_batch_equals_fk_row_by_row(robot, n, seed):
    rng = np.random.default_rng(seed)
    qs = np.array([robot.random(rng) for _ in range(n)])
    batch = robot.fk_batch(qs)
    for q, transform in zip(qs, batch):
        np.testing.assert_allclose(transform, robot.fk(q), atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(robots(), st.integers(0, 2 ** 32 - 1))
def test_last_frame_times_tool_is_fk(robot, seed):
    q = robot.random(np.random.default_rng(seed))
    frames = robot.frames(q)
    assert frames.shape == (robot.dof + 1, 4, 4)
    np.testing.assert_allclose(frames[-1] @ robot.tool, robot.fk(q), atol=1e-9)
    np.testing.assert_allclose(frames[0], robot.base, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(robots(), st.data())
def test_clamp_is_idempotent_and_inside_limits(robot, data):
    q = data.draw(hnp.arrays(float, robot.dof, elements=st.floats(-1e6, 1e6)))
    clamped = robot.clamp(q)
    assert np.all(clamped >= robot.lower) and np.all(clamped <= robot.upper)
    np.testing.assert_array_equal(robot.clamp(clamped), clamped)
    inside = (q >= robot.lower) & (q <= robot.upper)
    np.testing.assert_array_equal(clamped[inside], q[inside])


@settings(max_examples=60, deadline=None)
@given(robots(), st.integers(0, 2 ** 32 - 1))
def test_random_is_inside_limits(robot, seed):
    rng = np.random.default_rng(seed)
    for _ in range(20):
        q = robot.random(rng)
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)


def test_fk_batch_crosses_block_boundaries():
    robot = load_preset('stanford')
    qs = np.array([robot.random(np.random.default_rng(s)) for s in range(2500)])
    batch = robot.fk_batch(qs)
    for i in (0, 1023, 1024, 2047, 2048, 2499):
        np.testing.assert_allclose(batch[i], robot.fk(qs[i]), atol=1e-12)
    assert robot.fk_batch(np.zeros((0, 6))).shape == (0, 4, 4)


# ----------------------------------------------------------------------------- fuzzing
junk = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 20, 10 ** 20),
                 st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5),
                 st.lists(st.floats(-2.0, 2.0), max_size=3), st.just({'a': 1}))
columns = st.one_of(junk, st.lists(st.one_of(st.floats(-4.0, 4.0), junk), max_size=7),
                    hnp.arrays(float, st.integers(0, 7), elements=st.floats(-4.0, 4.0)))
names = st.one_of(st.none(), st.lists(st.one_of(st.text(max_size=4), junk), max_size=7))
types = st.one_of(junk, st.lists(st.one_of(st.sampled_from(['revolute', 'prismatic']), junk),
                                 max_size=7))
transforms = st.one_of(st.none(), junk, hnp.arrays(float, st.sampled_from([(4, 4), (3, 3), 4]),
                                                   elements=st.floats(allow_nan=True)))


@settings(max_examples=200, deadline=None)
@given(robots(scale=1e5), st.integers(0, 2 ** 32 - 1))
def test_every_valid_table_gives_finite_poses_everywhere_inside_its_limits(robot, seed):
    # valid by construction, with numbers up to 1e5 m or rad: nothing overflows into a NaN
    rng = np.random.default_rng(seed)
    for q in (robot.home, robot.random(rng), robot.lower, robot.upper):
        assert np.all(np.isfinite(robot.fk(q)))
        assert np.all(np.isfinite(robot.frames(q)))
        assert np.all(np.isfinite(robot.jacobian(q)))
        assert math.isfinite(robot.manipulability(q))
    assert np.all(np.isfinite(robot.fk_batch(np.array([robot.home, robot.upper]))))


def table_of(robot):
    """Return the keyword arguments that rebuild ``robot``."""
    return {'joint_types': list(robot.joint_types), 'theta': list(robot.theta),
            'd': list(robot.d), 'a': list(robot.a), 'alpha': list(robot.alpha),
            'joint_min': list(robot.lower), 'joint_max': list(robot.upper),
            'joint_offset': list(robot.joint_offset), 'joint_names': list(robot.joint_names),
            'convention': robot.convention, 'base': robot.base, 'tool': robot.tool}


bad_numbers = st.sampled_from([math.nan, math.inf, -math.inf, 'x', True, None, 1e7, [1.0]])
NUMBER_FIELDS = ('theta', 'd', 'a', 'alpha', 'joint_min', 'joint_max', 'joint_offset')


@st.composite
def spoiled_tables(draw):
    """Draw a valid table with exactly one thing wrong, and the field a message must name."""
    table = table_of(draw(robots(max_dof=6)))
    dof = len(table['joint_types'])
    kind = draw(st.sampled_from(['number', 'length', 'type', 'name', 'convention',
                                 'transform', 'limits']))
    joint = draw(st.integers(0, dof - 1))
    if kind == 'number':
        field = draw(st.sampled_from(NUMBER_FIELDS))
        table[field][joint] = draw(bad_numbers)
    elif kind == 'length':
        field = draw(st.sampled_from(NUMBER_FIELDS + ('joint_names',)))
        table[field] = table[field] + table[field][:1]
    elif kind == 'type':
        field = 'joint_types'
        table[field][joint] = draw(st.sampled_from(['rotary', '', 'Revolute', 3]))
    elif kind == 'name':
        field = 'joint_names'
        table[field][joint] = draw(st.sampled_from(['', '  ', 7, None]))
    elif kind == 'convention':
        field = 'convention'
        table[field] = draw(st.sampled_from(['craig', '', None, 1]))
    elif kind == 'transform':
        field = draw(st.sampled_from(['base', 'tool']))
        spoiled = np.array(table[field])
        # the rotation made not orthonormal, or a NaN anywhere in the top rows
        if draw(st.booleans()):
            spoiled[draw(st.integers(0, 2)), draw(st.integers(0, 2))] += 0.5
        else:
            spoiled[draw(st.integers(0, 2)), draw(st.integers(0, 3))] = math.nan
        table[field] = spoiled
    else:
        field = 'joint_min'
        table['joint_min'][joint] = table['joint_max'][joint] + draw(st.floats(0.01, 2.0))
    return table, field


@settings(max_examples=300, deadline=None)
@given(spoiled_tables())
def test_a_table_with_one_thing_wrong_is_refused_naming_it(spoiled):
    table, field = spoiled
    with pytest.raises(ValueError) as error:
        Robot(**table)
    message = str(error.value)
    assert field in message, (field, message)


@settings(max_examples=300, deadline=None)
@given(types, columns, columns, columns, columns, columns, columns, names)
def test_arbitrary_junk_is_a_value_error_never_another_exception(
        joint_types, theta, d, a, alpha, joint_min, joint_max, joint_names):
    try:
        Robot(joint_types, theta, d, a, alpha, joint_min, joint_max, joint_names)
    except ValueError as error:
        assert str(error).strip()


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(['joint_types', 'theta', 'd', 'a', 'alpha', 'joint_min',
                                        'joint_max', 'joint_names', 'convention', 'base_xyz',
                                        'base_rpy', 'tool_xyz', 'tool_rpy', 'angle_unit']),
                       st.one_of(columns, types, names)))
def test_arbitrary_parameter_mappings_give_a_robot_or_a_value_error(parameters):
    from dh_robot_sim.parameters import robot_from_parameters
    try:
        robot = robot_from_parameters(parameters)
    except ValueError as error:
        assert str(error).strip()
        return
    assert np.all(np.isfinite(robot.fk(robot.home)))


# ---------------------------------------------------------------------- joint_offset
@settings(max_examples=100, deadline=None)
@given(robots(), st.integers(0, 2 ** 32 - 1))
def test_an_offset_adds_to_the_dh_variable(robot, seed):
    # fk(q) is the zero-offset table with theta (revolute) or d (prismatic) set to q + offset
    q = robot.random(np.random.default_rng(seed))
    variable = q + robot.joint_offset
    theta = np.where(robot.is_revolute, variable, robot.theta)
    d = np.where(robot.is_revolute, robot.d, variable)
    expected = robot.base.copy()
    for i in range(robot.dof):
        expected = expected @ dh_transform(theta[i], d[i], robot.a[i], robot.alpha[i],
                                           robot.convention)
    np.testing.assert_allclose(robot.fk(q), expected @ robot.tool, atol=1e-9)
    np.testing.assert_allclose(robot.joint_parameters(q), (theta, d), atol=1e-15)
    np.testing.assert_allclose(robot.fk_batch([q])[0], robot.fk(q), atol=1e-9)
    np.testing.assert_allclose(robot.home, np.where(robot.is_revolute, robot.theta, robot.d)
                               - robot.joint_offset, atol=1e-12)


def test_an_offset_moves_home_and_is_part_of_the_robot():
    plain = Robot(['revolute', 'prismatic'], [0.5, 0.0], [0.1, 0.3], [0.2, 0.0], [0.0, 0.0],
                  [-1.0, 0.0], [1.0, 0.5])
    shifted = Robot(['revolute', 'prismatic'], [0.5, 0.0], [0.1, 0.3], [0.2, 0.0], [0.0, 0.0],
                    [-1.0, 0.0], [1.0, 0.5], joint_offset=[0.25, 0.1])
    np.testing.assert_allclose(shifted.home, [0.25, 0.2])  # theta - offset, d - offset
    np.testing.assert_allclose(shifted.fk(shifted.home), plain.fk(plain.home), atol=1e-15)
    np.testing.assert_allclose(shifted.fk([0.0, 0.0]), plain.fk([0.25, 0.1]), atol=1e-15)
    assert shifted != plain
    np.testing.assert_array_equal(plain.joint_offset, [0.0, 0.0])
    assert Robot(['revolute'], [0], [0], [1], [0], [-1], [1], joint_offset=[]) == \
        Robot(['revolute'], [0], [0], [1], [0], [-1], [1])


@pytest.mark.parametrize('offset, words', [
    ([0.1], 'joint_offset: 1 values for 2 joints'),
    ([0.0, math.nan], "joint 2 ('joint2'): joint_offset is nan, must be finite"),
    ([0.0, 'x'], "joint 2 ('joint2'): joint_offset is not a number"),
    ('00', 'joint_offset: expected a list of 2 numbers'),
    ([2.0, 0.0], "joint 1 ('joint1'): home q = theta - joint_offset (-2) is outside the "
                 'limits [-1, 1]'),
    ([0.0, 0.5], "joint 2 ('joint2'): home q = d - joint_offset (-0.2) is outside"),
])
def test_bad_offsets_name_the_joint_and_field(offset, words):
    with pytest.raises(ValueError) as error:
        Robot(['revolute', 'prismatic'], [0.0, 0.3], [0.0, 0.3], [0.2, 0.0], [0.0, 0.0],
              [-1.0, 0.0], [1.0, 0.5], joint_offset=offset)
    assert words in str(error.value)


@pytest.mark.parametrize('name', ['gen3', 'stanford'])
def test_the_jacobian_of_an_offset_robot_is_the_derivative_of_fk(name):
    base = load_preset(name)
    robot = Robot(base.joint_types, base.theta + 0.3, base.d + 0.05 * ~base.is_revolute,
                  base.a, base.alpha, base.lower, base.upper, base.joint_names,
                  base.convention, base.base, base.tool,
                  joint_offset=base.joint_offset + np.where(base.is_revolute, 0.3, 0.05))
    q = robot.random(np.random.default_rng(5))
    h = 1e-7
    numeric = np.empty((3, robot.dof))
    for i in range(robot.dof):
        step = np.zeros(robot.dof)
        step[i] = h
        numeric[:, i] = (robot.fk(q + step)[:3, 3] - robot.fk(q - step)[:3, 3]) / (2 * h)
    np.testing.assert_allclose(robot.jacobian(q)[:3], numeric, atol=1e-6)


def test_a_robot_is_read_only():
    robot = load_preset('puma560')
    for array in (robot.theta, robot.d, robot.a, robot.alpha, robot.lower, robot.upper,
                  robot.joint_offset, robot.home, robot.base, robot.tool, robot.is_revolute):
        with pytest.raises(ValueError, match='read-only'):
            array[0] = 1.0
    with pytest.raises(TypeError):
        robot.joint_index['joint1'] = 3


@pytest.mark.parametrize('name', ['_theta', 'theta', 'dof', '_links', 'anything'])
def test_no_attribute_of_a_robot_can_be_set_or_deleted_once_it_is_made(name):
    robot = load_preset('puma560')
    with pytest.raises(AttributeError, match=f"a Robot is immutable: cannot set '{name}'"):
        setattr(robot, name, 1.0)
    with pytest.raises(AttributeError, match='a Robot is immutable: cannot delete'):
        delattr(robot, name)
    assert robot == load_preset('puma560')


@pytest.mark.parametrize('name', ['stanford', 'puma560_modified', 'panda'])
def test_a_robot_pickles_and_copies_as_the_same_immutable_robot(name):
    robot = load_preset(name)
    for copied in (pickle.loads(pickle.dumps(robot)), copy.copy(robot), copy.deepcopy(robot)):
        assert copied == robot and copied is not robot
        assert copied.joint_names == robot.joint_names
        assert not copied.home.flags.writeable
        with pytest.raises(AttributeError):
            copied.convention = 'modified'
        q = robot.random(np.random.default_rng(3))
        np.testing.assert_array_equal(copied.fk(q), robot.fk(q))


@pytest.mark.parametrize('arguments, message', [
    ({'joint_types': 'revolute'}, "joint_types: expected a list of joint types, got 'revolute'"),
    ({'joint_names': 'a'}, "joint_names: expected a list of names, got 'a'"),
    ({'base': [[1, 0], [0, 1]]}, 'base: expected a 4x4 homogeneous transform, got shape (2, 2)'),
    ({'tool': 'x'}, 'tool: expected a 4x4 homogeneous transform'),
    ({'base': xyz_rpy_to_transform([2e6, 0, 0], [0, 0, 0])},
     'base: a translation beyond 1e+06 m'),
    ({'theta': [1e6 + 1]}, "joint 1 ('joint1'): theta is 1e+06, beyond the 1e+06 (m or rad)"),
    ({'tool': [['x'] * 4] * 4}, 'tool: expected a 4x4 homogeneous transform'),
    # a last row not 0 0 0 1 is no translation, however large or small its entries
    ({'base': [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 2e6]]},
     'base: not a rigid transform (rotation not orthonormal with det +1, or last row not '
     '0 0 0 1)'),
    ({'tool': [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1e-310]]},
     'tool: not a rigid transform'),
    ({'convention': 'craig'},
     "convention: unknown D-H convention 'craig', expected one of standard, modified"),
    ({'joint_types': []}, 'joint_types: the robot has no joints; give at least one'),
    ({'joint_names': ['a', 'b']}, 'joint_names: 2 names for 1 joints (one per joint_types '
                                  'entry)'),
    ({'d': [0.0, 0.0]}, 'd: 2 values for 1 joints (one per joint_types entry)'),
    ({'joint_names': [' ']}, "joint 1: joint_names entry ' ' is not a non-empty string"),
    ({'joint_names': ['1st']}, "joint 1: joint_names entry '1st' is not a ROS name (letters, "
                               'digits and _, not starting with a digit, at most 64)'),
    ({'joint_names': ['base_joint']}, "joint 1: joint_names entry 'base_joint' is a name the "
                                      'URDF gives its own fixed joints'),
    ({'a': [5e-324]}, "joint 1 ('joint1'): a is 4.94066e-324, a subnormal number no params "
                      'file can hold; write 0'),
])
def test_each_refusal_says_exactly_what_is_wrong(arguments, message):
    table = {'joint_types': ['revolute'], 'theta': [0.0], 'd': [0.0], 'a': [1.0],
             'alpha': [0.0], 'joint_min': [-1.0], 'joint_max': [1.0], **arguments}
    with pytest.raises(ValueError) as error:
        Robot(**table)
    assert str(error.value).startswith(message)


def test_a_huge_name_from_a_peer_is_quoted_cut_to_70_characters():
    with pytest.raises(ValueError) as error:
        Robot(['revolute'], [0.0], [0.0], [1.0], [0.0], [-1.0], [1.0], ['j' * 100000])
    assert str(error.value).startswith(f"joint 1: joint_names entry '{'j' * 70}' is not a ")


def test_a_configuration_that_is_not_numbers_is_a_value_error():
    for robot in (load_preset('stanford'), load_preset('gen3')):  # gen3 has joint offsets
        junk = ['x'] * robot.dof
        for compute in (robot.fk, robot.frames, robot.jacobian, robot.clamp):
            with pytest.raises(ValueError):
                compute(junk)
        for compute in (robot.fk_batch, robot.frames_batch):
            with pytest.raises(ValueError):
                compute([junk])


def test_the_magnitude_limit_itself_is_allowed():
    robot = Robot(['revolute'], [0.0], [1e6], [1e6], [0.0], [-1.0], [1.0],
                  base=xyz_rpy_to_transform([1e6, 0, 0], [0, 0, 0]))
    assert robot.fk([0.0])[0, 3] == 2e6


def test_a_robot_has_at_most_100_joints_with_ros_names_the_urdf_does_not_use():
    def revolute(count, names=None):
        return Robot(['revolute'] * count, [0.0] * count, [0.0] * count, [0.1] * count,
                     [0.0] * count, [-1.0] * count, [1.0] * count, names)
    assert revolute(100).dof == 100
    with pytest.raises(ValueError, match='101 joints, more than the 100 a robot may have'):
        revolute(101)
    for name in ('shoulder_pan_joint', 'A1', '_x', 'j' * 64):
        assert revolute(1, [name]).joint_names == (name,)
    for name, words in (('1st', 'is not a ROS name'), ('a b', 'is not a ROS name'),
                        ('a<b>', 'is not a ROS name'), ('x\x07', 'is not a ROS name'),
                        ('j' * 65, 'is not a ROS name'), ('base_joint', 'gives its own'),
                        ('tool_joint', 'gives its own'), ('link3_fixed', 'gives its own')):
        with pytest.raises(ValueError, match=re.escape(words)):
            revolute(1, [name])


def test_a_subnormal_number_is_refused_naming_the_field_it_cannot_be_saved():
    with pytest.raises(ValueError, match=r"joint 1 \('joint1'\): a is 4.94066e-324, a subnormal"):
        Robot(['revolute'], [0.0], [0.0], [5e-324], [0.0], [-1.0], [1.0])
    with pytest.raises(ValueError, match='base: a subnormal translation'):
        Robot(['revolute'], [0.0], [0.0], [1.0], [0.0], [-1.0], [1.0],
              base=xyz_rpy_to_transform([1e-310, 0.0, 0.0], [0.0, 0.0, 0.0]))
    # a rotation may hold subnormal products: only the given numbers are checked
    robot = Robot(['revolute'], [0.0], [0.0], [1.0], [0.0], [-1.0], [1.0],
                  tool=xyz_rpy_to_transform([0.0, 0.0, 0.1], [1e-200, 1e-200, 0.0]))
    assert robot.dof == 1


def test_the_one_line_summary_gives_the_joint_count_kinds_and_convention():
    assert repr(load_preset('stanford')) == 'Robot(6 joints RRPRRR, standard D-H)'
    assert repr(load_preset('example2')) == 'Robot(4 joints RPPR, standard D-H)'
    modified = Robot(['revolute'], [0.0], [0.0], [1.0], [0.0], [-1.0], [1.0],
                     convention='modified')
    assert repr(modified) == 'Robot(1 joints R, modified D-H)'


@given(st.lists(st.sampled_from(['joint1', 'joint2', 'j3', 'x', '']), max_size=12))
def test_repeated_names_are_those_named_more_than_once(names):
    assert repeated_names(names) == sorted({n for n in names if names.count(n) > 1})


@pytest.mark.parametrize('convention', ['standard', 'modified'])
def test_unit_lengths_and_untwisted_links_take_no_shortcut(convention):
    # a = 1, d = 1, theta = 1 and alpha = 0 exactly: values a fast path might take for none
    robot = Robot(['revolute', 'prismatic', 'revolute'], [0.0, 1.0, 0.0], [1.0, 0.5, 1.0],
                  [1.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-3.0, 0.0, -3.0], [3.0, 2.0, 3.0],
                  convention=convention)
    q = np.array([0.4, 1.0, -0.7])
    theta, d = robot.joint_parameters(q)
    links = [dh_transform(*row, convention) for row in zip(theta, d, robot.a, robot.alpha)]
    expected = reduce(np.matmul, links)
    np.testing.assert_allclose(robot.fk(q), expected, atol=1e-14)
    np.testing.assert_allclose(robot.fk_batch(np.array([q, q]))[1], expected, atol=1e-14)


def test_refusals_count_joints_from_one_and_name_them_when_no_names_are_given():
    table = {'joint_types': ['revolute'] * 3, 'theta': [0.0] * 3, 'd': [0.0, 0.0, 'x'],
             'a': [1.0] * 3, 'alpha': [0.0] * 3, 'joint_min': [-1.0] * 3, 'joint_max': [1.0] * 3}
    with pytest.raises(ValueError, match=r"^joint 3 \('joint3'\): d is not a number: 'x'$"):
        Robot(**table, joint_names=None)
    # names that fall short of the table are refused as such, never an IndexError
    with pytest.raises(ValueError, match='joint_names: 2 names for 3 joints'):
        Robot(**table, joint_names=['a', 'b'])


@pytest.mark.parametrize('value', ['0.1', b'0.1', {'a': 1}, 7.0, None])
def test_a_field_that_is_not_a_list_is_refused_naming_it(value):
    table = {'joint_types': ['revolute'], 'theta': [0.0], 'd': [0.0], 'a': [1.0],
             'alpha': [0.0], 'joint_min': [-1.0], 'joint_max': [1.0]}
    table['d'] = value
    with pytest.raises(ValueError, match=r'^d: expected a list of 1 numbers, got '):
        Robot(**table)


@pytest.mark.parametrize('names, words', [
    (['ok', 'bad name'], "joint 2: joint_names entry 'bad name' is not a ROS name"),
    (['ok', 'base_joint'], "joint 2: joint_names entry 'base_joint' is a name the URDF"),
    (['ok', 7], 'joint 2: joint_names entry 7'),
])
def test_a_bad_joint_name_is_refused_naming_its_joint_from_one(names, words):
    with pytest.raises(ValueError) as error:
        Robot(['revolute'] * 2, [0.0] * 2, [0.0] * 2, [1.0] * 2, [0.0] * 2, [-1.0] * 2,
              [1.0] * 2, names)
    assert str(error.value).startswith(words)


def test_manipulability_of_a_redundant_arm_is_not_zero():
    # 7 joints and 6 task rows: J J^T is 6 x 6 and regular, J^T J is 7 x 7 and singular
    robot = load_preset('gen3')
    q = robot.random(np.random.default_rng(3))
    j = robot.jacobian(q)
    assert robot.manipulability(q) == pytest.approx(math.sqrt(np.linalg.det(j @ j.T)), rel=1e-9)
    assert robot.manipulability(q) > 1e-3


def test_random_draws_from_the_generator_given_and_without_one():
    robot = load_preset('puma560')
    first = robot.random(np.random.default_rng(5))
    np.testing.assert_array_equal(first, robot.random(np.random.default_rng(5)))
    expected = np.random.default_rng(5).uniform(robot.lower, robot.upper)
    np.testing.assert_array_equal(first, expected)
    unseeded = robot.random()
    assert unseeded.shape == (6,) and np.all((unseeded >= robot.lower)
                                             & (unseeded <= robot.upper))


def test_offsets_of_one_everywhere_are_still_added():
    plain = load_preset('stanford')
    ones = np.ones(plain.dof)
    robot = Robot(plain.joint_types, plain.theta + 1.0 * plain.is_revolute,
                  plain.d + 1.0 * ~plain.is_revolute, plain.a, plain.alpha, plain.lower,
                  plain.upper, joint_offset=ones)
    q = plain.random(np.random.default_rng(12))
    np.testing.assert_allclose(robot.fk(q), plain.fk(q + ones), atol=1e-12)
    np.testing.assert_allclose(robot.fk_batch(q[None])[0], plain.fk(q + ones), atol=1e-12)


def test_pose_and_jacobian_are_fk_and_the_jacobian():
    robot = load_preset('gen3')
    q = robot.random(np.random.default_rng(13))
    pose, jacobian = robot.pose_and_jacobian(q)
    np.testing.assert_allclose(pose, robot.fk(q), atol=1e-12)
    np.testing.assert_allclose(jacobian, robot.jacobian(q), atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(robots(max_dof=8), st.integers(0, 2 ** 32 - 1), st.integers(1, 7))
def test_frames_batch_gives_each_configuration_its_frames(robot, seed, count):
    rng = np.random.default_rng(seed)
    configurations = np.array([robot.random(rng) for _ in range(count)])
    batch = robot.frames_batch(configurations)
    assert batch.shape == (count, robot.dof + 1, 4, 4)
    for frames, q in zip(batch, configurations):
        np.testing.assert_allclose(frames, robot.frames(q), rtol=0.0, atol=1e-12)


def test_a_jacobian_already_computed_is_not_computed_again(monkeypatch):
    # the state publisher gives the Jacobian of its pose_and_jacobian pass
    robot = load_preset('puma560')
    q = robot.random(np.random.default_rng(21))
    expected = robot.manipulability(q)
    _, jacobian = robot.pose_and_jacobian(q)
    monkeypatch.setattr(Robot, 'jacobian', lambda self, q: pytest.fail('computed again'))
    assert robot.manipulability(q, jacobian=jacobian) == pytest.approx(expected, rel=1e-12)


def test_a_field_gives_the_robots_own_array_documented_and_read_only():
    from dh_robot_sim.robot import _field
    robot = load_preset('puma560')
    theta = _field('_theta', 'D-H theta per joint (rad).')
    assert theta.__get__(robot) is robot.theta
    assert theta.__doc__ == 'D-H theta per joint (rad).'
    with pytest.raises(AttributeError):
        theta.__set__(robot, np.zeros(6))

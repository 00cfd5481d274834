"""Transforms: the rotation vector (matrix log) against SciPy's, rigid-transform checks."""

import math
import re

from dh_robot_sim.kinematics import (dh_transform, is_rigid_transform, matrix_to_quaternion,
                                     matrix_to_rpy, quaternion_to_matrix, rot_x, rot_z,
                                     rotation_vector, rpy_to_matrix)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

unit_vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 1e-3).map(lambda v: np.array(v) / np.linalg.norm(v))


@settings(max_examples=300, deadline=None)
@given(unit_vectors, st.floats(0.0, math.pi))
def test_rotation_vector_is_scipys_rotvec(axis, angle):
    rotation = Rotation.from_rotvec(axis * angle).as_matrix()
    ours = rotation_vector(rotation)
    assert np.linalg.norm(ours) == pytest.approx(angle, abs=1e-9)
    # at pi the axis sign is arbitrary: compare the rotations the vectors stand for
    np.testing.assert_allclose(Rotation.from_rotvec(ours).as_matrix(), rotation, atol=1e-9)
    if angle < math.pi - 1e-3:
        np.testing.assert_allclose(ours, Rotation.from_matrix(rotation).as_rotvec(), atol=1e-9)


@pytest.mark.parametrize('angle', [0.0, 1e-9, 1e-4, math.pi - 1e-7, math.pi])
def test_rotation_vector_at_the_ends_of_its_range(angle):
    for rotation in (rot_x(angle)[:3, :3], rot_z(-angle)[:3, :3]):
        ours = rotation_vector(rotation)
        assert np.linalg.norm(ours) == pytest.approx(angle, abs=1e-9)
        np.testing.assert_allclose(Rotation.from_rotvec(ours).as_matrix(), rotation,
                                   atol=1e-9)


def test_is_rigid_transform():
    transform = rot_x(0.3) @ rot_z(-1.2)
    transform[:3, 3] = (1.0, -2.0, 0.5)
    assert is_rigid_transform(transform)
    mirrored = transform.copy()
    mirrored[:3, 0] *= -1.0
    assert not is_rigid_transform(mirrored)
    scaled = transform.copy()
    scaled[:3, :3] *= 1.01
    assert not is_rigid_transform(scaled)
    broken = transform.copy()
    broken[3, 0] = 0.5
    assert not is_rigid_transform(broken)
    assert not is_rigid_transform(np.full((4, 4), np.nan))
    assert not is_rigid_transform(np.eye(3))


def rodrigues(axis, angle):
    """Return the rotation of ``angle`` about the unit ``axis``, by Rodrigues' formula."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k


def exact_quaternion(axis, angle):
    """Return (x, y, z, w) of ``angle`` about the unit ``axis``, straight from the definition."""
    return np.append(math.sin(0.5 * angle) * np.asarray(axis), math.cos(0.5 * angle))


@settings(max_examples=300, deadline=None)
@given(unit_vectors, st.floats(-math.pi, math.pi), st.floats(1e-3, 1e3))
def test_quaternion_to_matrix_is_rodrigues_at_any_scale(axis, angle, scale):
    quaternion = scale * exact_quaternion(axis, angle)
    np.testing.assert_allclose(quaternion_to_matrix(quaternion), rodrigues(axis, angle),
                               atol=1e-12)
    np.testing.assert_allclose(quaternion_to_matrix(-quaternion), rodrigues(axis, angle),
                               atol=1e-12)


# One rotation per branch of Shepperd's method: the trace, or r00, r11, r22 dominant; each
# also a hair from 180 degrees, where w is near 0 and the sign choice matters.
BRANCHES = [('trace', (0.3, -0.5, 0.8), 0.7), ('r00', (1.0, 0.1, -0.05), math.pi - 0.2),
            ('r11', (0.1, 1.0, 0.05), math.pi - 0.2), ('r22', (0.05, -0.1, 1.0), math.pi - 0.2),
            ('r00 at 180', (1.0, 0.0, 0.0), math.pi), ('r11 at 180', (0.0, 1.0, 0.0), math.pi),
            ('r22 at 180', (0.0, 0.0, 1.0), math.pi),
            ('r22 near 180', (0.0, 0.0, 1.0), math.pi - 1e-9),
            ('r00 near -180', (1.0, 0.0, 0.0), -math.pi + 1e-9)]


@pytest.mark.parametrize('case, axis, angle', BRANCHES, ids=[b[0] for b in BRANCHES])
def test_matrix_to_quaternion_in_every_branch(case, axis, angle):
    axis = np.array(axis) / np.linalg.norm(axis)
    rotation = rodrigues(axis, angle)
    diagonal = np.diag(rotation)
    if case == 'trace':
        assert np.trace(rotation) > 0
    else:
        assert np.trace(rotation) <= 0 and np.argmax(diagonal) == 'r00 r11 r22'.split().index(
            case[:3])
    quaternion = matrix_to_quaternion(rotation)
    assert quaternion[3] >= 0.0 and abs(np.linalg.norm(quaternion) - 1.0) < 1e-15
    np.testing.assert_allclose(quaternion_to_matrix(quaternion), rotation, atol=1e-12)
    expected = Rotation.from_matrix(rotation).as_quat()  # SciPy's, x y z w
    expected = -expected if expected[3] < 0 else expected
    if abs(expected[3]) > 1e-6:  # at 180 degrees q and -q are both right
        np.testing.assert_allclose(quaternion, expected, atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-1.5, 1.5), st.floats(-math.pi, math.pi))
def test_rpy_round_trips_and_is_scipys_extrinsic_xyz(roll, pitch, yaw):
    rotation = rpy_to_matrix(roll, pitch, yaw)
    np.testing.assert_allclose(rotation, Rotation.from_euler('xyz', [roll, pitch, yaw])
                               .as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rpy_to_matrix(*matrix_to_rpy(rotation)), rotation, atol=1e-12)


@pytest.mark.parametrize('pitch', [math.pi / 2, -math.pi / 2])
@pytest.mark.parametrize('roll, yaw', [(0.0, 0.7), (0.4, -1.1), (-2.0, 2.5)])
def test_rpy_at_the_gimbal_lock_gives_the_same_rotation_with_roll_zero(pitch, roll, yaw):
    rotation = rpy_to_matrix(roll, pitch, yaw)
    recovered = matrix_to_rpy(rotation)
    assert recovered[0] == 0.0 and recovered[1] == pytest.approx(pitch, abs=1e-12)
    np.testing.assert_allclose(rpy_to_matrix(*recovered), rotation, atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2), st.lists(st.floats(-1e-5, 1e-5), min_size=3, max_size=3),
       st.floats(0.0, 1e-6), st.booleans())
def test_matrix_to_quaternion_keeps_full_precision_a_hair_from_180_degrees(
        dominant, tilt, short, backwards):
    # the axis is a coordinate axis tilted by at most 1e-5: the branch of the dominant
    # diagonal element keeps every digit, any other branch divides by a component ~1e-5
    axis = np.eye(3)[dominant] + tilt
    axis /= np.linalg.norm(axis)
    angle = (math.pi - short) * (-1.0 if backwards else 1.0)
    quaternion = matrix_to_quaternion(rodrigues(axis, angle))
    expected = exact_quaternion(axis, angle)
    miss = min(np.abs(quaternion - expected).max(), np.abs(quaternion + expected).max())
    assert miss < 1e-12


@pytest.mark.parametrize('yaw', [math.pi / 2, -math.pi / 2])
@pytest.mark.parametrize('roll', [0.3, -2.0])
def test_rpy_with_the_x_axis_turned_onto_y_is_not_taken_for_the_gimbal_lock(roll, yaw):
    # r00 = cos(yaw) cos(pitch) is 0 here, but r10 is not: pitch is 0, far from the lock
    recovered = matrix_to_rpy(rpy_to_matrix(roll, 0.0, yaw))
    np.testing.assert_allclose(recovered, [roll, 0.0, yaw], atol=1e-12)


@pytest.mark.parametrize('angle', [1e-13, 3e-14])
def test_the_rotation_vector_of_a_tiny_turn_is_the_turn(angle):
    for axis, rotation in ((0, rot_x(angle)), (2, rot_z(angle))):
        expected = np.zeros(3)
        expected[axis] = angle
        np.testing.assert_allclose(rotation_vector(rotation[:3, :3]), expected, rtol=1e-6,
                                   atol=0.0)


def test_an_unknown_convention_is_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match=re.escape(
            "convention: unknown D-H convention 'craig', expected one of standard, modified")):
        dh_transform(0.0, 0.0, 1.0, 0.0, 'craig')


@pytest.mark.parametrize('stretch', [1e-7, -1e-7])
def test_the_quaternion_of_a_nearly_orthonormal_matrix_is_still_unit(stretch):
    # a pose that passes is_rigid_transform's 1e-6 tolerance may be off by that much
    rotation = rodrigues(np.array([0.6, 0.0, 0.8]), 1.1) * (1.0 + stretch)
    assert abs(np.linalg.norm(matrix_to_quaternion(rotation)) - 1.0) < 1e-14


@settings(max_examples=200, deadline=None)
@given(unit_vectors, st.sampled_from([0.0, 1e-9, 1e-7]))
def test_the_rotation_vector_a_hair_from_180_degrees_about_any_axis(axis, short):
    rotation = rodrigues(axis, math.pi - short)
    ours = rotation_vector(rotation)
    assert np.linalg.norm(ours) == pytest.approx(math.pi - short, abs=1e-9)
    np.testing.assert_allclose(rodrigues(ours / np.linalg.norm(ours), np.linalg.norm(ours)),
                               rotation, atol=1e-9)

"""Transforms: the rotation vector (matrix log) against SciPy's, rigid-transform checks."""

import math

from dh_robot_sim.kinematics import is_rigid_transform, rot_x, rot_z, rotation_vector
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

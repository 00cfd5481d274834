"""The joint_commands rules, and a fuzz of arbitrary JointState contents through them."""

import math

from dh_robot_sim import load_preset
from dh_robot_sim.commands import CommandRefused, interpret_command
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

PUMA = load_preset('puma560')
NAMES = list(PUMA.joint_names)


def test_named_joints_move_and_the_rest_hold():
    current = np.full(6, 0.1)
    outcome = interpret_command(PUMA, current, ['joint3'], [0.5])
    np.testing.assert_array_equal(outcome.q, [0.1, 0.1, 0.5, 0.1, 0.1, 0.1])
    assert outcome.unknown_names == [] and outcome.clamped == []


def test_clamping_reports_joint_and_excess():
    outcome = interpret_command(PUMA, PUMA.home, ['joint5'], [-2.0])
    assert outcome.q[4] == pytest.approx(-math.radians(100))
    assert outcome.clamped == [(4, pytest.approx(-2.0 + math.radians(100)))]
    report = outcome.clamp_report(PUMA)
    assert report.startswith('joint5 by 0.254') and 'below the lower limit' in report


def test_positions_alone_must_match_dof():
    with pytest.raises(CommandRefused, match='expected 6'):
        interpret_command(PUMA, PUMA.home, [], [0.0] * 5)


names = st.lists(st.one_of(st.sampled_from(NAMES), st.text(max_size=8)), max_size=10)
values = st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), max_size=10)


@settings(max_examples=400, deadline=None)
@given(names, values)
def test_any_message_is_applied_inside_the_limits_or_refused_with_a_reason(names, values):
    current = PUMA.random(np.random.default_rng(0))
    try:
        outcome = interpret_command(PUMA, current, names, values)
    except CommandRefused as refusal:
        assert str(refusal)
        return
    assert np.all(np.isfinite(outcome.q))
    assert np.all(outcome.q >= PUMA.lower) and np.all(outcome.q <= PUMA.upper)
    assert np.all(np.isfinite(PUMA.fk(outcome.q)))
    if names:
        held = [i for i, n in enumerate(NAMES) if n not in names]
        np.testing.assert_array_equal(outcome.q[held], current[held])
        assert set(outcome.unknown_names) == {n for n in names if n not in NAMES}

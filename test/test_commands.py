"""The joint_commands rules, and a fuzz of arbitrary JointState contents through them."""

import math
import re
import subprocess
import sys

from dh_robot_sim import load_preset
from dh_robot_sim.commands import CommandRefused, interpret_command, interpret_target
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest


def puma():
    """Return the Puma 560, built inside the test, where mutation testing sees it built."""
    return load_preset('puma560')


NAMES = [f'joint{i}' for i in range(1, 7)]


def test_named_joints_move_and_the_rest_hold():
    current = np.full(6, 0.1)
    outcome = interpret_command(puma(), current, ['joint3'], [0.5])
    np.testing.assert_array_equal(outcome.q, [0.1, 0.1, 0.5, 0.1, 0.1, 0.1])
    assert outcome.unknown_names == [] and outcome.clamped == []


def test_a_configuration_given_in_whole_numbers_still_takes_fractions():
    puma = load_preset('puma560')
    outcome = interpret_command(puma, [0, 0, 0, 0, 0, 0], ['joint2'], [0.25])
    np.testing.assert_array_equal(outcome.q, [0.0, 0.25, 0.0, 0.0, 0.0, 0.0])


def test_clamping_reports_joint_and_excess():
    outcome = interpret_command(puma(), puma().home, ['joint5'], [-2.0])
    assert outcome.q[4] == pytest.approx(-math.radians(100))
    assert outcome.clamped == [(4, pytest.approx(-2.0 + math.radians(100)))]
    report = outcome.clamp_report(puma())
    assert report.startswith('joint5 by 0.254') and 'below the lower limit' in report


def test_positions_alone_must_match_dof():
    with pytest.raises(CommandRefused, match='expected 6'):
        interpret_command(puma(), puma().home, [], [0.0] * 5)


def expected_after(current, names, values):
    """Return what a good command must give, worked out here by hand: put in, then clip."""
    q = dict(zip(NAMES, current))
    if names:
        for name, value in zip(names, values):
            if name in q:
                q[name] = value
    else:
        q = dict(zip(NAMES, values))
    lower = dict(zip(NAMES, puma().lower))
    upper = dict(zip(NAMES, puma().upper))
    return np.array([min(max(q[n], lower[n]), upper[n]) for n in NAMES])


reasonable = st.floats(-10.0, 10.0)


@st.composite
def good_commands(draw):
    """
    Draw a command that must be applied, as (names, values).

    Known names once each (maybe with unknown ones), or exactly six values without names;
    finite values, some past the limits.
    """
    if draw(st.booleans()):
        return [], draw(st.lists(reasonable, min_size=6, max_size=6))
    known = draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=6, unique=True))
    unknown = draw(st.lists(st.text(min_size=1, max_size=6).filter(lambda n: n not in NAMES),
                            max_size=2, unique=True))
    names = draw(st.permutations(known + unknown))
    return list(names), draw(st.lists(reasonable, min_size=len(names), max_size=len(names)))


@settings(max_examples=400, deadline=None)
@given(good_commands(), st.integers(0, 2 ** 32 - 1))
def test_a_good_command_gives_the_expected_configuration(command, seed):
    names, values = command
    current = puma().random(np.random.default_rng(seed))
    outcome = interpret_command(puma(), current, names, values)
    np.testing.assert_array_equal(outcome.q, expected_after(current, names, values))
    assert sorted(outcome.unknown_names) == sorted(n for n in names if n not in NAMES)
    moved = [NAMES.index(n) for n in names if n in NAMES] if names else range(6)
    given_values = dict(zip(names, values)) if names else dict(zip(NAMES, values))
    excess = {i: given_values[NAMES[i]] - outcome.q[i] for i in moved
              if given_values[NAMES[i]] != outcome.q[i]}
    assert dict(outcome.clamped) == pytest.approx(excess)


@st.composite
def bad_commands(draw):
    """Draw a command that must be refused whole, and words its reason must hold."""
    kind = draw(st.sampled_from(['empty', 'nan', 'counts', 'twice', 'unnamed', 'unknown']))
    if kind == 'empty':
        return [], [], 'empty command'
    if kind == 'nan':
        names = draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=6, unique=True))
        values = draw(st.lists(reasonable, min_size=len(names), max_size=len(names)))
        values[draw(st.integers(0, len(names) - 1))] = draw(
            st.sampled_from([math.nan, math.inf, -math.inf]))
        return names, values, 'commands must be finite'
    if kind == 'counts':
        names = draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=6, unique=True))
        count = draw(st.integers(0, 8).filter(lambda n: n != len(names)))
        return names, [0.1] * count, f'{len(names)} names but {count} positions'
    if kind == 'twice':
        name = draw(st.sampled_from(NAMES))
        return [name, name], [0.1, 0.2], f'joint named more than once: {name}'
    if kind == 'unnamed':
        count = draw(st.integers(1, 12).filter(lambda n: n != 6))
        return [], [0.0] * count, f'{count} positions without names, expected 6'
    names = draw(st.lists(st.text(min_size=1, max_size=6).filter(lambda n: n not in NAMES),
                          min_size=1, max_size=3, unique=True))
    return names, [0.0] * len(names), 'no known joint among'


@settings(max_examples=300, deadline=None)
@given(bad_commands())
def test_a_bad_command_is_refused_whole_with_its_reason(command):
    names, values, words = command
    with pytest.raises(CommandRefused) as refusal:
        interpret_command(puma(), puma().home, names, values)
    assert words in str(refusal.value)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.one_of(st.sampled_from(NAMES), st.text(max_size=8)), max_size=10),
       st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), max_size=10))
def test_any_message_is_applied_inside_the_limits_or_refused(names, values):
    try:
        outcome = interpret_command(puma(), puma().home, names, values)
    except CommandRefused as refusal:
        assert str(refusal)
        return
    assert np.all(outcome.q >= puma().lower) and np.all(outcome.q <= puma().upper)


def test_a_target_pose_becomes_the_4x4_it_names():
    half = math.sqrt(0.5)
    target = interpret_target('', 'world', (0.1, -0.2, 0.3), (0.0, 0.0, 2 * half, 2 * half))
    np.testing.assert_allclose(target, [[0, -1, 0, 0.1], [1, 0, 0, -0.2], [0, 0, 1, 0.3],
                                        [0, 0, 0, 1]], atol=1e-15)  # 90 deg about z
    assert interpret_target('world', 'world', (0, 0, 0), (0, 0, 0, 1))[3, 3] == 1.0
    # the limit itself is not beyond it, in any coordinate
    for axis in range(3):
        position = [0.0, 0.0, 0.0]
        position[axis] = -1e9
        assert interpret_target('', 'world', position, (0, 0, 0, 1))[axis, 3] == -1e9


@pytest.mark.parametrize('frame, position, quaternion, words', [
    ('map', (0, 0, 0), (0, 0, 0, 1), "frame 'map' is not frame_id 'world'"),
    ('', (math.nan, 0, 0), (0, 0, 0, 1), 'NaN or infinite position'),
    ('', (0, math.inf, 0), (0, 0, 0, 1), 'NaN or infinite position'),
    ('', (0, 0, 0), (0, 0, 0, 0), 'zero or non-finite quaternion'),
    ('', (0, 0, 0), (0, 0, 1e-7, 0), 'zero or non-finite quaternion'),
    ('', (0, 0, 0), (1e300, 1e300, 0, 0), 'zero or non-finite quaternion'),
    ('', (0, -1.0000001e9, 0), (0, 0, 0, 1), 'a position beyond 1e+09 m'),
    ('', (1e300, 0, 0), (0, 0, 0, 1), 'a position beyond 1e+09 m'),
])
def test_bad_target_poses_are_refused_with_the_reason(frame, position, quaternion, words):
    with pytest.raises(CommandRefused, match=re.escape(words)):
        interpret_target(frame, 'world', position, quaternion)


def test_the_clamp_report_names_joint_amount_unit_and_side():
    stanford = load_preset('stanford')
    outcome = interpret_command(stanford, stanford.home, ['joint1', 'joint3'], [4.0, 0.1])
    upper = stanford.upper[0]
    assert outcome.clamp_report(stanford) == (
        f'joint1 by {4.0 - upper:.6g} rad above the upper limit, '
        f'joint3 by {stanford.lower[2] - 0.1:.6g} m below the lower limit')


def test_a_small_excess_is_reported_on_its_side():
    puma = load_preset('puma560')
    above = interpret_command(puma, puma.home, ['joint1'], [float(puma.upper[0]) + 0.5])
    below = interpret_command(puma, puma.home, ['joint1'], [float(puma.lower[0]) - 0.5])
    assert above.clamp_report(puma) == 'joint1 by 0.5 rad above the upper limit'
    assert below.clamp_report(puma) == 'joint1 by 0.5 rad below the lower limit'


@pytest.mark.parametrize('names, positions, reason', [
    (['joint1', 'joint2', 'joint1'], [0.0, 0.0, 0.0], 'joint named more than once: joint1'),
    (['joint1', 'joint2'], [0.1, math.nan], "'joint2' is nan: commands must be finite"),
    ([], [0.1, math.inf], 'position 1 is inf: commands must be finite'),
    (['joint1'], [0.1, math.nan], 'position 1 is nan: commands must be finite'),
])
def test_a_refusal_names_exactly_the_joint_at_fault(names, positions, reason):
    puma = load_preset('puma560')
    with pytest.raises(CommandRefused) as refusal:
        interpret_command(puma, puma.home, names, positions)
    assert str(refusal.value) == reason


def test_repeated_names_are_found_in_linear_time():
    # 100 000 names with one repeat: the old check (names.count per name) took minutes
    script = ('from dh_robot_sim import load_preset\n'
              'from dh_robot_sim.commands import CommandRefused, interpret_command\n'
              'from dh_robot_sim.motion import Trajectory, TrajectoryRefused\n'
              'robot = load_preset("puma560")\n'
              'names = ["joint1"] + [f"n{k}" for k in range(100000)] + ["joint1"]\n'
              'try:\n    interpret_command(robot, robot.home, names, [0.0] * len(names))\n'
              'except CommandRefused as refusal:\n    print(str(refusal)[:60])\n'
              'try:\n    Trajectory(robot, ["joint1", "joint2", "joint1"], [1.0], [[0.0] * 3],'
              ' [[]])\nexcept TrajectoryRefused as refusal:\n    print(refusal)\n')
    result = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                            timeout=30)
    assert result.stdout.splitlines() == ['joint named more than once: joint1',
                                          'joint(s) named twice: joint1'], result.stderr

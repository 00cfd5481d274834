"""The collision guard without ROS: what warn and stop mean for a robot's moves."""

import math

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.collision import CollisionChecker, Contact, Obstacle, SPHERE
from dh_robot_sim.collision_guard import CollisionGuard, describe_contact, MAX_DRAWS
from dh_robot_sim.concurrency import EXPENSIVE_CHECK, EXPENSIVE_CHECK_PERIOD
from dh_robot_sim.robot import MAX_JOINTS
import numpy as np
import pytest

SPHERE_AT = (0.4, 0.0, 0.2)  # above the Puma's upper arm at home
RAISED = np.array([0.0, 0.42, 0.0, 0.0, 0.0, 0.0])  # the upper arm in that sphere


def sphere(diameter=0.1, at=SPHERE_AT, label='cell/4'):
    pose = np.eye(4)
    pose[:3, 3] = at
    return Obstacle(label, SPHERE, pose, (diameter,) * 3)


class Clock:
    """A monotonic clock the test moves by hand (s)."""

    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def guard(mode='warn', obstacles=(sphere(),), robot=None, clock=None):
    """Return a CollisionGuard of ``robot`` (the Puma) at home with ``obstacles``."""
    robot = robot or load_preset('puma560')
    made = CollisionGuard(mode, clock=clock or Clock())
    for obstacle in obstacles:
        made.obstacles.add(tuple(obstacle.label.split('/')), obstacle)
    made.install(BodyModel(robot), robot.home.copy())
    return made


def expected(robot, q, obstacles=(sphere(),), floor=False):
    return CollisionChecker(BodyModel(robot), floor=floor, obstacles=obstacles).clearance(
        robot.frames(q))


def test_a_contact_is_said_in_mm_deep_or_apart():
    assert describe_contact(Contact('link3', 'obstacle cell/4', -0.0384, (2,))) == (
        'link3 and obstacle cell/4, 38.4 mm deep')
    assert describe_contact(Contact('link2', 'the floor', 0.0125, (1,))) == (
        'link2 and the floor, 12.5 mm apart')


def test_observing_keeps_the_distances_the_smallest_and_the_colliding_bodies():
    made = guard()
    robot = made.robot
    clear = expected(robot, robot.home)
    assert made.distance == pytest.approx(clear.distance, abs=1e-15)
    assert made.colliding == frozenset() and made.active
    changed, words = made.observe(RAISED)
    inside = expected(robot, RAISED)
    assert changed and made.colliding == inside.colliding
    assert made.distance == pytest.approx(inside.distance, abs=1e-15) and inside.distance < 0
    assert words().startswith(describe_contact(inside.collisions[0]))
    count = len(inside.collisions)
    assert words().endswith(f' (and {count - 1} more pair(s))' if count > 1 else 'deep')
    again, _ = made.observe(RAISED.copy())
    assert not again  # the same bodies drawn red
    changed, words = made.observe(robot.home.copy())
    assert changed and words is None and made.colliding == frozenset()


def test_off_checks_nothing_and_forgets_the_distances():
    made = guard(mode='off')
    assert not made.active and made.distance == math.inf and made.distances is None
    assert made.observe(RAISED) == (False, None)
    assert made.guard(made.robot.home, RAISED) is None
    assert made.acceptor() is None and made.draws() == 1
    made.configure('warn', False)
    changed, words = made.recheck()
    assert changed and words is not None and made.distance < 0.0


def test_an_expensive_check_is_put_off_within_its_period_and_made_when_due():
    clock = Clock()
    n = MAX_JOINTS  # 4,851 self pairs: about 2.5 times an expensive check
    arm = Robot(['revolute'] * n, [0.0] * n, [0.01] * n, [0.02] * n, [0.5] * n,
                [-3.0] * n, [3.0] * n)
    made = guard(obstacles=(), robot=arm, clock=clock)
    assert made.current_checker().cost >= EXPENSIVE_CHECK
    first = made.distance
    moved = arm.home + 0.2
    assert made.observe(moved) == (False, None)  # checked a moment ago: put off
    assert made.distance == first
    assert made.check_due() == (False, None)  # its period is not over
    clock.now += EXPENSIVE_CHECK_PERIOD
    made.check_due()
    assert made.distance == pytest.approx(
        CollisionChecker(BodyModel(arm)).clearance(arm.frames(moved)).distance, abs=1e-15)
    assert made.check_due() == (False, None)  # nothing left to check


def test_a_cheap_check_is_never_put_off():
    clock = Clock()
    made = guard(clock=clock)
    assert made.current_checker().cost < EXPENSIVE_CHECK
    made.observe(RAISED)
    assert made.distance < 0.0  # at once, with no time passed


def test_under_a_stop_the_guard_sweeps_a_move_and_only_then():
    made = guard(mode='stop')
    swept = made.guard(made.robot.home, RAISED)
    assert swept.blocked is not None and swept.blocked.second == 'obstacle cell/4'
    assert expected(made.robot, swept.q).distance >= 0.0
    made.configure('warn', False)
    assert made.guard(made.robot.home, RAISED) is None
    # nothing to check against: a robot of one joint has no pair, and no cell is given
    lone = guard(mode='stop', obstacles=(), robot=Robot(['revolute'], [0.0], [0.0], [0.3],
                                                        [0.0], [-1.0], [1.0]))
    assert not lone.current_checker().checks_anything
    assert lone.guard(lone.robot.home, lone.robot.home + 0.5) is None


def test_a_robot_to_be_installed_is_refused_only_into_a_collision_under_a_stop():
    robot = load_preset('puma560')
    on_home = sphere(at=(0.4, 0.0, 0.05), label='cell/5')
    made = guard(mode='stop', obstacles=(on_home,))
    contact = made.collision_at(BodyModel(robot), robot.home)
    deepest = expected(robot, robot.home, (on_home,)).collisions[0]
    assert (contact.first, contact.second) == (deepest.first, deepest.second)
    assert contact.distance == pytest.approx(deepest.distance, abs=1e-15)
    assert made.collision_at(BodyModel(robot), RAISED + [0.0, 0.6, 0, 0, 0, 0]) is None
    made.configure('warn', False)
    assert made.collision_at(BodyModel(robot), robot.home) is None


def test_the_floor_and_the_cell_rebuild_the_checker_once_each_change():
    made = guard()
    checker = made.current_checker()
    assert made.current_checker() is checker
    made.obstacles.add(('cell', 9), sphere(at=(2.0, 0.0, 0.0), label='cell/9'))
    rebuilt = made.current_checker()
    assert rebuilt is not checker and len(rebuilt.obstacles) == 2
    made.configure('warn', True)
    assert made.current_checker().floor and made.current_checker() is made.checker


def test_random_draws_are_clear_of_the_cell_and_inside_the_limits():
    made = guard(obstacles=(sphere(diameter=0.6),))
    robot = made.robot
    assert 1 <= made.draws() <= MAX_DRAWS
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = made.free_configuration(rng)
        assert np.all((robot.lower <= q) & (q <= robot.upper))
        assert expected(robot, q, (sphere(diameter=0.6),)).distance >= 0.0
    accept = made.acceptor()
    assert accept(q) and not accept(RAISED)
    engulfed = guard(obstacles=(sphere(diameter=5.0, at=(0.0, 0.0, 0.0)),))
    assert engulfed.free_configuration(rng) is None

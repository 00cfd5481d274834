"""The collision guard without ROS: what warn and stop mean for a robot's moves."""

import math

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.collision import BOX, CHECK_BUDGET, CollisionChecker, Contact, Obstacle, SPHERE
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

    def __init__(self, now=100.0):
        self.now = now

    def __call__(self):
        return self.now


def guard(mode='warn', obstacles=(sphere(),), robot=None, clock=None, floor=False, radius=None):
    """Return a CollisionGuard of ``robot`` (the Puma) at home with ``obstacles``."""
    robot = robot or load_preset('puma560')
    made = CollisionGuard(mode, floor=floor, clock=clock or Clock())
    for obstacle in obstacles:
        made.obstacles.add(tuple(obstacle.label.split('/')), obstacle)
    made.install(BodyModel(robot, radius=radius), robot.home.copy())
    return made


def lying(height, lower=-1.0, upper=1.0):
    """Return a robot of one joint whose link lies level, ``height`` m above the floor."""
    base = np.eye(4)
    base[2, 3] = height
    return Robot(['revolute'], [(lower + upper) / 2], [0.0], [0.5], [0.0], [lower], [upper],
                 base=base)


def long_arm():
    """Return an arm of MAX_JOINTS joints: 4,851 self pairs, some overlapping in any pose."""
    n = MAX_JOINTS
    return Robot(['revolute'] * n, [0.0] * n, [0.01] * n, [0.02] * n, [0.5] * n, [-3.0] * n,
                 [3.0] * n)


def expected(robot, q, obstacles=(sphere(),), floor=False):
    return CollisionChecker(BodyModel(robot), floor=floor, obstacles=obstacles).clearance(
        robot.frames(q))


def test_a_contact_is_said_in_mm_deep_or_apart():
    assert describe_contact(Contact('link3', 'obstacle cell/4', -0.0384, (2,))) == (
        'link3 and obstacle cell/4, 38.4 mm deep')
    assert describe_contact(Contact('link2', 'the floor', 0.0125, (1,))) == (
        'link2 and the floor, 12.5 mm apart')
    assert describe_contact(Contact('link2', 'link4', -0.25, (1, 3))) == (
        'link2 and link4, 250.0 mm deep')
    assert describe_contact(Contact('link2', 'link4', 0.4, (1, 3))) == (
        'link2 and link4, 400.0 mm apart')
    # touching is no collision: overlaps() and the guard take only a distance below 0
    assert describe_contact(Contact('link1', 'the floor', 0.0, (0,))) == (
        'link1 and the floor, 0.0 mm apart')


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


def test_the_words_of_a_collision_name_the_deepest_pair_and_count_the_others():
    sunk = guard(obstacles=(), robot=lying(0.1), floor=True, radius=0.25)
    changed, words = sunk.recheck()
    assert sunk.colliding == frozenset({0}) and sunk.distance == pytest.approx(-0.15)
    assert words() == 'link1 and the floor, 150.0 mm deep'  # the only pair
    made = guard()
    _, words = made.observe(RAISED)
    inside = expected(made.robot, RAISED)
    assert len(inside.collisions) == 2
    assert words() == describe_contact(inside.collisions[0]) + ' (and 1 more pair(s))'


def test_a_guard_is_off_unless_told_and_checks_nothing_before_its_robot_is_installed():
    made = CollisionGuard()
    assert made.mode == 'off' and made.floor is False
    assert CollisionGuard(floor=1).floor is True
    made.configure('stop', 1)
    assert made.floor is True and made.mode == 'stop'
    assert not made.active and made.robot is None
    assert made.guard(np.zeros(6), RAISED) is None and made.draws() == 1
    assert made.recheck() == (False, None) and made.check_due() == (False, None)
    robot = load_preset('puma560')
    # installed at a clear home: nothing collides, so nothing changed
    assert CollisionGuard().install(BodyModel(robot), robot.home.copy()) == (False, None)
    assert CollisionGuard('warn').install(BodyModel(robot), robot.home.copy()) == (False, None)
    default = CollisionGuard()
    default.install(BodyModel(robot), robot.home.copy())
    assert not default.active and default.observe(RAISED) == (False, None)


def test_off_checks_nothing_and_forgets_the_distances():
    made = guard(mode='off')
    assert not made.active and made.distance == math.inf and made.distances is None
    assert made.observe(RAISED) == (False, None)
    assert made.guard(made.robot.home, RAISED) is None
    assert made.acceptor() is None and made.draws() == 1
    made.configure('warn', False)
    assert made.check_due() == (False, None)  # nothing was put off while off
    changed, words = made.recheck()
    assert changed and words is not None and made.distance < 0.0


def test_an_expensive_check_is_put_off_within_its_period_and_made_when_due():
    clock = Clock(now=0.0)
    arm = long_arm()
    made = guard(obstacles=(), robot=arm, clock=clock)
    checker = CollisionChecker(BodyModel(arm))
    assert made.current_checker().cost >= EXPENSIVE_CHECK
    at_home = made.distances.copy()
    moved = arm.home + 0.2
    at_moved = checker.distances(arm.frames(moved))
    assert np.abs(at_moved - at_home).max() > 0.1  # the move changes the distances
    assert made.observe(moved) == (False, None)  # checked a moment ago: put off
    np.testing.assert_array_equal(made.distances, at_home)
    clock.now = EXPENSIVE_CHECK_PERIOD / 2
    assert made.check_due() == (False, None)  # its period is not over
    np.testing.assert_array_equal(made.distances, at_home)
    clock.now = EXPENSIVE_CHECK_PERIOD  # exactly one period after the last check: due
    changed, words = made.check_due()
    np.testing.assert_allclose(made.distances, at_moved, rtol=0.0, atol=1e-15)
    assert words is not None  # some of the arm's own links overlap in every pose
    clock.now += EXPENSIVE_CHECK_PERIOD
    assert made.check_due() == (False, None)  # nothing left to check
    again = arm.home - 0.2
    clock.now += EXPENSIVE_CHECK_PERIOD  # a period after the last check: made at once
    assert made.observe(again)[1] is not None
    np.testing.assert_allclose(made.distances, checker.distances(arm.frames(again)),
                               rtol=0.0, atol=1e-15)
    assert made.observe(moved) == (False, None)  # put off again
    clock.now += EXPENSIVE_CHECK_PERIOD / 2
    assert made.check_due() == (False, None)  # half a period since the last check
    assert made.recheck()[1] is not None  # a recheck is made at once, whenever
    np.testing.assert_allclose(made.distances, at_moved, rtol=0.0, atol=1e-15)


def test_a_check_costing_exactly_an_expensive_one_is_put_off_too():
    clock = Clock(now=1.0)
    pair = Robot(['revolute'] * 2, [0.0] * 2, [0.0] * 2, [0.3] * 2, [0.0] * 2, [-1.0] * 2,
                 [1.0] * 2)
    far = [sphere(at=(5.0, 0.0, 5.0 + k), label=f'cell/{k}') for k in range(4)]
    for k in range(4, 87):  # 2 bodies x (4 spheres + 83 boxes of 12 units): 2,000 units
        pose = np.eye(4)
        pose[:3, 3] = (5.0, 0.0, 5.0 + k)
        far.append(Obstacle(f'cell/{k}', BOX, pose, (0.1, 0.1, 0.1)))
    made = guard(obstacles=far, robot=pair, clock=clock)
    assert made.current_checker().cost == EXPENSIVE_CHECK
    first = made.distances.copy()
    turned = pair.home + 0.5
    assert not np.array_equal(made.checker.distances(pair.frames(turned)), first)
    assert made.observe(turned) == (False, None)  # put off: checked a moment ago
    np.testing.assert_array_equal(made.distances, first)
    # one box fewer: cheap now, but what was put off is still made once its period is over
    made.obstacles.delete(('cell', '86'))
    assert made.current_checker().cost < EXPENSIVE_CHECK
    assert made.check_due() == (False, None)
    np.testing.assert_array_equal(made.distances, first)
    clock.now += 2 * EXPENSIVE_CHECK_PERIOD
    made.check_due()
    np.testing.assert_array_equal(made.distances, made.checker.distances(pair.frames(turned)))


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


def test_a_robot_to_be_installed_below_the_floor_is_refused_when_the_floor_is_on():
    robot = lying(0.1)
    model = BodyModel(robot, radius=0.25)
    made = guard(mode='stop', obstacles=(), robot=lying(1.0), floor=True)
    contact = made.collision_at(model, robot.home)
    assert (contact.first, contact.second) == ('link1', 'the floor')
    assert contact.distance == pytest.approx(-0.15)
    made.configure('stop', False)
    assert made.collision_at(model, robot.home) is None


def test_a_costly_cell_draws_one_configuration_at_least():
    boxes = []
    for k in range(14):  # 100 bodies x 12 units each: with the self pairs, above the budget
        pose = np.eye(4)
        pose[:3, 3] = (50.0, 0.0, float(k))
        boxes.append(Obstacle(f'cell/{k}', BOX, pose, (0.1, 0.1, 0.1)))
    made = guard(obstacles=boxes, robot=long_arm())
    assert made.current_checker().cost > CHECK_BUDGET
    assert made.draws() == 1


def test_a_random_draw_is_the_first_free_one_inside_the_limits():
    # the link lies on the floor, touching it in any pose: touching is collision-free
    made = guard(obstacles=(), robot=lying(0.25, lower=1.5, upper=2.5), floor=True,
                 radius=0.25)
    assert made.distance == 0.0 and made.colliding == frozenset()
    first = np.random.default_rng(5).uniform(1.5, 2.5, size=(made.draws(), 1))[0]
    q = made.free_configuration(np.random.default_rng(5))
    np.testing.assert_array_equal(q, first)
    assert 1.5 <= q[0] <= 2.5 and made.acceptor()(q)
    # off, any configuration is drawn: even one in a collision, as the robot would draw it
    rng, again = np.random.default_rng(7), np.random.default_rng(7)
    engulfed = guard(mode='off', obstacles=(sphere(diameter=5.0, at=(0.0, 0.0, 0.0)),))
    drawn = engulfed.free_configuration(rng)
    np.testing.assert_array_equal(drawn, engulfed.robot.random(again))
    assert expected(engulfed.robot, drawn, (sphere(diameter=5.0, at=(0.0, 0.0, 0.0)),)
                    ).distance < 0.0


def test_a_cell_prepared_apart_is_taken_whole_with_its_checker():
    made = guard(obstacles=())
    cell = made.obstacles.copy()
    cell.add(('cell', '4'), sphere())
    assert len(made.obstacles) == 0  # the copy is changed apart from the guard's cell
    prepared = made.prepare_cell(cell)
    made.take_cell(prepared)
    assert made.obstacles is cell and made.current_checker() is prepared.checker
    assert made.observe(RAISED)[0] and made.distance == pytest.approx(
        expected(load_preset('puma560'), RAISED).distance, abs=1e-12)


def test_a_cell_prepared_with_the_floor_checks_it_and_one_without_a_robot_has_no_checker():
    # the link 5 cm above the floor: 5 cm less its radius from it, with the floor solid
    made = guard(obstacles=(), robot=lying(0.05), floor=True)
    prepared = made.prepare_cell(made.obstacles.copy())
    made.take_cell(prepared)
    assert made.current_checker() is prepared.checker and prepared.checker.floor
    q = made.robot.home.copy()
    made.observe(q)
    assert made.distance == pytest.approx(
        expected(made.robot, q, obstacles=(), floor=True).distance, abs=1e-12)
    assert made.distance < 0.05  # without the floor, nothing would be near it: inf
    assert CollisionGuard('warn').prepare_cell(made.obstacles.copy()).checker is None


def test_a_cell_prepared_for_another_robot_or_floor_has_its_checker_built_again():
    made = guard(obstacles=())
    cell = made.obstacles.copy()
    cell.add(('cell', '4'), sphere())
    stale = made.prepare_cell(cell)
    ur5 = load_preset('ur5')
    made.install(BodyModel(ur5), ur5.home.copy())
    made.take_cell(stale)
    checker = made.current_checker()
    assert checker is not stale.checker and checker.model.robot is ur5
    assert [o.label for o in checker.obstacles] == ['cell/4']
    floor = made.prepare_cell(cell)
    made.configure('warn', True)
    made.take_cell(floor)
    assert made.current_checker() is not floor.checker

"""
The simulator's collision checks: the cell's obstacles, the floor, warn or stop.

What the node's collision_check (off, warn, stop) and collision_floor mean for a robot's
moves, with no ROS in it: the checks themselves are dh_robot_sim.collision's. Under stop a
move is followed to its last configuration that takes no pair deeper into a collision
(``guard``); a check of a configuration (``observe``) keeps its distances, for
collision_distance, and the colliding bodies, drawn red. Never imports rclpy.
"""

import math
import time
from typing import Any, NamedTuple

import numpy as np

from .collision import CHECK_BUDGET, CollisionChecker, ObstacleSet, sweep
from .concurrency import EXPENSIVE_CHECK, EXPENSIVE_CHECK_PERIOD

MAX_DRAWS = 256  # of a random configuration, looking for a collision-free one
MODES = ('off', 'warn', 'stop')


def describe_contact(contact):
    """Return a Contact as words: the pair and its depth or gap (mm)."""
    if contact.distance < 0.0:
        return f'{contact.first} and {contact.second}, {1e3 * -contact.distance:.1f} mm deep'
    return f'{contact.first} and {contact.second}, {1e3 * contact.distance:.1f} mm apart'


class PreparedCell(NamedTuple):
    """
    A cell ready to be taken whole: its obstacles, and their checker if one was built.

    ``model`` and ``floor``: the robot's BodyModel and the floor setting it was built for.
    """

    obstacles: ObstacleSet
    model: Any
    floor: bool
    checker: Any


class CollisionGuard:
    """
    The collision checks of one simulated robot: ``mode`` off, warn or stop, and the floor.

    ``obstacles`` is the cell (an ObstacleSet); ``clock()`` gives monotonic seconds, for the
    rate of the checks that cost more than EXPENSIVE_CHECK.
    """

    def __init__(self, mode='off', floor=False, clock=time.monotonic):
        self.obstacles = ObstacleSet()
        self.mode = mode
        self.floor = bool(floor)
        self._clock = clock
        self.robot = None
        self.checker = None
        self._model = None
        self._built_for = None
        self.colliding = frozenset()  # the robot's bodies in an overlapping pair at q
        self.distances = None  # of each checked pair at the last q checked (m)
        self.distance = math.inf  # the smallest of them (m)
        self._q = self._latest = None  # the configuration checked last, and the robot's
        self._checked_at = -math.inf

    def configure(self, mode, floor):
        """Take collision_check (off, warn or stop) and collision_floor as they are now."""
        self.mode, self.floor = mode, bool(floor)

    def install(self, model, q):
        """Check the robot of ``model`` (a BodyModel) at ``q`` from now on; see observe()."""
        self.robot = model.robot
        self._model = model
        self._built_for = None
        self._checked_at = -math.inf
        return self.observe(q)

    def current_checker(self):
        """Return the checker for the present floor setting and obstacles."""
        key = (self.floor, self.obstacles.version)
        if key != self._built_for:
            self.checker = CollisionChecker(self._model, floor=key[0],
                                            obstacles=self.obstacles.values())
            self._built_for = key
        return self.checker

    def prepare_cell(self, obstacles):
        """
        Return the PreparedCell of ``obstacles`` (an ObstacleSet) for the robot as it is.

        The checker of the robot, the floor and those obstacles is built here, so that a
        caller may build it away from the command path; take_cell then swaps it in.
        """
        model, floor = self._model, self.floor
        checker = None if model is None else CollisionChecker(model, floor=floor,
                                                              obstacles=obstacles.values())
        return PreparedCell(obstacles, model, floor, checker)

    def take_cell(self, cell):
        """
        Take a PreparedCell as the cell; its checker too, unless the robot or floor changed.

        A cell prepared for another robot or floor has its checker built again when needed.
        """
        self.obstacles = cell.obstacles
        if cell.checker is not None and cell.model is self._model and cell.floor == self.floor:
            self.checker = cell.checker
            self._built_for = (self.floor, cell.obstacles.version)

    @property
    def active(self):
        """Return whether anything is checked: a robot, a mode other than off."""
        return self.mode != 'off' and self.robot is not None

    def guard(self, start, end):
        """
        Return the Sweep of a move start -> end when a protective stop is on, else None.

        None too when nothing is checked (no pair) or the move is none.
        """
        if self.mode != 'stop' or self.robot is None:
            return None
        checker = self.current_checker()
        if not checker.checks_anything:
            return None
        before = self.distances if self._q is start else None
        return sweep(self.robot, checker, start, end, before)

    def collision_at(self, model, q):
        """
        Return the deepest Contact of ``model`` (a BodyModel) at ``q``, under a stop; or None.

        None too when no pair of it overlaps, or collisions are not stopped: what a robot
        about to be installed at ``q`` would be let into.
        """
        if self.mode != 'stop':
            return None
        checker = CollisionChecker(model, floor=self.floor, obstacles=self.obstacles.values())
        distances = checker.distances(model.robot.frames(q))
        overlapping, _ = checker.overlaps(distances)
        return checker.contact(distances, int(overlapping[0])) if len(overlapping) else None

    def observe(self, q, distances=None):
        """
        Take the robot's new configuration ``q``; check it unless ``distances`` are known.

        Return (whether the colliding bodies changed, the words of the deepest collision
        as a function, or None when nothing overlaps). A check costing EXPENSIVE_CHECK or
        more is put off while one was made less than EXPENSIVE_CHECK_PERIOD ago
        (check_due() makes it later).
        """
        self._latest = q
        before = self.colliding
        if not self.active:
            self._q = q
            self.distances, self.distance, self.colliding = None, math.inf, frozenset()
            return before != self.colliding, None
        checker = self.current_checker()
        if distances is None:
            if (checker.cost >= EXPENSIVE_CHECK
                    and self._clock() - self._checked_at < EXPENSIVE_CHECK_PERIOD):
                return False, None
            distances = checker.distances(self.robot.frames(q))
        self._q, self._checked_at = q, self._clock()
        self.distances = distances
        overlapping, self.colliding = checker.overlaps(distances)
        self.distance = float(distances.min()) if len(distances) else math.inf
        if not len(overlapping):
            return before != self.colliding, None
        deepest, count = int(overlapping[0]), len(overlapping)

        def words():  # named only for a warning that goes out: every state comes here
            more = f' (and {count - 1} more pair(s))' if count > 1 else ''
            return describe_contact(checker.contact(distances, deepest)) + more
        return before != self.colliding, words

    def check_due(self):
        """
        Check the latest q if a check of it was put off and its period is over.

        Return what observe() returns, or (False, None) when nothing was due.
        """
        if (self.active and self._latest is not self._q
                and self._clock() - self._checked_at >= EXPENSIVE_CHECK_PERIOD):
            return self.observe(self._latest)
        return False, None

    def recheck(self):
        """Check the latest q again at once (the floor, the mode or the cell changed)."""
        self._checked_at = -math.inf
        if self._latest is None:
            return False, None
        return self.observe(self._latest)

    def draws(self):
        """Return how many configurations free_configuration() draws at most."""
        if self.robot is None or self.mode == 'off':
            return 1
        return int(np.clip(CHECK_BUDGET // self.current_checker().cost, 1, MAX_DRAWS))

    def free_configuration(self, rng):
        """
        Return a configuration drawn uniformly inside the limits, collision-free unless off.

        None when none of draws() is free.
        """
        robot = self.robot
        if self.mode == 'off' or not self.current_checker().checks_anything:
            return robot.random(rng)
        candidates = rng.uniform(robot.lower, robot.upper, size=(self.draws(), robot.dof))
        free = np.flatnonzero(self.checker.smallest_distances(
            robot.frames_batch(candidates)) >= 0.0)
        return candidates[free[0]] if len(free) else None

    def acceptor(self):
        """Return a test of whether a configuration is collision-free, or None when off."""
        if self.mode == 'off' or not self.current_checker().checks_anything:
            return None
        checker, robot = self.checker, self.robot
        return lambda q: checker.smallest_distances(robot.frames(q)) >= 0.0


__all__ = ['CollisionGuard', 'describe_contact', 'MAX_DRAWS', 'MODES', 'PreparedCell']

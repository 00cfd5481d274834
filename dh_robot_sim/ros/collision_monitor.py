"""
The node's collision checks: obstacles in, collision_distance out, and the protective stop.

Obstacles arrive on ``obstacles`` (visualization_msgs/MarkerArray, reliable and transient
local): CUBE, SPHERE and CYLINDER markers in frame_id are solids keyed by ns and id, and
ADD, DELETE and DELETEALL work as in RViz. ``collision_check`` (off, warn, stop) and
``collision_floor`` are read as they are set. The checks themselves are the core's
(dh_robot_sim.collision).
"""

import math
import time

import numpy as np
from std_msgs.msg import Float64
from visualization_msgs.msg import Marker, MarkerArray

from .compat import quiet_publisher, quiet_subscription
from .conversions import obstacle_from_marker, unpacked
from .qos import DEFAULT_DEPTH, OBSTACLES
from ..collision import CHECK_BUDGET, CollisionChecker, ObstacleSet, sweep
from ..parameters import collision_mode

MAX_OBSTACLE_BYTES = 48 * 1024  # of one obstacles message: about 200 solids
MAX_DRAWS = 256  # of ~/random looking for a collision-free configuration
# A check costing this much (CHECK_BUDGET units; about 0.5 ms, the 4,851 self pairs of a
# 100-joint arm are 2.5 times that) is made at most once a CHECK_PERIOD while the robot
# moves. Its numpy lets the interpreter's lock go a few dozen times, and a helper busy in
# Python (a dense ~/workspace) then kept the command path waiting up to 90 ms.
EXPENSIVE = 2000
CHECK_PERIOD = 0.05  # s


def describe_contact(contact):
    """Return a Contact as words: the pair and its depth or gap (mm)."""
    if contact.distance < 0.0:
        return f'{contact.first} and {contact.second}, {1e3 * -contact.distance:.1f} mm deep'
    return f'{contact.first} and {contact.second}, {1e3 * contact.distance:.1f} mm apart'


class CollisionMonitor:
    """
    The collision checks of ``node``.

    ``settings(name)`` reads a parameter, ``warn(kind, detail)`` logs a throttled warning,
    ``changed()`` is called when what is drawn red changes without a move (an obstacle came
    or went, the floor was switched).
    """

    def __init__(self, node, frame_id, settings, warn, changed):
        self._frame_id = frame_id
        self._settings = settings
        self._warn = warn
        self._changed = changed
        self.obstacles = ObstacleSet()
        self.robot = None
        self.checker = None
        self._model = None
        self._built_for = None
        self.colliding = frozenset()
        self.distances = None  # of each checked pair at the node's q
        self.distance = math.inf
        self._publisher = node.create_publisher(Float64, 'collision_distance', DEFAULT_DEPTH,
                                                **quiet_publisher())
        # raw: a message past MAX_OBSTACLE_BYTES is refused before rclpy unpacks it, which
        # costs about 60 us a marker
        self._subscription = node.create_subscription(
            MarkerArray, 'obstacles', self._on_obstacles, OBSTACLES, raw=True,
            **quiet_subscription())
        self._q = self._latest = None  # the configuration checked last, and the node's
        self._checked_at = -math.inf
        self.configure()

    def configure(self):
        """Take collision_check and collision_floor as they are set now."""
        self.mode = collision_mode(self._settings('collision_check'))
        self._floor = bool(self._settings('collision_floor'))

    def install(self, model, q):
        """Check the robot of ``model`` (a BodyModel) at ``q`` from now on."""
        self.robot = model.robot
        self._model = model
        self._built_for = None
        self.configure()
        self._checked_at = -math.inf
        self.observe(q)

    def _current_checker(self):
        """Return the checker for the present floor setting and obstacles."""
        key = (self._floor, self.obstacles.version)
        if key != self._built_for:
            self.checker = CollisionChecker(self._model, floor=key[0],
                                            obstacles=self.obstacles.values())
            self._built_for = key
        return self.checker

    # ------------------------------------------------------------------ the checks
    def guard(self, start, end):
        """
        Return the Sweep of a move start -> end when a protective stop is on, else None.

        None too when nothing is checked (no pair) or the move is none.
        """
        if self.mode != 'stop' or self.robot is None:
            return None
        checker = self._current_checker()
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
        checker = CollisionChecker(model, floor=self._floor, obstacles=self.obstacles.values())
        distances = checker.distances(model.robot.frames(q))
        overlapping, _ = checker.overlaps(distances)
        return checker.contact(distances, int(overlapping[0])) if len(overlapping) else None

    def observe(self, q, distances=None):
        """
        Take the node's new configuration ``q``; check it unless ``distances`` are known.

        In warn and stop modes a collision is warned of, naming the deepest pair; the
        colliding bodies are kept for the markers. Return True when they changed.
        """
        self._latest = q
        before = self.colliding
        if self.mode == 'off' or self.robot is None:
            self._q = q
            self.distances, self.distance, self.colliding = None, math.inf, frozenset()
            return before != self.colliding
        checker = self._current_checker()
        if distances is None:
            if checker.cost >= EXPENSIVE and time.monotonic() - self._checked_at < CHECK_PERIOD:
                return False  # publish() checks the latest q once the period is over
            distances = checker.distances(self.robot.frames(q))
        self._q, self._checked_at = q, time.monotonic()
        self.distances = distances
        # every JointState comes here: the pairs are named only for a warning that goes out
        overlapping, self.colliding = checker.overlaps(distances)
        self.distance = float(distances.min()) if len(distances) else math.inf
        if len(overlapping):
            deepest, count = int(overlapping[0]), len(overlapping)
            self._warn('collision', lambda: describe_contact(checker.contact(
                distances, deepest)) + (f' (and {count - 1} more pair(s))' if count > 1 else ''))
        return before != self.colliding

    def draws(self):
        """Return how many configurations free_configuration() draws at most."""
        if self.checker is None:
            return 1
        return int(np.clip(CHECK_BUDGET // self._current_checker().cost, 1, MAX_DRAWS))

    def free_configuration(self, rng):
        """
        Return a configuration drawn uniformly inside the limits, collision-free unless off.

        None when none of draws() is free.
        """
        robot = self.robot
        if self.mode == 'off' or not self._current_checker().checks_anything:
            return robot.random(rng)
        candidates = rng.uniform(robot.lower, robot.upper, size=(self.draws(), robot.dof))
        free = np.flatnonzero(self.checker.smallest_distances(
            robot.frames_batch(candidates)) >= 0.0)
        return candidates[free[0]] if len(free) else None

    def acceptor(self):
        """Return a test of whether a configuration is collision-free, or None when off."""
        if self.mode == 'off' or not self._current_checker().checks_anything:
            return None
        checker, robot = self.checker, self.robot
        return lambda q: checker.smallest_distances(robot.frames(q)) >= 0.0

    def publish(self):
        """
        Publish collision_distance, unless checking is off.

        A check put off (see observe) is made first once its period is over; until then the
        figure is that of the last configuration checked.
        """
        if self.mode == 'off' or self.robot is None:
            return
        if self._latest is not self._q and time.monotonic() - self._checked_at >= CHECK_PERIOD:
            self._check_latest()
        self._publisher.publish(Float64(data=self.distance))

    def refresh(self):
        """Check the node's q again (the floor or the mode changed)."""
        self._checked_at = -math.inf
        self._check_latest()

    def _check_latest(self):
        """Check the node's latest q; tell if the bodies drawn red changed."""
        if self._latest is not None and self.observe(self._latest):
            self._changed()

    # ------------------------------------------------------------------ obstacles
    def _on_obstacles(self, serialized):
        """Apply a MarkerArray to the obstacles, marker by marker, as RViz does."""
        if len(serialized) > MAX_OBSTACLE_BYTES:
            size = len(serialized)
            self._warn('obstacles refused', lambda: (
                f'a message of {size:,} bytes, more than the {MAX_OBSTACLE_BYTES:,} '
                f'(about {MAX_OBSTACLE_BYTES // 232} solids) one may have'))
            return
        markers = unpacked(serialized, MarkerArray)
        if markers is None:
            self._warn('obstacles refused', 'not a visualization_msgs/MarkerArray of this ROS '
                       'release in CDR (a Humble Marker lacks texture and mesh_file)')
            return
        markers = markers.markers
        refusals = []
        for marker in markers:
            key = (marker.ns, marker.id)
            if marker.action == Marker.DELETEALL:
                self.obstacles.delete_all()
            elif marker.action == Marker.DELETE:
                self.obstacles.delete(key)
            elif marker.action == Marker.ADD:
                problem = self.obstacles.refusal(key)  # a full set: the marker is not read
                if problem is None:
                    obstacle = obstacle_from_marker(marker, self._frame_id)
                    problem = obstacle if isinstance(obstacle, str) else self.obstacles.add(
                        key, obstacle)
                if problem:
                    refusals.append(problem)
            else:
                refusals.append(f'obstacle {marker.ns[:64]}/{marker.id}: action '
                                f'{marker.action} is not ADD, DELETE or DELETEALL')
        if refusals:
            self._warn('obstacle refused', lambda: refusals[0] + (
                f' (and {len(refusals) - 1} more)' if len(refusals) > 1 else ''))
        self.refresh()


__all__ = ['CollisionMonitor', 'describe_contact']

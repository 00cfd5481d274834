"""
Inverse kinematics: Levenberg-Marquardt on the world Jacobian, inside the joint limits.

Each attempt is damped least squares with an adaptive damping: a step that lowers the
pose error is taken and the damping shrinks (towards Gauss-Newton, so the last steps
converge quadratically to an exact pose); a step that does not is refused and the
damping grows (towards gradient descent). Every step is projected into the limits, a
revolute joint first by a whole turn when that brings it inside. When an attempt stalls,
the next starts from a configuration drawn uniformly inside the limits.

Where the table admits a closed form (ik_closed_form: a spherical wrist, or three parallel
axes) and a first guess is given, the answer is instead the exact solution nearest that
guess, so that a moving target keeps its branch; the search answers otherwise.

The Robot is the model and an IkSolver its data, as Pinocchio splits ``model`` and
``model.createData()``: the solver owns what the search keeps between calls (a StartTable of
configurations whose poses are known), so the Robot stays immutable. Never imports rclpy.
"""

from dataclasses import dataclass
from itertools import islice
import math
import time
from typing import NamedTuple
import weakref

import numpy as np

from .ik_closed_form import closed_form, solutions_for, target_rows
from .kinematics import is_rigid_transform, rotation_vector

TOLERANCE = 1e-11
MAX_ITERATIONS = 30
RESTARTS = 60
RANDOM_STATE = 0
START_SAMPLES = 2000
# joint transforms the start table computes at most: 2,000 samples up to 20 joints, fewer
# beyond (a 100-joint arm's 2,000 took 20 ms at once, on the command path's thread)
START_WORK = 40_000
START_ATTEMPTS = 8
_DAMPING_START = 1e-3
_DAMPING_MIN = 1e-12
_DAMPING_MAX = 1e8
_TWO_PI = 2.0 * math.pi
_STALL_WINDOW = 5
_STALL_RATIO = 0.5
_POLISH_COST = 1e-12  # squared residual (1 um, 1 urad) under which a stalled descent is polished
_POLISH_STEPS = 3


@dataclass(frozen=True, slots=True, eq=False)
class IKResult:
    """
    The outcome of an IK solve.

    q: the configuration found (rad / m), always inside the limits; success: whether its
    pose matches the target within the tolerance; position_error: distance from the target
    position (m); orientation_error: angle from the target orientation (rad);
    iterations: Jacobian steps over all attempts; attempts: 1 + the restarts used.
    """

    q: np.ndarray
    success: bool
    position_error: float
    orientation_error: float
    iterations: int
    attempts: int

    def __repr__(self):
        """Return the outcome and the residuals in one line."""
        return (f'IKResult(success={self.success}, position_error={self.position_error:.3g} m, '
                f'orientation_error={self.orientation_error:.3g} rad, '
                f'iterations={self.iterations}, attempts={self.attempts})')


def into_limits(q, lower, upper, revolute):
    """
    Return ``q`` (rad / m) moved inside [lower, upper].

    A revolute joint outside is first moved by whole turns when that lands it inside;
    then every joint is clipped.
    """
    outside = (q < lower) | (q > upper)
    if outside.any():
        turned = q - _TWO_PI * np.floor((q - lower) / _TWO_PI)
        q = np.where(revolute & outside & (turned <= upper), turned, q)
        q = np.clip(q, lower, upper)
    return q


def start_samples(dof):
    """Return how many configurations a StartTable of a ``dof``-joint robot samples."""
    return max(START_ATTEMPTS, min(START_SAMPLES, START_WORK // max(dof, 1)))


class StartTable:
    """
    Configurations sampled uniformly inside a robot's limits, with their tool poses.

    ``samples`` of them (default start_samples(robot.dof)), drawn from ``rng``.
    ``nearest(target, count)`` returns the configurations whose poses are closest to a
    4x4 target: squared position distance (m^2) plus (reach / 4)^2 times 3 - trace(R_t^T R),
    which grows with the angle between the orientations like 2 (1 - cos).
    """

    def __init__(self, robot, samples=None, rng=None):
        rng = np.random.default_rng(RANDOM_STATE) if rng is None else rng
        if samples is None:
            samples = start_samples(robot.dof)
        self.configurations = rng.uniform(robot.lower, robot.upper, size=(samples, robot.dof))
        poses = robot.fk_batch(self.configurations)
        positions = poses[:, :3, 3]
        self.orientation_weight = (0.25 * max(robot.reach, 0.1)) ** 2
        # distance = |p|^2 + w * 3 + features @ (-2 p_t, -w vec(R_t)) + |p_t|^2: one product
        # (|p_t|^2, the same for every sample, left out)
        self.features = np.hstack([positions, poses[:, :3, :3].reshape(samples, 9)])
        self.squared_positions = np.sum(positions ** 2, axis=1)
        self.pose_constants = self.squared_positions + 3.0 * self.orientation_weight

    def nearest(self, target, count, position_only=False):
        """
        Return up to ``count`` start configurations (rad / m), nearest to ``target`` first.

        ``target``: a 4x4 world <- tool pose (m); ``position_only``: by position alone.
        """
        weights = np.empty(12)
        weights[:3] = -2.0 * target[:3, 3]
        if position_only:
            weights[3:] = 0.0
            distance = self.features @ weights + self.squared_positions
        else:
            weights[3:] = -self.orientation_weight * target[:3, :3].ravel()
            distance = self.features @ weights + self.pose_constants
        count = min(count, len(distance))
        closest = np.argpartition(distance, count - 1)[:count]
        return self.configurations[closest[np.argsort(distance[closest])]]


class _Iterate(NamedTuple):
    """
    A configuration of the search and what is known of it.

    q: the joint values (rad / m), inside the limits; transform: its tool pose, world <-
    tool (4x4, m); jacobian: 6 x dof, world frame; error: the target less the reached pose,
    position (m) then, unless position_only, rotation vector (rad), world frame; cost:
    error @ error.
    """

    q: np.ndarray
    transform: np.ndarray
    jacobian: np.ndarray
    error: np.ndarray
    cost: float


class _Search:
    """
    One IK problem: how far a configuration is from the target, and the descent toward it.

    ``deadline``: of the calling thread's CPU time (time.thread_time, s); ``iterations``
    counts the Jacobian steps taken over every attempt.
    """

    def __init__(self, robot, target, position_only, tolerance, deadline):
        self.robot = robot
        self.position_only = position_only
        self.tolerance = tolerance
        self.deadline = deadline
        self.target_position, self.target_rotation = target[:3, 3], target[:3, :3]
        self.rows = 3 if position_only else 6
        # The damped step (J^T J + l I)^-1 J^T e equals J^T (J J^T + l I)^-1 e: solve the
        # smaller of the two systems.
        self.wide = robot.dof > self.rows
        self.identity = np.eye(self.rows if self.wide else robot.dof)
        self.iterations = 0

    def out_of_time(self):
        """Return whether the time budget is spent."""
        return time.thread_time() > self.deadline

    def residual(self, transform):
        """Return the error (see _Iterate) of the 4x4 tool pose ``transform``."""
        error = np.empty(self.rows)
        error[:3] = self.target_position - transform[:3, 3]
        if not self.position_only:
            error[3:] = rotation_vector(self.target_rotation @ transform[:3, :3].T)
        return error

    def at(self, q):
        """Return the _Iterate of ``q``, a configuration inside the limits."""
        transform, jacobian = self.robot._pose_and_jacobian(q.tolist())
        error = self.residual(transform)
        return _Iterate(q, transform, jacobian, error, error @ error)

    def stepped(self, iterate, step):
        """Return the _Iterate of ``iterate.q + step`` (rad / m), put into the limits."""
        robot = self.robot
        return self.at(into_limits(iterate.q + step, robot.lower, robot.upper,
                                   robot.is_revolute))

    def converged(self, error):
        """Return whether ``error`` is within the tolerance, in position and orientation."""
        return error[:3] @ error[:3] <= self.tolerance ** 2 and (
            self.position_only or error[3:] @ error[3:] <= self.tolerance ** 2)

    def damped_step(self, iterate, damping):
        """Return the damped least-squares step (rad / m per joint) from ``iterate``."""
        jacobian = iterate.jacobian[:self.rows]
        if self.wide:
            return jacobian.T @ np.linalg.solve(
                jacobian @ jacobian.T + damping * self.identity, iterate.error)
        return np.linalg.solve(jacobian.T @ jacobian + damping * self.identity,
                               jacobian.T @ iterate.error)

    def descend(self, q, max_iterations):
        """
        Return the _Iterate where Levenberg-Marquardt from ``q`` ends.

        It ends converged, stalled (the cost no lower than half what it was _STALL_WINDOW
        steps before), out of time, or after ``max_iterations`` steps.
        """
        iterate = self.at(q)
        damping = _DAMPING_START
        costs = []
        for _ in range(max_iterations):
            if self.converged(iterate.error):
                break
            costs.append(iterate.cost)
            if (len(costs) > _STALL_WINDOW
                    and iterate.cost > _STALL_RATIO * costs[-1 - _STALL_WINDOW]):
                break  # a local minimum, most often against a limit: start elsewhere
            if self.out_of_time():
                break
            self.iterations += 1
            trial = self.stepped(iterate, self.damped_step(iterate, damping))
            if trial.cost < iterate.cost:
                iterate = trial
                damping = max(damping * 0.1, _DAMPING_MIN)
            else:  # a stuck descent ends at the stall test above
                damping = min(damping * 10.0, _DAMPING_MAX)
        return iterate

    def polish(self, iterate):
        """
        Return ``iterate`` after up to _POLISH_STEPS Gauss-Newton steps, if it is close.

        Beside a singularity (a wrist almost straight) the damping holds back a direction
        the Jacobian barely sees, and the descent stalls nanometres short: undamped least
        squares finish it. Each step is taken only while it lowers the cost.
        """
        for _ in range(_POLISH_STEPS if iterate.cost < _POLISH_COST else 0):
            if self.converged(iterate.error) or self.out_of_time():
                break
            self.iterations += 1
            trial = self.stepped(iterate, np.linalg.lstsq(iterate.jacobian[:self.rows],
                                                          iterate.error, rcond=None)[0])
            if trial.cost >= iterate.cost:
                break
            iterate = trial
        return iterate

    def result(self, iterate, attempts):
        """Return the IKResult of the answer ``iterate``, found in ``attempts`` attempts."""
        reached = iterate.transform
        position_error = float(np.linalg.norm(self.target_position - reached[:3, 3]))
        orientation_error = float(np.linalg.norm(
            rotation_vector(self.target_rotation @ reached[:3, :3].T)))
        success = position_error <= self.tolerance and (
            self.position_only or orientation_error <= self.tolerance)
        return IKResult(iterate.q, bool(success), position_error, orientation_error,
                        self.iterations, attempts)


def _first_guesses(robot, target, q0, position_only, starts):
    """
    Return the configurations the first attempts start from (rad / m), in order.

    ``q0`` clamped into the limits, then the nearest of ``starts`` (a StartTable, or
    None); home when there is neither.
    """
    guesses = [] if q0 is None else [robot.clamp(q0)]
    if starts is not None:
        guesses.extend(starts.nearest(target, START_ATTEMPTS, position_only))
    return guesses or [robot.home]


def _attempt_starts(robot, first_guesses, rng):
    """
    Yield where each attempt starts: ``first_guesses``, then uniform draws in the limits.

    The draws come from ``rng``, or without one from a Generator started from
    RANDOM_STATE; neither is drawn from before the first guesses are spent.
    """
    yield from first_guesses
    rng = np.random.default_rng(RANDOM_STATE) if rng is None else rng
    while True:
        yield rng.uniform(robot.lower, robot.upper)


def solve_ik(robot, target, q0=None, position_only=None, tolerance=TOLERANCE,
             max_iterations=MAX_ITERATIONS, restarts=RESTARTS, starts=None, rng=None,
             time_budget=None, accept=None):
    """
    Return an IKResult for ``robot`` reaching the 4x4 world <- tool pose ``target`` (m).

    ``q0``: the first guess, clamped into the limits; without one the search starts from
    the nearest of ``starts`` (a StartTable of the robot, or None for none).
    ``position_only``: match the position alone (default: fewer than six joints).
    ``tolerance``: on the position (m) and the orientation (rad) for success.
    ``max_iterations``: per attempt. ``restarts``: further attempts, first from the next
    nearest starts, then from configurations drawn from ``rng`` (default: a Generator
    started from RANDOM_STATE, so the same call gives the same answer).
    ``time_budget``: seconds of the calling thread's CPU time for the search at most
    (None: no limit), so a busy machine delays the answer but does not change it; once
    spent, the result is the best configuration found so far, with its residuals.
    ``accept(q)``: whether a solution is wanted (one free of collisions, say); a solution
    it refuses is kept only until the search finds one it takes, and is the answer when
    the search ends without one.
    ValueError for a target that is not a rigid transform.
    """
    target = np.asarray(target, dtype=float)
    if not is_rigid_transform(target):
        raise ValueError('ik: the target is not a finite 4x4 rigid transform')
    if position_only is None:
        position_only = robot.dof < 6
    guesses = _first_guesses(robot, target, q0, position_only, starts)
    deadline = math.inf if time_budget is None else time.thread_time() + time_budget
    search = _Search(robot, target, position_only, tolerance, deadline)
    found = refused = best = None
    attempts = 0
    for attempts, q in enumerate(islice(_attempt_starts(robot, guesses, rng), 1 + restarts),
                                 start=1):
        reached = search.polish(search.descend(q, max_iterations))
        if search.converged(reached.error):
            if accept is None or accept(reached.q):
                found = reached
                break
            refused = refused or reached
        elif best is None or reached.cost < best.cost:
            best = reached
        if search.out_of_time():
            break
    return search.result(found or refused or best, attempts)


def _closed_form_result(robot, target, q0, tolerance, accept):
    """
    Return the IKResult of the closed-form solution nearest ``q0`` (rad / m), or None.

    None (search instead) when the robot has no closed form, or the pose no solution
    inside the limits. Nearest: the least sum of squared joint differences, whole turns
    told apart; of solutions equally near, the one ik_all lists first. ``q0`` itself is
    the answer when it is a solution to 1e-9; a solution ``accept`` refuses gives way to
    the next nearest, and the nearest is the answer when it refuses them all (every
    solution is known: no search finds another).
    """
    solver = closed_form(robot)
    if solver is None:
        return None
    rows = target_rows(target, 'ik')
    found = solutions_for(solver, rows)
    if not len(found):
        return None
    q0 = robot.clamp(q0)
    gaps = found.q - q0
    distances = np.einsum('ij,ij->i', gaps, gaps)
    order = np.argsort(distances, kind='stable')
    candidates = [found.q[k] for k in order]
    if distances[order[0]] <= 1e-18:
        candidates[0] = q0
    chosen = next((q for q in candidates if accept is None or accept(q)), candidates[0])
    reached = robot.fk(chosen)
    position_error = float(np.linalg.norm(reached[:3, 3] - np.asarray(target)[:3, 3]))
    orientation_error = float(np.linalg.norm(rotation_vector(
        np.asarray(target, dtype=float)[:3, :3] @ reached[:3, :3].T)))
    if position_error > tolerance or orientation_error > tolerance:
        return None
    return IKResult(chosen.copy(), True, position_error, orientation_error, 0, 1)


class IkSolver:
    """
    The inverse kinematics of one robot, and the table of start configurations it keeps.

    The robot's IK data, as Pinocchio's ``model.createData()`` is a model's: whoever
    solves for a robot again and again (the node, for the robot it has installed; a
    benchmark) owns one solver for it. ``starts``: a StartTable of ``robot`` to search
    from, or None to sample one at ``prepare()`` or the first ``solve``. Not for two
    threads at once.
    """

    __slots__ = ('_robot', '_starts')

    def __init__(self, robot, starts=None):
        self._robot = robot
        self._starts = starts

    @property
    def robot(self):
        """Return the Robot this solver solves for."""
        return self._robot

    @property
    def starts(self):
        """Return the StartTable searched from, or None while it is not sampled yet."""
        return self._starts

    def prepare(self):
        """Sample the start table now, if not yet, so that no solve waits for it; return it."""
        if self._starts is None:
            self._starts = StartTable(self._robot)
        return self._starts

    def solve(self, target, q0=None, position_only=None, **options):
        """
        Return an IKResult: a configuration inside the limits whose tool pose is ``target``.

        ``target``: a 4x4 world <- tool pose (m); ``q0``: the first guess (rad / m). With a
        q0, a robot whose table admits a closed form and the whole pose asked, the answer
        is its solution nearest q0 (iterations 0, attempts 1; ``accept`` still chooses);
        otherwise, or when the closed form has no solution inside the limits, the search
        starts from q0, then from the table's configurations whose poses are nearest the
        target. ``position_only`` (default: fewer than six joints) matches the position
        alone. ``options``: tolerance, max_iterations, restarts, rng, time_budget and
        accept, as solve_ik takes them. Never raises for an unreachable target: the result
        then has success False and the best configuration found. ValueError for a target
        that is not a rigid transform.
        """
        if q0 is not None and not position_only and self._robot.dof == 6:
            result = _closed_form_result(self._robot, target, q0,
                                         options.get('tolerance', TOLERANCE),
                                         options.get('accept'))
            if result is not None:
                return result
        return solve_ik(self._robot, target, q0, position_only, starts=self.prepare(),
                        **options)


# id(robot) -> (a weak reference to the robot, its StartTable): the tables Robot.ik shares
_SHARED_STARTS = {}


def shared_start_table(robot, sample=True):
    """
    Return the StartTable that every Robot.ik call for ``robot`` searches from.

    Sampled at the first call (with ``sample`` False, None until then) and kept here, not
    in the robot, for as long as the robot lives: keyed weakly, a Robot being unhashable.
    """
    key = id(robot)
    entry = _SHARED_STARTS.get(key)
    if entry is not None and entry[0]() is robot:
        return entry[1]
    if not sample:
        return None
    table = StartTable(robot)
    _SHARED_STARTS[key] = (weakref.ref(robot, lambda _, key=key: _forget_start_table(key)),
                           table)
    return table


def _forget_start_table(key):
    """Drop the shared start table under ``key`` once its robot is gone."""
    entry = _SHARED_STARTS.get(key)
    if entry is not None and entry[0]() is None:
        _SHARED_STARTS.pop(key, None)


__all__ = ['IKResult', 'IkSolver', 'into_limits', 'shared_start_table', 'start_samples',
           'StartTable', 'solve_ik']

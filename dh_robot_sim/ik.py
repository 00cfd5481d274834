"""
Inverse kinematics: Levenberg-Marquardt on the world Jacobian, inside the joint limits.

Each attempt is damped least squares with an adaptive damping: a step that lowers the
pose error is taken and the damping shrinks (towards Gauss-Newton, so the last steps
converge quadratically to an exact pose); a step that does not is refused and the
damping grows (towards gradient descent). Every step is projected into the limits, a
revolute joint first by a whole turn when that brings it inside. When an attempt stalls,
the next starts from a configuration drawn uniformly inside the limits. Never imports rclpy.
"""

from dataclasses import dataclass
import math
import time

import numpy as np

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
        self.features = np.hstack([positions, poses[:, :3, :3].reshape(samples, 9)])
        self.position_offset = np.sum(positions ** 2, axis=1)
        self.offset = self.position_offset + 3.0 * self.orientation_weight

    def nearest(self, target, count, position_only=False):
        """Return up to ``count`` start configurations, nearest to ``target`` first."""
        weights = np.empty(12)
        weights[:3] = -2.0 * target[:3, 3]
        if position_only:
            weights[3:] = 0.0
            distance = self.features @ weights + self.position_offset
        else:
            weights[3:] = -self.orientation_weight * target[:3, :3].ravel()
            distance = self.features @ weights + self.offset
        count = min(count, len(distance))
        closest = np.argpartition(distance, count - 1)[:count]
        return self.configurations[closest[np.argsort(distance[closest])]]


def solve_ik(robot, target, q0=None, position_only=None, tolerance=TOLERANCE,
             max_iterations=MAX_ITERATIONS, restarts=RESTARTS, starts=None, rng=None,
             time_budget=None, accept=None):
    """
    Return an IKResult for ``robot`` reaching the 4x4 world <- tool pose ``target``.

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
    lower, upper, revolute = robot.lower, robot.upper, robot.is_revolute
    first_guesses = [] if q0 is None else [robot.clamp(q0)]
    if starts is not None:
        first_guesses.extend(starts.nearest(target, START_ATTEMPTS, position_only))
    if not first_guesses:
        first_guesses.append(robot.home)
    target_position, target_rotation = target[:3, 3], target[:3, :3]
    rows = 3 if position_only else 6
    # The damped step (J^T J + l I)^-1 J^T e equals J^T (J J^T + l I)^-1 e: solve the
    # smaller of the two systems.
    wide = robot.dof > rows
    identity = np.eye(rows if wide else robot.dof)
    deadline = math.inf if time_budget is None else time.thread_time() + time_budget

    def residual(transform):
        error = np.empty(rows)
        error[:3] = target_position - transform[:3, 3]
        if not position_only:
            error[3:] = rotation_vector(target_rotation @ transform[:3, :3].T)
        return error

    def tried(step):
        """Return (q, transform, jacobian, error, cost) of q + step, put into the limits."""
        trial = into_limits(q + step, lower, upper, revolute)
        trial_transform, trial_jacobian = robot._pose_and_jacobian(trial.tolist())
        trial_error = residual(trial_transform)
        return trial, trial_transform, trial_jacobian, trial_error, trial_error @ trial_error

    def converged(error):
        return error[:3] @ error[:3] <= tolerance ** 2 and (
            position_only or error[3:] @ error[3:] <= tolerance ** 2)

    best = refused = found = None
    iterations = 0
    for attempt in range(1 + restarts):
        if attempt < len(first_guesses):
            q = first_guesses[attempt]
        else:
            rng = np.random.default_rng(RANDOM_STATE) if rng is None else rng
            q = rng.uniform(lower, upper)
        transform, jacobian = robot._pose_and_jacobian(q.tolist())
        error = residual(transform)
        cost = error @ error
        damping = _DAMPING_START
        costs = []
        for _ in range(max_iterations):
            if converged(error):
                break
            costs.append(cost)
            if len(costs) > _STALL_WINDOW and cost > _STALL_RATIO * costs[-1 - _STALL_WINDOW]:
                break  # a local minimum, most often against a limit: start elsewhere
            if time.thread_time() > deadline:
                break
            iterations += 1
            j = jacobian[:rows]
            if wide:
                step = j.T @ np.linalg.solve(j @ j.T + damping * identity, error)
            else:
                step = np.linalg.solve(j.T @ j + damping * identity, j.T @ error)
            trial = tried(step)
            if trial[4] < cost:
                q, transform, jacobian, error, cost = trial
                damping = max(damping * 0.1, _DAMPING_MIN)
            else:  # a stuck descent ends at the stall test above
                damping = min(damping * 10.0, _DAMPING_MAX)
        # Beside a singularity (a wrist almost straight) the damping holds back a direction the
        # Jacobian barely sees, and the descent stalls nanometres short: Gauss-Newton steps
        # (undamped least squares) finish it.
        for _ in range(_POLISH_STEPS if cost < _POLISH_COST else 0):
            if converged(error) or time.thread_time() > deadline:
                break
            iterations += 1
            trial = tried(np.linalg.lstsq(jacobian[:rows], error, rcond=None)[0])
            if trial[4] >= cost:
                break
            q, transform, jacobian, error, cost = trial
        if converged(error):
            if accept is None or accept(q):
                found = (q, cost, transform)
                break
            refused = refused or (q, cost, transform)
        elif best is None or cost < best[1]:
            best = (q, cost, transform)
        if time.thread_time() > deadline:
            break
    q, _, transform = found or refused or best
    position_error = float(np.linalg.norm(target_position - transform[:3, 3]))
    orientation_error = float(np.linalg.norm(
        rotation_vector(target_rotation @ transform[:3, :3].T)))
    success = position_error <= tolerance and (position_only or orientation_error <= tolerance)
    return IKResult(q, bool(success), position_error, orientation_error, iterations,
                    attempt + 1)


__all__ = ['IKResult', 'into_limits', 'start_samples', 'StartTable', 'solve_ik']

"""
The simulated robot: its state, and every input to it as a method that returns an Outcome.

A Simulator owns the robot and its bodies, the joint values q, the motion (speed limits
and trajectories), the collision guard and its protective stop, who commands, and the
FollowJointTrajectory goal being followed and judged. The node, the trajectory action
and the controllers are adapters: they turn messages into these calls, and outcomes into
messages. Units: rad and m, s on the clock the caller gives. Never imports rclpy.
"""

from dataclasses import dataclass, field
from typing import Any, NamedTuple, Optional

import numpy as np

from .collision_guard import CollisionGuard, describe_contact
from .commands import CommandRefused, interpret_command
from .ik import IkSolver
from .motion import Motion, Trajectory, TrajectoryRefused
from .tolerances import (goal_joints_problem, goal_verdict, path_violation, refusal_verdict,
                         ToleranceRefused, Tolerances, Verdict)


class Unreachable(CommandRefused):
    """A target pose no configuration inside the limits reaches; the words give the residual."""


class GoalEnded(NamedTuple):
    """A goal's end: the caller's ``token`` for it, its Verdict, and the words saying why."""

    token: Any
    verdict: Verdict
    text: str


class Sample(NamedTuple):
    """
    A trajectory being followed, at one step: the joints it moves (indices), and per joint.

    desired positions and velocities, actual positions and velocities (rad or m, and per
    s), desired accelerations (per s^2); ``time_from_start``: s since the trajectory's
    start; ``index``: the point being followed.
    """

    joints: np.ndarray
    desired: np.ndarray
    desired_velocity: np.ndarray
    actual: np.ndarray
    actual_velocity: np.ndarray
    desired_acceleration: Optional[np.ndarray] = None
    time_from_start: float = 0.0
    index: int = 0


def sample_along(trajectory, elapsed, start_values, q, last_q, period):
    """
    Return the Sample of ``trajectory`` at ``elapsed`` s, the robot at ``q``.

    ``last_q``: the robot's configuration ``period`` s before, for its velocity (zero
    without one); ``start_values``: the moved joints' values at the start.
    """
    joints = trajectory.joints
    desired, desired_velocity = trajectory.sample(elapsed, start_values)
    actual = q[joints]
    moved_since = last_q is not None and len(last_q) == len(q) and period > 0
    actual_velocity = (actual - last_q[joints]) / period if moved_since \
        else np.zeros(len(joints))
    return Sample(joints, desired, desired_velocity, actual, actual_velocity,
                  trajectory.acceleration(elapsed, start_values), float(elapsed),
                  trajectory.point_index(elapsed))


class Reference(NamedTuple):
    """
    The reference of every robot joint at one time, as query_state answers it.

    ``positions``, ``velocities``, ``accelerations``: (dof,) in rad or m, per s and per
    s^2; ``problem``: why the trajectory was not sampled (None when it was), and then the
    robot's values now, at rest.
    """

    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    problem: Optional[str] = None


def reference_at(motion, q, at):
    """
    Return the Reference that ``motion``'s trajectory gives at ``at`` (s on its clock).

    ``q``: the robot's values now; joints the trajectory does not move hold there, at rest.
    As joint_trajectory_controller's query_state, a time before the trajectory's start or
    after its last point, or no trajectory being followed, is not sampled.
    """
    positions = np.array(q, dtype=float)
    velocities, accelerations = np.zeros(len(q)), np.zeros(len(q))
    trajectory, problem = motion.trajectory, None
    elapsed = None if trajectory is None else at - motion.start
    if trajectory is None:
        problem = 'no trajectory is being followed'
    elif elapsed < 0.0:
        problem = (f'{at:.9f} s is before the start of the trajectory being followed '
                   f'({motion.start:.9f} s)')
    elif elapsed > trajectory.duration:
        problem = (f'{at:.9f} s is after the last point of the trajectory being followed '
                   f'({motion.start + trajectory.duration:.9f} s)')
    else:
        joints = trajectory.joints
        positions[joints], velocities[joints] = trajectory.sample(elapsed, motion.start_values)
        accelerations[joints] = trajectory.acceleration(elapsed, motion.start_values)
    return Reference(positions, velocities, accelerations, problem)


@dataclass
class Outcome:
    """
    What one input did.

    ``moved``: q changed (the state is to be published, then checked with check());
    ``moving``: steps remain (the motion is to be stepped at its period); ``stopped``: the
    Contact a protective stop halted the robot before; ``ended``: the GoalEnded of the goals
    this input ended; ``notes``: (kind, words or a function giving them) to warn of;
    ``refusal``: the exception saying why the input moved nothing, or None; ``sample``:
    the Sample of a step along a trajectory; ``feedback``: (token, Sample) of the goal;
    ``target``: the configuration a move was asked to reach.
    """

    moved: bool = False
    moving: bool = False
    stopped: Any = None
    ended: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    refusal: Optional[Exception] = None
    sample: Optional[Sample] = None
    feedback: Any = None
    target: Optional[np.ndarray] = None


@dataclass
class GoalSettings:
    """
    The trajectory controller's settings a goal is prepared with (rad or m, s).

    ``path_tolerance`` and ``goal_tolerance``: the default position tolerances, one for
    every joint or a {joint: tolerance} (constraints.<joint>.trajectory and .goal; 0 and
    a joint left out: not checked); ``goal_time_tolerance``: constraints.goal_time;
    ``stopped_velocity_tolerance``: the default goal velocity tolerance (0: not checked);
    ``joints``: the controller's, which a goal may name (None: the robot's).
    """

    allow_partial_joints_goal: bool = False
    path_tolerance: Any = 0.0
    goal_tolerance: Any = 0.01
    goal_time_tolerance: float = 0.0
    stopped_velocity_tolerance: float = 0.0
    allow_nonzero_velocity_at_trajectory_end: bool = True
    joints: Optional[tuple] = None

    def defaults(self, names):
        """Return the default tolerances of a goal over ``names``, as Tolerances takes them."""
        def per_joint(value):
            if isinstance(value, dict):
                return np.array([float(value.get(name, 0.0)) for name in names])
            return np.full(len(names), float(value))
        return (per_joint(self.path_tolerance), per_joint(self.goal_tolerance),
                self.goal_time_tolerance, self.stopped_velocity_tolerance)


class PreparedGoal(NamedTuple):
    """
    A goal checked and built for ``robot``: its names, trajectory and tolerances.

    ``notes``: (kind, words) to warn of, such as tolerances ignored for the defaults.
    """

    robot: Any
    names: list
    trajectory: Trajectory
    tolerances: Tolerances
    notes: tuple = ()


def goal_start(stamp, now, times):
    """
    Return (start, times): when a goal's trajectory starts on the clock, and its times (s).

    ``stamp``: its header's stamp (s; 0 for "now"); ``now``: the time it arrived. As
    joint_trajectory_controller does, one whose first point lies ahead (stamp + its time
    after now) starts at once, from where the robot is, toward that point then; one whose
    first point is past is followed from where it is due now. Raises
    TrajectoryRefused for one whose last point lies in the past.
    """
    times = np.asarray(times, dtype=float)
    if stamp == 0.0:
        return now, times
    if len(times) and stamp + times[-1] < now:
        raise TrajectoryRefused("it ends in the past: its stamp plus its last point's time "
                                f'is {now - stamp - times[-1]:.3f} s ago')
    if len(times) and stamp + times[0] > now:
        return now, times + (stamp - now)
    return stamp, times


END_VELOCITY = float(np.finfo(np.float32).eps)  # rad/s or m/s: JTC's "nonzero", a float's eps


def end_velocity_problem(names, last_velocities):
    """
    Raise TrajectoryRefused if a trajectory's last point moves (faster than END_VELOCITY).

    ``last_velocities``: that point's velocities, one per name, or empty for none given.
    """
    moving = [name for name, v in zip(names, last_velocities) if abs(v) > END_VELOCITY]
    if moving:
        raise TrajectoryRefused(f"its last point has a velocity for {', '.join(moving)} "
                                '(allow_nonzero_velocity_at_trajectory_end is false)')


def controller_problem(robot_joints, names, velocities, settings):
    """
    Raise JointsRefused or TrajectoryRefused for a trajectory the controller refuses.

    As JTC validates one, on its topic as in a goal: ``names`` must be the controller's
    joints (``settings.joints``, or ``robot_joints``), all of them unless partial goals are
    allowed; the last point of ``velocities`` (one list per point) must not move, unless
    allowed.
    """
    goal_joints_problem(robot_joints if settings.joints is None else settings.joints, names,
                        settings.allow_partial_joints_goal)
    if not settings.allow_nonzero_velocity_at_trajectory_end:
        end_velocity_problem(names, velocities[-1] if len(velocities) else ())


def prepare_goal(robot, arrays, tolerances, goal_time, settings):
    """
    Return the PreparedGoal of a FollowJointTrajectory goal for ``robot``.

    ``arrays``: its trajectory's (names, times, positions, velocities, accelerations);
    ``tolerances``: its (path, goal) lists of (name, position, velocity); ``goal_time``: its
    goal time tolerance (s); ``settings``: GoalSettings. Raises JointsRefused or another
    TrajectoryRefused for a bad goal; tolerances that cannot be used are replaced by the
    defaults, with a note, as joint_trajectory_controller does. Pure, so that a goal at the
    caps is built on the thread that unpacked it, not on the command path.
    """
    names = arrays[0]
    controller_problem(robot.joint_names, names, arrays[3], settings)
    trajectory = Trajectory(robot, *arrays)
    defaults = settings.defaults(names)
    notes = ()
    try:
        checked = Tolerances(names, *tolerances, goal_time, defaults)
    except ToleranceRefused as refusal:
        checked = Tolerances(names, [], [], 0.0, defaults)
        notes = (('FollowJointTrajectory tolerances ignored',
                  f"{refusal}; the controller's defaults are used"),)
    return PreparedGoal(robot, names, trajectory, checked, notes)


class _Goal:
    """
    A goal being followed: the caller's token, its names, trajectory and tolerances.

    ``start`` and ``start_values`` are its trajectory's, as the motion had them: the motion
    drops them once the last point is reached, and the goal is judged after that too.
    """

    def __init__(self, token, names, trajectory, tolerances, start, start_values):
        self.token = token
        self.names = names
        self.trajectory = trajectory
        self.tolerances = tolerances
        self.start = start
        self.start_values = start_values


class Simulator:
    """
    One simulated robot: ``robot`` with ``bodies`` (its BodyModel), at home.

    ``limits``: per-joint speed limits (inf: none); ``period``: the motion's step (s);
    ``guard``: the CollisionGuard, holding the cell and collision_check's mode.
    """

    def __init__(self, robot, bodies, limits, period, guard=None):
        self.motion = Motion(limits, period)
        self.guard = guard or CollisionGuard()
        self.goal = None
        self._checked = None  # the distances a protective stop made at q, for check()
        self._last_q = None  # q at the last step along a trajectory, for its velocity
        self._last_step = None  # s of that step
        self.install(robot, bodies)

    # ------------------------------------------------------------------ the robot
    def install(self, robot, bodies):
        """
        Make ``robot`` the simulated one, at home, with ``bodies``; a goal is ended.

        Return the Outcome: moved, with the goal that ~/set took over.
        """
        outcome = Outcome(moved=True)
        self._take_over('~/set', outcome)
        self.robot, self.bodies = robot, bodies
        self.ik_solver = IkSolver(robot)
        self.q = robot.home.copy()
        self.motion.stop()
        self._checked = None
        self._last_q = self._last_step = None
        self.guard.install(bodies, self.q)
        return outcome

    def install_refusal(self, bodies):
        """
        Return why the robot of ``bodies`` cannot be installed now, or None.

        Under a protective stop, its home must be clear: installing moves the robot there.
        """
        contact = self.guard.collision_at(bodies, bodies.robot.home)
        if contact is None:
            return None
        return f'under collision_check stop, its home would put {describe_contact(contact)}'

    def set_limits(self, limits):
        """Take per-joint speed limits (dof,), inf meaning none."""
        self.motion.set_limits(limits)

    def heading(self):
        """Return where the robot is going: its goal under speed limits, else q."""
        return self.motion.heading(self.q)

    def check(self):
        """
        Check q for collisions once its state is out; return the Outcome's notes.

        The state goes out first, so that a check never delays it.
        """
        distances, self._checked = self._checked, None
        _, words = self.guard.observe(self.q, distances)
        return [('collision', words)] if words else []

    # ------------------------------------------------------------------ inputs
    def command(self, names, positions):
        """Take a joint command's names and positions; return its Outcome (interpret_command)."""
        outcome = Outcome()
        try:
            taken = interpret_command(self.robot, self.heading(), names, positions)
        except CommandRefused as refusal:
            outcome.refusal = refusal
            return outcome
        if taken.unknown_names:
            outcome.notes.append(('joint_commands', lambda: 'skipped unknown joint(s) '
                                  + ', '.join(taken.unknown_names)))
        if taken.clamped:
            outcome.notes.append(('joint_commands clamped to the limits',
                                  lambda: taken.clamp_report(self.robot)))
        return self._command_to(taken.q, 'a joint_commands message', outcome)

    def target(self, pose, time_budget):
        """
        Move to an IK solution for ``pose`` (4x4, world <- tool, m); return the Outcome.

        The solution is searched from where the robot is heading, for at most
        ``time_budget`` s of CPU, and collision-free ones are preferred; none: refused
        (Unreachable), and the robot stays.
        """
        result = self.ik_solver.solve(pose, q0=self.heading(), time_budget=time_budget,
                                      accept=self.guard.acceptor())
        if not result.success:
            return Outcome(refusal=Unreachable(f'residual {result.position_error:.3g} m, '
                                               f'{result.orientation_error:.3g} rad'))
        return self._command_to(result.q, 'a target_pose', Outcome())

    def home(self):
        """Move to the home configuration; return the Outcome."""
        return self._command_to(self.robot.home.copy(), '~/home', Outcome())

    def random(self, rng):
        """
        Move to a configuration drawn uniformly inside the limits, collision-free unless off.

        Return the Outcome; refused when none of the guard's draws is free.
        """
        q = self.guard.free_configuration(rng)
        if q is None:
            return Outcome(refusal=CommandRefused(
                f'no collision-free configuration in {self.guard.draws()} draws'))
        return self._command_to(q, '~/random', Outcome())

    def follow(self, arrays, start, what):
        """
        Follow a trajectory (names, times, positions, velocities, accelerations) from ``start``.

        ``start``: s on the motion's clock; ``what`` names it to a goal it takes over.
        Return the Outcome, refused (TrajectoryRefused) when it is not one of this robot.
        """
        outcome = Outcome()
        try:
            trajectory = Trajectory(self.robot, *arrays)
        except ValueError as refusal:
            outcome.refusal = refusal
            return outcome
        self._note_clamped(trajectory, 'joint_trajectory clamped to the limits', outcome)
        self._take_over(what, outcome)
        self._follow(trajectory, start, outcome)
        return outcome

    def stop_following(self, what):
        """Stop a trajectory or goal being followed: ``what`` (one with no points) says so."""
        outcome = Outcome()
        self._take_over(what, outcome)
        if self.motion.trajectory is not None:
            self.motion.stop()
        return outcome

    def start_goal(self, token, goal, start):
        """
        Start following a FollowJointTrajectory goal known to the caller as ``token``.

        ``goal``: the PreparedGoal, or the refusal prepare_goal raised: then the goal is
        ended at once (INVALID_JOINTS or INVALID_GOAL) and the one running goes on; a good
        one preempts it. ``start``: s on the motion's clock. A goal prepared for a robot
        that ~/set has since replaced is ended (INVALID_GOAL).
        """
        outcome = Outcome()
        if isinstance(goal, Exception):
            outcome.ended.append(GoalEnded(token, refusal_verdict(goal), str(goal)))
            return outcome
        if goal.robot is not self.robot:
            outcome.ended.append(GoalEnded(token, Verdict.INVALID_GOAL, 'another robot was '
                                           'set while the goal was checked'))
            return outcome
        names, trajectory, checked = goal.names, goal.trajectory, goal.tolerances
        if self.goal is not None:
            self._end_goal(Verdict.INVALID_GOAL, 'preempted by a new FollowJointTrajectory goal',
                           outcome)
        self._note_clamped(trajectory, 'FollowJointTrajectory clamped to the limits', outcome)
        outcome.notes.extend(goal.notes)
        self._follow(trajectory, start, outcome)
        self.goal = _Goal(token, names, trajectory, checked, self.motion.start,
                          self.motion.start_values)
        return outcome

    def cancel_goal(self, token):
        """Cancel the goal ``token`` if it is the one running: the robot holds where it is."""
        outcome = Outcome()
        if self.goal is not None and self.goal.token is token:
            self.motion.stop()
            self._end_goal(Verdict.CANCELED, 'canceled: the robot holds', outcome)
        return outcome

    def end_goal(self, why):
        """End the running goal, if any (INVALID_GOAL, ``why``); return the Outcome."""
        outcome = Outcome()
        if self.goal is not None:
            self._end_goal(Verdict.INVALID_GOAL, why, outcome)
        return outcome

    def hold(self):
        """Stop where the robot is: the goal or trajectory is dropped, the goal not ended."""
        self.motion.stop()

    # ------------------------------------------------------------------ the motion
    def step(self, now):
        """
        Step toward the goal, or along the trajectory, within the speed limits, at ``now``.

        Return the Outcome: ``moving`` False once nothing is left to do; the Sample of the
        trajectory followed, the goal's feedback and its end once judged.
        """
        outcome = Outcome()
        q, done = self.motion.step(self.q, now, self.robot.lower, self.robot.upper)
        if not np.array_equal(q, self.q):
            self._go(q, outcome)  # a long move checked in parts goes on: a goal again
            done = outcome.stopped is not None or not self.motion.moving
        last, self._last_step = self._last_step, now
        self._judge(now, self.motion.period if last is None else now - last, outcome)
        outcome.moving = not done
        return outcome

    def _follow(self, trajectory, start, outcome):
        self.motion.follow(trajectory, start, self.q)
        self._last_step = None
        outcome.moving = True

    def _command_to(self, q, what, outcome):
        """Take ``q`` (inside the limits) as the target of ``what``: at once, or paced."""
        self._take_over(what, outcome)
        outcome.target = q
        if self.motion.command(q):
            outcome.moving = True
            return outcome
        self._go(q, outcome)
        return outcome

    def _go(self, q, outcome):
        """Move straight to ``q``, as far as a protective stop allows."""
        guarded = self.guard.guard(self.q, q)
        if guarded is None:
            self._move_to(q, None, outcome)
            return
        if guarded.blocked is not None:
            self._protective_stop(guarded.blocked, outcome)
        elif not guarded.complete:
            self.motion.command(q, paced=True)
            outcome.moving = True
        if not np.array_equal(guarded.q, self.q):
            self._move_to(guarded.q, guarded.distances, outcome)

    def _move_to(self, q, distances, outcome):
        self.q = q
        self._checked = distances
        outcome.moved = True

    def _protective_stop(self, contact, outcome):
        """Stop before a collision: the motion dropped, the goal aborted, the pair named."""
        self.motion.stop()
        outcome.stopped = contact
        text = describe_contact(contact)
        outcome.notes.append(('protective stop', f'{text} ahead; the robot stops before it'))
        if self.goal is not None:
            self._end_goal(Verdict.PATH_TOLERANCE_VIOLATED,
                           f'collision: {text} ahead; protective stop', outcome)

    def _take_over(self, what, outcome):
        """End the running goal, which ``what`` (a joint command, ~/home, ...) replaces."""
        if self.goal is not None:
            self._end_goal(Verdict.INVALID_GOAL, f'{what} took over', outcome)

    def _end_goal(self, verdict, text, outcome):
        outcome.ended.append(GoalEnded(self.goal.token, verdict, text))
        self.goal = None

    @staticmethod
    def _note_clamped(trajectory, kind, outcome):
        if trajectory.clamped:
            outcome.notes.append((kind, '; '.join(trajectory.clamped)))

    def _judge(self, now, period, outcome):
        """Sample the trajectory followed after a step; judge the goal, if one runs."""
        goal = self.goal
        if goal is not None:
            trajectory, start, start_values = goal.trajectory, goal.start, goal.start_values
        elif self.motion.trajectory is not None:
            motion = self.motion
            trajectory, start, start_values = motion.trajectory, motion.start, motion.start_values
        else:
            self._last_q = None
            return
        elapsed = now - start
        last, self._last_q = self._last_q, self.q.copy()
        outcome.sample = sample_along(trajectory, elapsed, start_values, self.q, last, period)
        joints, desired, desired_velocity, actual, actual_velocity = outcome.sample[:5]
        if goal is None:
            return
        outcome.feedback = (goal.token, outcome.sample)
        tolerances = goal.tolerances
        if elapsed < trajectory.duration:
            violation = path_violation(goal.names, tolerances, actual - desired,
                                       actual_velocity - desired_velocity)
            if violation:
                self.motion.stop()
                self._end_goal(Verdict.PATH_TOLERANCE_VIOLATED, violation, outcome)
            return
        # At rest the joints' velocity is 0, whatever the step that brought them there
        # moved them by: with position commands, as JTC judges a goal's velocity.
        at_rest = not self.motion.moving
        judged = goal_verdict(goal.names, tolerances, actual - trajectory.requested[-1],
                              0.0 * actual_velocity if at_rest else actual_velocity,
                              elapsed - trajectory.duration, at_rest)
        if judged is not None:
            if judged[0] is not Verdict.SUCCESSFUL:
                self.motion.stop()
            self._end_goal(*judged, outcome)


__all__ = ['controller_problem', 'end_velocity_problem', 'goal_start', 'GoalEnded',
           'GoalSettings', 'Outcome', 'prepare_goal', 'PreparedGoal', 'Reference',
           'reference_at', 'Sample', 'sample_along', 'Simulator', 'Unreachable']

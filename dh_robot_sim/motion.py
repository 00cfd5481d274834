"""
Moving like a real arm: joint velocity limits and joint trajectories, as plain arrays.

A configuration moves toward its target by at most ``limit * dt`` per joint and step; a
Trajectory gives the set point at any time after its start, linear between its points, or
cubic (Hermite) where every point carries velocities, as joint_trajectory_controller does.
Units: rad and rad/s for revolute joints, m and m/s for prismatic ones; time in s.
Never imports rclpy.
"""

import math

import numpy as np

from .robot import repeated_names


MIN_SPEED = 1e-6  # rad/s or m/s: a slower limit would never arrive
MAX_SPEED = 1e6
# A trajectory at these caps is unpacked and checked in about 25 ms, within the command
# path's 50 ms bound (10,000 points took 135 ms): about 30 s of a 6-joint arm at 60 Hz.
MAX_TRAJECTORY_POINTS = 2000
MAX_TRAJECTORY_VALUES = 12000  # points x joints: all MAX_TRAJECTORY_POINTS of a 6-joint arm
# bytes of a serialized joint_trajectory: room for MAX_TRAJECTORY_VALUES positions and as
# many velocities and accelerations (8 bytes each), and the points' own fields
MAX_TRAJECTORY_BYTES = 3 * 8 * MAX_TRAJECTORY_VALUES + 64 * MAX_TRAJECTORY_POINTS
MAX_TRAJECTORY_TIME = 1e6  # s: eleven days
MAX_TRAJECTORY_VELOCITY = 1e6  # rad/s or m/s: with the time bound, every cubic term is finite
MAX_TRAJECTORY_ACCELERATION = 1e6  # rad/s^2 or m/s^2: and every quintic term


class TrajectoryRefused(ValueError):
    """A joint trajectory that cannot be followed; the message says why."""


def velocity_limits(value, dof):
    """
    Return the per-joint speed limits (dof,) of a max_joint_velocity value; inf = none.

    ``value``: one number for every joint, or a list of one or ``dof`` numbers; 0 means
    instantaneous. ValueError, naming the joint, for a negative or non-finite entry or a
    list of the wrong length. With ``dof`` None any length is taken, and returned as given.
    """
    values = [value] if isinstance(value, (int, float)) or not hasattr(value, '__len__') \
        or isinstance(value, str) else list(value)
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in values):
        raise ValueError(f'max_joint_velocity must be a number or a list of numbers, '
                         f'got {value!r}')
    if dof is not None and len(values) not in (1, dof):
        raise ValueError(f'max_joint_velocity: {len(values)} values for {dof} joints '
                         '(give one for all, or one per joint)')
    if len(values) > 1000:
        raise ValueError(f'max_joint_velocity: {len(values)} values, more than any robot has')
    limits = np.empty(len(values))
    for i, v in enumerate(values):
        if not math.isfinite(v) or v < 0 or 0 < v < MIN_SPEED or v > MAX_SPEED:
            where = '' if len(values) == 1 else f' for joint {i + 1}'
            raise ValueError(f'max_joint_velocity{where}: {v!r} is not a speed >= 0 '
                             f'(0 = instantaneous, else {MIN_SPEED:g} to {MAX_SPEED:g})')
        limits[i] = math.inf if v == 0 else float(v)
    return np.full(dof, limits[0]) if len(values) == 1 and dof is not None else limits


def step_toward(q, target, limits, dt):
    """Return ``q`` moved toward ``target`` by at most ``limits * dt`` per joint."""
    reach = np.asarray(limits) * dt
    return np.where(np.isinf(reach), target, q + np.clip(target - q, -reach, reach))


def trajectory_size_problem(points, joints=None):
    """
    Return why ``points`` points of ``joints`` joints are more than a trajectory may have.

    None when they are not; ``joints`` None: the points alone are checked.
    """
    if points > MAX_TRAJECTORY_POINTS:
        return f'{points:,} points, more than the {MAX_TRAJECTORY_POINTS:,} a trajectory may have'
    if joints is not None and points * max(joints, 1) > MAX_TRAJECTORY_VALUES:
        return (f'{points:,} points of {joints} joints, more than the '
                f'{MAX_TRAJECTORY_VALUES:,} values a trajectory may have')
    return None


def _check_joint_names(robot, names):
    """Raise TrajectoryRefused unless ``names`` are joints of ``robot``, each named once."""
    if not names:
        raise TrajectoryRefused('no joint_names')
    unknown = [n for n in names if n not in robot.joint_index]
    if unknown:
        raise TrajectoryRefused(f"unknown joint(s) {', '.join(unknown)}")
    repeated = repeated_names(names)  # linear: a peer may send 100 000 names
    if repeated:
        raise TrajectoryRefused(f"joint(s) named twice: {', '.join(repeated)}")


def _check_point(k, time_from_start, positions, velocities, accelerations, width):
    """
    Raise TrajectoryRefused, naming point ``k``, unless it is a point of ``width`` joints.

    ``time_from_start``: its time (s), finite, from 0 to MAX_TRAJECTORY_TIME; one position
    per joint, and no velocities or one per joint (accelerations likewise, and only with
    velocities), all finite and within MAX_TRAJECTORY_VELOCITY and _ACCELERATION.
    """
    if len(positions) != width:
        raise TrajectoryRefused(f'point {k}: {len(positions)} positions for {width} joints')
    if len(velocities) not in (0, width):
        raise TrajectoryRefused(f'point {k}: {len(velocities)} velocities for {width} joints '
                                '(give none or one per joint)')
    if len(accelerations) not in (0, width):
        raise TrajectoryRefused(f'point {k}: {len(accelerations)} accelerations for {width} '
                                'joints (give none or one per joint)')
    if len(accelerations) and not len(velocities):
        raise TrajectoryRefused(f'point {k}: accelerations need velocities')
    if not (math.isfinite(time_from_start) and all(map(math.isfinite, positions))
            and all(map(math.isfinite, velocities)) and all(map(math.isfinite, accelerations))):
        raise TrajectoryRefused(f'point {k}: a time, position, velocity or '
                                'acceleration is NaN or infinite')
    if time_from_start < 0:
        raise TrajectoryRefused(f'point {k}: time_from_start {time_from_start:g} s is negative')
    if time_from_start > MAX_TRAJECTORY_TIME:
        raise TrajectoryRefused(f'point {k}: time_from_start {time_from_start:g} s is beyond '
                                f'{MAX_TRAJECTORY_TIME:g} s')
    if any(abs(value) > MAX_TRAJECTORY_VELOCITY for value in velocities):
        raise TrajectoryRefused(f'point {k}: a velocity beyond '
                                f'{MAX_TRAJECTORY_VELOCITY:g} (rad/s or m/s)')
    if any(abs(value) > MAX_TRAJECTORY_ACCELERATION for value in accelerations):
        raise TrajectoryRefused(f'point {k}: an acceleration beyond '
                                f'{MAX_TRAJECTORY_ACCELERATION:g} (rad/s^2 or m/s^2)')


class Trajectory:
    """
    A validated joint trajectory of some of a robot's joints.

    joints: the robot's joint indices it moves; times: (K,) seconds from its start,
    strictly increasing; positions: (K, len(joints)), clamped into the limits; requested:
    the positions as given; velocities and accelerations: (K, len(joints)) or None. As
    joint_trajectory_controller does, it is interpolated linearly from positions alone,
    as cubic Hermite splines with velocities, and as quintic ones with accelerations too.
    clamped: warnings, one per joint whose points had to be clamped.
    """

    def __init__(self, robot, names, times, positions, velocities, accelerations=None):
        _check_joint_names(robot, names)
        if not len(times):
            raise TrajectoryRefused('no points')
        width = len(names)
        problem = trajectory_size_problem(len(times), width)
        if problem:
            raise TrajectoryRefused(problem)
        self.joints = np.array([robot.joint_index[n] for n in names])
        if accelerations is None:
            accelerations = [()] * len(times)
        if len(positions) != len(times) or len(velocities) != len(times) \
                or len(accelerations) != len(times):
            raise TrajectoryRefused('the points have positions, velocities or accelerations '
                                    'missing')
        for k, point in enumerate(zip(times, positions, velocities, accelerations)):
            _check_point(k, *point, width)
            if k and times[k] <= times[k - 1]:
                raise TrajectoryRefused(f'point {k}: time_from_start {times[k]:g} s is not '
                                        f'after point {k - 1} ({times[k - 1]:g} s)')
        self.times = np.array(times, dtype=float)
        self.requested = np.array(positions, dtype=float).reshape(len(times), width)
        lower, upper = robot.lower[self.joints], robot.upper[self.joints]
        self.positions = np.clip(self.requested, lower, upper)
        self.clamped = self._clamp_warnings(robot, lower, upper)
        cubic = all(len(v) == width for v in velocities)
        self.velocities = np.array(velocities, dtype=float).reshape(len(times), width) \
            if cubic else None
        quintic = cubic and all(len(a) == width for a in accelerations)
        self.accelerations = np.array(accelerations, dtype=float).reshape(
            len(times), width) if quintic else None

    def _clamp_warnings(self, robot, lower, upper):
        """Return a warning per moved joint whose requested positions lay outside its limits."""
        warnings = []
        for column, joint in enumerate(self.joints):
            excess = np.abs(self.requested[:, column] - self.positions[:, column])
            if excess.max() > 0:
                warnings.append(f'{robot.joint_names[joint]} by up to {excess.max():.6g} '
                                f'(limits [{lower[column]:.6g}, {upper[column]:.6g}])')
        return warnings

    @property
    def duration(self):
        """Return the time of the last point (s)."""
        return float(self.times[-1])

    def setpoint(self, elapsed, start):
        """Return the joint values (len(joints),) at ``elapsed`` s (see ``sample``)."""
        return self.sample(elapsed, start)[0]

    def sample(self, elapsed, start):
        """
        Return the positions and velocities (len(joints),) at ``elapsed`` s after the start.

        ``start``: the values of the moved joints at the start; the first segment runs from
        them (at rest) to point 0. Before the start they hold; from the last point's time on,
        the last point, at rest (so a point at time 0 is taken at once).
        """
        width = len(self.joints)
        if elapsed >= self.times[-1]:
            return self.positions[-1].copy(), np.zeros(width)
        if elapsed < 0.0:
            return np.array(start, dtype=float), np.zeros(width)
        k = int(np.searchsorted(self.times, elapsed, side='right'))
        t0 = self.times[k - 1] if k else 0.0
        p0 = self.positions[k - 1] if k else np.asarray(start, dtype=float)
        t1, p1 = self.times[k], self.positions[k]
        h = t1 - t0
        s = (elapsed - t0) / h
        if self.velocities is None:
            return p0 + s * (p1 - p0), (p1 - p0) / h
        v0 = self.velocities[k - 1] if k else np.zeros(width)
        v1 = self.velocities[k]
        if self.accelerations is None:
            return cubic_hermite(s, h, p0, v0, p1, v1)
        a0 = self.accelerations[k - 1] if k else np.zeros(width)
        return quintic_hermite(s, h, p0, v0, a0, p1, v1, self.accelerations[k])

    def _segment(self, elapsed, start):
        """Return (k, t0, h, p0, v0, a0, p1, v1, a1): the cubic or quintic segment ending at k."""
        width = len(self.joints)
        k = int(np.searchsorted(self.times, elapsed, side='right'))
        t0 = self.times[k - 1] if k else 0.0
        p0 = self.positions[k - 1] if k else np.asarray(start, dtype=float)
        zero = np.zeros(width)
        velocities, accelerations = self.velocities, self.accelerations
        v0 = velocities[k - 1] if k else zero
        a0 = accelerations[k - 1] if accelerations is not None and k else zero
        return (k, t0, self.times[k] - t0, p0, v0, a0, self.positions[k], velocities[k],
                zero if accelerations is None else accelerations[k])

    def acceleration(self, elapsed, start):
        """
        Return the accelerations (len(joints),) at ``elapsed`` s, as ``sample`` interpolates.

        Linear segments and the holds before the start and after the last point: zero; a
        cubic or quintic segment: its second derivative (rad/s^2 or m/s^2).
        """
        width = len(self.joints)
        if elapsed >= self.times[-1] or elapsed < 0.0 or self.velocities is None:
            return np.zeros(width)
        _, t0, h, p0, v0, a0, p1, v1, a1 = self._segment(elapsed, start)
        s = (elapsed - t0) / h
        if self.accelerations is None:
            return ((12 * s - 6) * (p0 - p1) + (6 * s - 4) * h * v0
                    + (6 * s - 2) * h * v1) / (h * h)
        s2, s3 = s * s, s * s * s
        return ((-60 * s + 180 * s2 - 120 * s3) * (p0 - p1)
                + (-36 * s + 96 * s2 - 60 * s3) * h * v0
                + (-24 * s + 84 * s2 - 60 * s3) * h * v1
                + 0.5 * (2 - 18 * s + 36 * s2 - 20 * s3) * h * h * a0
                + 0.5 * (6 * s - 24 * s2 + 20 * s3) * h * h * a1) / (h * h)

    def point_index(self, elapsed):
        """Return the index of the point being followed at ``elapsed`` s: the next one due."""
        return min(int(np.searchsorted(self.times, elapsed, side='right')), len(self.times) - 1)


def cubic_hermite(s, h, p0, v0, p1, v1):
    """
    Return the position and velocity at fraction ``s`` of a segment ``h`` s long.

    The cubic runs from p0 at velocity v0 to p1 at v1 (rad or m, and per s).
    """
    s2, s3 = s * s, s * s * s
    position = ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0
                + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * v1)
    velocity = ((6 * s2 - 6 * s) * (p0 - p1) / h + (3 * s2 - 4 * s + 1) * v0
                + (3 * s2 - 2 * s) * v1)
    return position, velocity


def quintic_hermite(s, h, p0, v0, a0, p1, v1, a1):
    """
    Return the position and velocity at fraction ``s`` of a segment ``h`` s long.

    The quintic runs from p0, v0, a0 to p1, v1, a1 (rad or m, per s, per s^2).
    """
    s2, s3, s4, s5 = s * s, s ** 3, s ** 4, s ** 5
    hh = h * h
    position = ((1 - 10 * s3 + 15 * s4 - 6 * s5) * p0 + (s - 6 * s3 + 8 * s4 - 3 * s5) * h * v0
                + 0.5 * (s2 - 3 * s3 + 3 * s4 - s5) * hh * a0
                + 0.5 * (s3 - 2 * s4 + s5) * hh * a1
                + (-4 * s3 + 7 * s4 - 3 * s5) * h * v1 + (10 * s3 - 15 * s4 + 6 * s5) * p1)
    velocity = ((-30 * s2 + 60 * s3 - 30 * s4) * (p0 - p1) / h
                + (1 - 18 * s2 + 32 * s3 - 15 * s4) * v0
                + 0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4) * h * a0
                + 0.5 * (3 * s2 - 8 * s3 + 5 * s4) * h * a1
                + (-12 * s2 + 28 * s3 - 15 * s4) * v1)
    return position, velocity


class Motion:
    """
    Where the robot is heading, and one step of the way there; no node, no clock of its own.

    A command is a goal reached at once (no speed limits) or step by step within
    ``limits`` (rad/s, m/s per joint; inf = none); a trajectory is followed from its
    ``start`` (s, on the clock ``step`` is given). ``period`` is the nominal step (s); a
    step never covers more than ``MAX_STEP_PERIODS`` of them, so a stalled caller does not
    jump.
    """

    MAX_STEP_PERIODS = 5.0

    def __init__(self, limits, period):
        self.period = float(period)
        self.goal = None
        self.trajectory = None
        self.start = 0.0
        self.start_values = None
        self._last_step = None
        self.set_limits(limits)

    def set_limits(self, limits):
        """Take per-joint speed limits (dof,), inf meaning none."""
        self.limits = np.asarray(limits, dtype=float)
        self.instantaneous = bool(np.all(np.isinf(self.limits)))

    @property
    def moving(self):
        """Return True while a goal or a trajectory is still to be reached."""
        return self.goal is not None or self.trajectory is not None

    def heading(self, q):
        """Return where the robot at ``q`` is going: its goal under speed limits, else q."""
        return q if self.goal is None else self.goal

    def command(self, q, paced=False):
        """
        Take ``q`` (inside the limits) as the new goal; any trajectory is dropped.

        Return True when the robot must step there (speed limits, or ``paced``: a move
        checked a part at a time), False when ``q`` is to be taken at once.
        """
        self.trajectory = None
        if self.instantaneous and not paced:
            self.goal = None
            return False
        self.goal = q
        return True

    def follow(self, trajectory, start, q):
        """Follow ``trajectory`` from time ``start`` (s), its first segment from ``q``."""
        self.goal = None
        self.trajectory = trajectory
        self.start = float(start)
        self.start_values = np.asarray(q, dtype=float)[trajectory.joints].copy()

    def stop(self):
        """Drop the goal and the trajectory: the robot stays where it is."""
        self.goal = None
        self.trajectory = None
        self._last_step = None

    def step(self, q, now, lower, upper):
        """
        Return (q', done): ``q`` moved one step toward the goal or along the trajectory.

        ``now``: the time (s) on the trajectory's clock; ``lower``, ``upper``: the joint
        limits every set point is clipped into. ``done`` is True once the goal or the
        trajectory's last point is reached; nothing is left to do then.
        """
        last, self._last_step = self._last_step, now
        longest = self.MAX_STEP_PERIODS * self.period
        dt = self.period if last is None else min(max(now - last, 0.0), longest)
        finished = True
        if self.trajectory is not None:
            elapsed = now - self.start
            desired = np.array(q, dtype=float)
            desired[self.trajectory.joints] = self.trajectory.setpoint(elapsed,
                                                                       self.start_values)
            desired = np.clip(desired, lower, upper)
            finished = elapsed >= self.trajectory.duration
        elif self.goal is not None:
            desired = self.goal
        else:
            self.stop()
            return q, True
        if not np.all(np.isfinite(desired)):  # never a non-finite set point: hold instead
            self.stop()
            return q, True
        stepped = step_toward(q, desired, self.limits, dt)
        done = bool(np.array_equal(stepped, desired)) and finished
        if done:
            self.stop()
        return stepped, done


__all__ = ['cubic_hermite', 'Motion', 'quintic_hermite', 'Trajectory', 'TrajectoryRefused',
           'trajectory_size_problem', 'step_toward', 'velocity_limits']

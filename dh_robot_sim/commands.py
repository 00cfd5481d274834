"""
What a joint command means for a robot: the rules of the joint_commands topic.

Pure Python and numpy: the node hands in the message's names and positions and gets
back the new configuration, or a refusal with its reason.
"""

from dataclasses import dataclass
import math

import numpy as np

from .kinematics import quaternion_to_matrix
from .robot import repeated_names

# m: a robot has at most MAX_JOINTS links, each shorter than MAGNITUDE_LIMIT
MAX_TARGET_COORDINATE = 1e9


class CommandRefused(ValueError):
    """A command that moves nothing; the message says why."""


@dataclass(frozen=True, slots=True, eq=False)
class Outcome:
    """
    An accepted command: the new configuration and what was adjusted on the way.

    q: the configuration (rad / m), inside the limits; unknown_names: the names skipped;
    clamped: (joint index, excess beyond the limit) per clamped joint.
    """

    q: np.ndarray
    unknown_names: list
    clamped: list

    def clamp_report(self, robot):
        """Return '<joint> by <excess> <unit> above/below the ... limit' per clamped joint."""
        parts = []
        for index, excess in self.clamped:
            unit = 'rad' if robot.is_revolute[index] else 'm'
            side = 'above the upper limit' if excess > 0 else 'below the lower limit'
            parts.append(f'{robot.joint_names[index]} by {abs(excess):.6g} {unit} {side}')
        return ', '.join(parts)


def interpret_command(robot, current, names, positions):
    """
    Return the Outcome of a joint command, or raise CommandRefused.

    ``current`` is the configuration now (rad / m). With ``names``, the named joints
    move and the rest hold; unknown names are skipped (and reported). Without names,
    ``positions`` are in joint order, exactly robot.dof of them. Values outside the
    limits are clamped (and reported). Refused whole: no positions, a NaN or inf,
    names and positions of different counts, a repeated name, a wrong count without
    names, or no known name at all.
    """
    count = len(positions)
    if count == 0 and len(names) == 0:
        raise CommandRefused('empty command: no names and no positions')
    values = [float(v) for v in positions]
    for i, value in enumerate(values):
        if not math.isfinite(value):
            where = f"'{names[i]}'" if i < len(names) else f'position {i}'
            raise CommandRefused(f'{where} is {value}: commands must be finite')
    target = np.array(current, dtype=float)
    unknown = []
    if len(names) == 0:
        if count != robot.dof:
            raise CommandRefused(f'{count} positions without names, expected {robot.dof} '
                                 f"(one per joint: {', '.join(robot.joint_names)})")
        target[:] = values
    else:
        if len(names) != count:
            raise CommandRefused(f'{len(names)} names but {count} positions')
        repeated = repeated_names(names)  # linear: a peer may send 100 000 names
        if repeated:
            raise CommandRefused(f"joint named more than once: {', '.join(repeated)}")
        index_of = robot.joint_index
        for name, value in zip(names, values):
            index = index_of.get(name)
            if index is None:
                unknown.append(name)
            else:
                target[index] = value
        if len(unknown) == count:
            raise CommandRefused(f"no known joint among {', '.join(map(repr, unknown))}; "
                                 f"this robot has {', '.join(robot.joint_names)}")
    clamped_q = np.clip(target, robot.lower, robot.upper)
    clamped = [(int(i), float(target[i] - clamped_q[i]))
               for i in np.flatnonzero(clamped_q != target)]
    return Outcome(clamped_q, unknown, clamped)


def interpret_target(frame, frame_id, position, quaternion):
    """
    Return the 4x4 target pose (world <- tool, m) of a target_pose, or raise CommandRefused.

    ``frame``: the message's frame, which must be ``frame_id`` or empty; ``position``
    (x, y, z) and ``quaternion`` (x, y, z, w, any non-zero norm) as the message gives them.
    """
    if frame and frame != frame_id:
        raise CommandRefused(f"frame '{frame}' is not frame_id '{frame_id}'")
    target = np.eye(4)
    target[:3, 3] = position
    quaternion = np.asarray(quaternion, dtype=float)
    norm = np.linalg.norm(quaternion)
    if not (np.all(np.isfinite(target)) and math.isfinite(norm) and norm > 1e-6):
        raise CommandRefused('a NaN or infinite position, or a zero or non-finite quaternion')
    if np.max(np.abs(target[:3, 3])) > MAX_TARGET_COORDINATE:
        raise CommandRefused(f'a position beyond {MAX_TARGET_COORDINATE:g} m, farther than '
                             'any robot here reaches')
    target[:3, :3] = quaternion_to_matrix(quaternion)
    return target


__all__ = ['CommandRefused', 'interpret_command', 'interpret_target', 'Outcome']

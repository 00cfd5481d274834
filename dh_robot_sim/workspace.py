"""
The reachable workspace: end-effector positions of joint configurations sampled in the limits.

The seed's first promise was help in "determining a suitable workspace". A Workspace is a
cloud of tool positions in the world frame (m), drawn with ``fk_batch`` from configurations
uniform inside the joint limits, and shown as one POINTS marker coloured by height.
Never imports rclpy.
"""

from dataclasses import dataclass, field

import numpy as np

from .markers import IDENTITY, MarkerSpec

DEFAULT_SAMPLES = 20000
SLICE = 20000  # configurations per fk_batch call
LOW_COLOUR = np.array([0.15, 0.25, 0.85, 0.8])
MID_COLOUR = np.array([0.1, 0.75, 0.35, 0.8])
HIGH_COLOUR = np.array([0.95, 0.35, 0.1, 0.8])


@dataclass(frozen=True, slots=True, eq=False)
class Workspace:
    """
    Sampled tool positions of a robot.

    points: N x 3 in the world frame (m); lower / upper: the bounding box corners (3,).
    """

    points: np.ndarray
    lower: np.ndarray = field(init=False)
    upper: np.ndarray = field(init=False)

    def __post_init__(self):
        """Compute the bounding box of the points."""
        object.__setattr__(self, 'lower', self.points.min(axis=0))
        object.__setattr__(self, 'upper', self.points.max(axis=0))

    def __len__(self):
        """Return the number of samples."""
        return len(self.points)

    def describe(self):
        """Return the sample count and the bounding box as one line, in meters."""
        box = ', '.join(f'{axis} [{lo:.3f}, {hi:.3f}]'
                        for axis, lo, hi in zip('xyz', self.lower, self.upper))
        return f'{len(self)} samples; bounding box (m): {box}'


def sample_workspace(robot, samples=DEFAULT_SAMPLES, rng=None, cancelled=None, keep=None):
    """
    Return the Workspace of ``samples`` configurations drawn uniformly inside the limits.

    ``rng`` is a numpy Generator (a fresh one when None). The poses are computed SLICE
    configurations at a time; ``cancelled``, when given, is asked before each slice and
    a True answer abandons the work: the result is then None. ``keep``, when given, maps
    an N x dof array to which rows count (collision-free ones, say): the others are left
    out, and the workspace has fewer samples (at least one: the home configuration's tool
    position when none counts). ValueError unless samples >= 1.
    """
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f'workspace samples must be a whole number >= 1, got {samples!r}')
    rng = np.random.default_rng() if rng is None else rng
    samples = int(samples)
    points = np.empty((samples, 3))
    kept = np.ones(samples, dtype=bool)
    for start in range(0, samples, SLICE):
        if cancelled is not None and cancelled():
            return None
        count = min(SLICE, samples - start)
        configurations = rng.uniform(robot.lower, robot.upper, size=(count, robot.dof))
        points[start:start + count] = robot.fk_batch(configurations)[:, :3, 3]
        if keep is not None:
            kept[start:start + count] = keep(configurations)
    if keep is not None:
        points = points[kept] if kept.any() else robot.fk(robot.home)[None, :3, 3]
    return Workspace(points)


def height_colours(z):
    """
    Return one (r, g, b, a) row per height in ``z``: blue at the lowest, green, red at the top.

    A flat cloud (all heights equal) is green throughout.
    """
    z = np.asarray(z, dtype=float)
    span = z.max() - z.min() if len(z) else 0.0
    t = (z - z.min()) / span if span > 0 else np.full(len(z), 0.5)
    lower_half = 2.0 * t[:, None]  # each in [0, 1] where np.where takes it
    upper_half = lower_half - 1.0
    return np.where(t[:, None] <= 0.5,
                    LOW_COLOUR + lower_half * (MID_COLOUR - LOW_COLOUR),
                    MID_COLOUR + upper_half * (HIGH_COLOUR - MID_COLOUR))


def workspace_spec(workspace, size):
    """Return the workspace as one POINTS MarkerSpec (ns 'workspace'), dot size from ``size``."""
    dot = 0.008 * size
    return MarkerSpec('workspace', 0, 'POINTS', IDENTITY, (dot, dot, dot), tuple(MID_COLOUR),
                      workspace.points, colors=height_colours(workspace.points[:, 2]))


__all__ = ['DEFAULT_SAMPLES', 'Workspace', 'height_colours', 'sample_workspace',
           'workspace_spec']

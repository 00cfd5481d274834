"""
Inverse kinematics of dh_robot_sim beside Corke's Robotics Toolbox ``ikine_LM``, same run.

    python bench/ik.py [targets per robot]
    PYTHONPATH=. /path/to/rtb-venv/bin/python bench/ik.py     # with the toolbox's figures

Random reachable poses (fk of configurations uniform inside the limits) of the Puma 560,
example3 (UR5) and random 6R arms (a new arm every 10 targets). Each target is solved by
both, alternating which goes first. A solution counts when it is inside the limits and its
pose is exact: position and orientation errors below 1e-9 ("success" is each solver's own
verdict; the toolbox's default tolerance is 1e-6). Times are per solve: ours is an
IkSolver per robot, its table of IK starts sampled once before the robot's first timed solve
(as the node samples it when it installs a robot), so no time includes it.
"""

import math
import statistics
import sys
import time

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.ik import IkSolver
import numpy as np

EXACT = 1e-9


def random_6r(rng):
    """Return a generic 6R arm: a, d uniform in [0, 0.5] m, alpha uniform, full turns."""
    return Robot(['revolute'] * 6, [0.0] * 6, rng.uniform(0.0, 0.5, 6).tolist(),
                 rng.uniform(0.0, 0.5, 6).tolist(), rng.uniform(-math.pi, math.pi, 6).tolist(),
                 [-math.pi] * 6, [math.pi] * 6)


def errors(robot, q, target):
    """Return (position error m, orientation error rad) of fk(q) against ``target``."""
    reached = robot.fk(q)
    relative = target[:3, :3].T @ reached[:3, :3]
    sine = 0.5 * np.linalg.norm([relative[2, 1] - relative[1, 2], relative[0, 2] - relative[2, 0],
                                 relative[1, 0] - relative[0, 1]])
    angle = math.atan2(sine, 0.5 * (np.trace(relative) - 1.0))
    return float(np.linalg.norm(reached[:3, 3] - target[:3, 3])), angle


def good(robot, q, target):
    """Return whether ``q`` is inside the limits and reaches ``target`` exactly."""
    inside = np.all(q >= robot.lower - 1e-12) and np.all(q <= robot.upper + 1e-12)
    return bool(inside and max(errors(robot, q, target)) < EXACT)


def toolbox_twin(robot, rtb):
    """Return Corke's DHRobot with ``robot``'s standard D-H table (all revolute) and limits."""
    links = [rtb.RevoluteDH(d=d, a=a, alpha=alpha, qlim=[lo, hi])
             for d, a, alpha, lo, hi in zip(robot.d, robot.a, robot.alpha, robot.lower,
                                            robot.upper)]
    twin = rtb.DHRobot(links)
    q = robot.random(np.random.default_rng(1))
    assert np.allclose(twin.fkine(q).A, robot.fk(q), atol=1e-9), 'the twin disagrees'
    return twin


def _outcome(solution):
    """Return (q, the solver's own success flag) of an IKResult or a toolbox IKSolution."""
    return np.asarray(solution.q, dtype=float), bool(solution.success)


def cases(count, rng):
    """Yield (label, robot, target) for every benchmark target."""
    for name in ('puma560', 'example3'):
        robot = load_preset(name)
        for _ in range(count):
            yield name, robot, robot.fk(robot.random(rng))
    robot = None
    for k in range(count):
        if k % 10 == 0:
            robot = random_6r(rng)
        yield 'random 6R', robot, robot.fk(robot.random(rng))


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    try:
        import roboticstoolbox as rtb
        from spatialmath import SE3
    except ImportError:
        rtb = None
        print('roboticstoolbox-python not installed: our figures only')
    rng = np.random.default_rng(2026)
    results = {}
    twins = {}
    solver = None
    for k, (label, robot, target) in enumerate(cases(count, rng)):
        row = results.setdefault(label, {'ours': [], 'toolbox': []})
        if solver is None or solver.robot is not robot:
            solver = IkSolver(robot)
            solver.prepare()
        solvers = [('ours', lambda: _outcome(solver.solve(target)))]
        if rtb is not None:
            if id(robot) not in twins:
                twins = {id(robot): toolbox_twin(robot, rtb)}
            twin, goal = twins[id(robot)], SE3(target, check=False)
            solvers.append(('toolbox', lambda: _outcome(twin.ikine_LM(goal, joint_limits=True))))
        for name, solve in (solvers if k % 2 == 0 else solvers[::-1]):
            start = time.perf_counter()
            q, claimed = solve()
            row[name].append((time.perf_counter() - start, good(robot, q, target), claimed))
    print(f'{count} random reachable poses per robot; exact = inside the limits, pose error '
          f'< {EXACT:g}')
    for label, row in results.items():
        line = [f'{label:>10}:']
        for name in ('ours', 'toolbox'):
            if row[name]:
                times = [t for t, _, _ in row[name]]
                exact = sum(ok for _, ok, _ in row[name]) / len(row[name])
                claimed = sum(c for _, _, c in row[name]) / len(row[name])
                line.append(f'{name} {100 * claimed:5.1f}% success, {100 * exact:5.1f}% exact, '
                            'median '
                            f'{statistics.median(times) * 1e3:6.2f} ms, p90 '
                            f'{np.percentile(times, 90) * 1e3:6.2f} ms')
        if row['toolbox']:
            ratio = (statistics.median(t for t, _, _ in row['toolbox'])
                     / statistics.median(t for t, _, _ in row['ours']))
            line.append(f'ours {ratio:.1f}x faster (goal >= 3x)')
        print(' | '.join(line))


if __name__ == '__main__':
    main()

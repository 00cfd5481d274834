"""
Inverse kinematics of dh_robot_sim beside Corke's Robotics Toolbox ``ikine_LM``, same run.

    python bench/ik.py [targets per robot] [configurations per arm for completeness]

(the toolbox is a test extra of the venv; without it, our figures only)

Random reachable poses (fk of configurations uniform inside the limits) of the Puma 560,
example3 (UR5) and random 6R arms (a new arm every 10 targets). Each target is solved by
both, alternating which goes first. A solution counts when it is inside the limits and its
pose is exact: position and orientation errors below 1e-9 ("success" is each solver's own
verdict; the toolbox's default tolerance is 1e-6). Times are per solve: ours is an
IkSolver per robot, its table of IK starts sampled once before the robot's first timed solve
(as the node samples it when it installs a robot), so no time includes it.

Then the closed form (ik_closed_form), on the arms it covers: ``ik_all`` (every solution
inside the limits, as an N x 6 array) and ``ik`` from a first guess (the nearest solution)
beside today's search (``IkSolver.solve`` without a guess), ``ikine_LM`` and, for the Puma
560, ``ikine_a`` over its eight configurations, all in the same run; then completeness:
for random configurations q of each covered preset (10,000 by default), how many
``ik_all(fk(q))`` holds to 1e-9 up to whole turns, and the worst pose error of any solution.
"""

import math
import statistics
import sys
import time

from dh_robot_sim import load_preset, Robot
from dh_robot_sim.ik import IkSolver
from dh_robot_sim.ik_closed_form import closed_form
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


COVERED = ('puma560', 'puma560_modified', 'stanford', 'example3', 'ur3e', 'ur5e', 'ur10e',
           'ur16e', 'ur3', 'ur5', 'ur10')


def _median_us(function, targets, repeat=3):
    """Return the median over ``targets`` of the best of ``repeat`` calls (us)."""
    times = []
    for target in targets:
        best = math.inf
        for _ in range(repeat):
            start = time.perf_counter()
            function(target)
            best = min(best, time.perf_counter() - start)
        times.append(best)
    return statistics.median(times) * 1e6


def closed_form_speed(count, rtb):
    """Print the closed form's times beside today's ik and the toolbox's, per arm."""
    print(f'closed form: {count} random reachable poses per arm, median of the best of 3 (us)')
    rng = np.random.default_rng(33)
    for name in ('puma560', 'stanford', 'ur5e'):
        robot = load_preset(name)
        closed_form(robot)
        solver = IkSolver(robot)
        solver.prepare()
        qs = rng.uniform(robot.lower, robot.upper, (count, 6))
        targets = [robot.fk(q) for q in qs]
        guesses = {id(t): q + 0.05 for t, q in zip(targets, qs)}
        figures = {'ik_all': _median_us(lambda t: robot.ik_all(t).q, targets),
                   'ik(q0)': _median_us(lambda t: solver.solve(t, q0=guesses[id(t)]), targets),
                   'search': _median_us(solver.solve, targets, repeat=1)}
        if rtb is not None and name != 'stanford':
            from spatialmath import SE3
            twin = toolbox_twin(robot, rtb)
            figures['ikine_LM'] = _median_us(
                lambda t: twin.ikine_LM(SE3(t, check=False), joint_limits=True), targets,
                repeat=1)
        if rtb is not None and name == 'puma560':
            puma = rtb.models.DH.Puma560()
            height = puma.links[0].d
            configs = ('lun', 'luf', 'ldn', 'ldf', 'run', 'ruf', 'rdn', 'rdf')

            def analytic(t):
                shifted = t.copy()
                shifted[2, 3] += height
                for config in configs:
                    puma.ikine_a(shifted, config=config)
            figures['ikine_a x8'] = _median_us(analytic, targets, repeat=1)
        line = ', '.join(f'{k} {v:.1f}' for k, v in figures.items())
        ratios = ', '.join(f'{k} / ik_all {v / figures["ik_all"]:.1f}x'
                           for k, v in figures.items() if k not in ('ik_all', 'ik(q0)'))
        print(f'{name:>10}: {line} | {ratios}')


def completeness(count):
    """Print, per covered preset, how many of ``count`` configurations ik_all finds again."""
    print(f'completeness: {count} random configurations per arm, found to 1e-9 up to whole '
          'turns; worst pose error of any solution')
    for name in COVERED:
        robot = load_preset(name)
        qs = np.random.default_rng(10).uniform(robot.lower, robot.upper, (count, 6))
        found, worst, rows = 0, 0.0, 0
        for q, target in zip(qs, robot.fk_batch(qs)):
            solutions = robot.ik_all(target)
            gaps = np.where(robot.is_revolute,
                            np.mod(solutions.q - q + math.pi, 2 * math.pi) - math.pi,
                            solutions.q - q)
            found += bool(len(solutions)) and np.abs(gaps).max(axis=1).min() <= 1e-9
            reached = robot.fk_batch(solutions.q)
            rows += len(solutions)
            if len(solutions):
                worst = max(worst, float(np.abs(reached[:, :3, 3] - target[:3, 3]).max()),
                            float(np.abs(reached[:, :3, :3] - target[:3, :3]).max()))
        print(f'{name:>17}: {found}/{count} found, worst error {worst:.1e}, '
              f'{rows / count:.1f} solutions a pose inside the limits')


if __name__ == '__main__':
    main()
    try:
        import roboticstoolbox
    except ImportError:
        roboticstoolbox = None
    closed_form_speed(int(sys.argv[1]) if len(sys.argv) > 1 else 200, roboticstoolbox)
    completeness(int(sys.argv[2]) if len(sys.argv) > 2 else 10_000)

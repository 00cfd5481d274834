"""
The collision checks: one configuration against coal, batches, and the command path.

    python bench/collision.py [configurations] [rounds]

1. One configuration of the Puma 560 (its self pairs, the floor and 10 obstacles: 4 boxes,
   3 spheres, 3 cylinders): dh_robot_sim's checker against coal (the oracle of
   test_collision.py) on the same capsules and solids, coal's capsules posed anew for each
   configuration as a caller must. The two take turns, one configuration at a time, on the
   same configurations, each call timed alone (the fastest of REPEATS in a row), so that a
   busy machine slows both alike. Goal: 1.5x as fast as coal. Then how far apart their
   figures are where a pair overlaps (coal's tolerances are its defaults: its EPA stops up
   to about 1e-6 m short). The same without the cylinders (whose few angles of a rim are
   searched, not closed-form).
2. Batches: configurations checked per second in one call, the fastest of REPEATS (the
   workspace's self-collision filter of the UR5, and the Puma's full check).
3. The command path: command -> pose latency of three dh_sim_node processes of the Puma,
   collision_check off, warn and stop, the last two with the same 10 obstacles 5 m away
   (nothing is stopped; each move is found clear of them by more than it travels, as most
   moves in a cell are), in alternating rounds of a 100 Hz stream of small steps, as a
   teleoperator or a planner sends. Goal: median <= 1.2x off.
"""

import math
import sys
import time

import coal
import harness
import latency
import numpy as np

from dh_robot_sim import load_preset  # noqa: I100 - after harness (sets the domain)
from dh_robot_sim.bodies import BodyModel, frame_along
from dh_robot_sim.collision import BOX, CollisionChecker, CYLINDER, Obstacle, SPHERE
from dh_robot_sim.kinematics import quaternion_to_matrix
from dh_robot_sim.ros.conversions import fill_pose
from dh_robot_sim.ros.qos import OBSTACLES
from visualization_msgs.msg import Marker, MarkerArray

PUMA = load_preset('puma560')
STREAM_STEP = 0.01  # rad per joint per command of the stream
# calls of one configuration in a row, the fastest counted: a busy machine's interruptions
# fall out of the figures, and what each call costs stays in them
REPEATS = 3
GAP = 0.01  # s between commands: 100 Hz


def cell(rng, offset=0.0, shapes=(BOX,) * 4 + (SPHERE,) * 3 + (CYLINDER,) * 3):
    """Return 10 obstacles around the Puma, moved ``offset`` m along x."""
    obstacles = []
    for k, shape in enumerate(shapes):
        pose = np.eye(4)
        pose[:3, :3] = quaternion_to_matrix(rng.normal(size=4))
        pose[:3, 3] = rng.uniform(-0.7, 0.7, 3) + [offset, 0.0, 0.0]
        size = rng.uniform(0.05, 0.3, 3)
        if shape == SPHERE:
            size[:] = size[0]
        elif shape == CYLINDER:
            size[1] = size[0]
        obstacles.append(Obstacle(f'cell/{k}', shape, pose, tuple(size)))
    return obstacles


class CoalScene:
    """The same capsules, floor and obstacles in coal, checked pair by pair."""

    def __init__(self, checker):
        self.checker = checker
        self.pairs = checker.pairs  # named once, not at each configuration
        model = checker.model
        self.capsules = [coal.Capsule(c.radius, c.length) for c in model.capsules]
        self.request = coal.DistanceRequest()
        self.result = coal.DistanceResult()
        self.floor = (coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0), coal.Transform3s())
        self.solids = {}
        for o in checker.obstacles:
            x, y, z = o.size
            geometry = {BOX: lambda: coal.Box(x, y, z), SPHERE: lambda: coal.Sphere(x / 2),
                        CYLINDER: lambda: coal.Cylinder(x / 2, z)}[o.shape]()
            self.solids[f'obstacle {o.label}'] = (
                geometry, coal.Transform3s(o.pose[:3, :3], o.pose[:3, 3]))

    def distances(self, frames, fresh=False):
        """
        Return the signed distance of every pair of the checker, posing the capsules.

        Into one DistanceResult, as timed; it keeps some of what an earlier pair left, and
        a cylinder 1.1 m away was then found 1.2 cm deep. ``fresh``: a new one for each.
        """
        segments = self.checker.model.segments(frames)
        poses = [coal.Transform3s(frame[:3, :3], frame[:3, 3])
                 for frame in (frame_along(start, end) for start, end in segments)]
        out = []
        for _, second, bodies in self.pairs:
            first = (self.capsules[bodies[0]], poses[bodies[0]])
            other = ((self.capsules[bodies[1]], poses[bodies[1]]) if len(bodies) == 2
                     else self.floor if second == 'the floor' else self.solids[second])
            out.append(coal.distance(*first, *other, self.request,
                                     coal.DistanceResult() if fresh else self.result))
        return out


def per_configuration(checker, configurations):
    """
    Return (ours, coal's) seconds per configuration, and their largest gap where one overlaps.

    Checked one configuration at a time, the two in turns, each first every other time, and
    each REPEATS times in a row, its fastest call counted; the gap (m) over the pairs either
    finds overlapping, coal's found anew (CoalScene.distances).
    """
    scene = CoalScene(checker)
    frames = [PUMA.frames(q) for q in configurations]
    runs = (checker.distances, scene.distances)
    spent, ours = [0.0, 0.0], []
    for k, f in enumerate(frames):
        for which in ((0, 1) if k % 2 == 0 else (1, 0)):
            fastest = math.inf
            for _ in range(REPEATS):
                start = time.perf_counter()
                distances = runs[which](f)
                fastest = min(fastest, time.perf_counter() - start)
            spent[which] += fastest
            if which == 0:
                ours.append(distances)
    ours = np.array(ours)
    theirs = np.array([scene.distances(f, fresh=True) for f in frames])
    overlapping = (ours < 0.0) | (theirs < 0.0)
    gap = float(np.max(np.abs(ours - theirs)[overlapping], initial=0.0))
    return spent[0] / len(frames), spent[1] / len(frames), gap


def batch_rate(checker, robot, count, rng):
    """Return configurations checked per second in one call of ``count``, the fastest of 3."""
    configurations = np.array([robot.random(rng) for _ in range(count)])
    fastest = math.inf
    for _ in range(REPEATS):
        start = time.perf_counter()
        checker.smallest_distances(robot.frames_batch(configurations))
        fastest = min(fastest, time.perf_counter() - start)
    return count / fastest


def markers_of(obstacles):
    """Return the obstacles as a MarkerArray in world."""
    markers = []
    for k, o in enumerate(obstacles):
        marker = Marker(type={BOX: Marker.CUBE, SPHERE: Marker.SPHERE,
                              CYLINDER: Marker.CYLINDER}[o.shape], action=Marker.ADD,
                        ns='cell', id=k)
        marker.header.frame_id = 'world'
        fill_pose(marker.pose, o.pose)
        marker.scale.x, marker.scale.y, marker.scale.z = o.size
        markers.append(marker)
    return MarkerArray(markers=markers)


def stream(rng, count):
    """Return ``count`` configurations of a smooth walk inside the Puma's limits."""
    q = PUMA.home.copy()
    walk = []
    direction = rng.choice([-1.0, 1.0], size=6)
    for _ in range(count):
        ahead = q + STREAM_STEP * direction
        outside = (ahead < PUMA.lower) | (ahead > PUMA.upper)
        direction[outside] *= -1.0
        q = np.clip(q + STREAM_STEP * direction, PUMA.lower, PUMA.upper)
        walk.append(q.copy())
    return np.array(walk)


def command_path(rounds, rng):
    """Return {mode: Target} after alternating rounds of the stream on off and stop nodes."""
    nodes = {mode: harness.Process.simulator('-r', f'__ns:=/{mode}', '-p', 'preset:=puma560',
                                             '-p', f'collision_check:={mode}')
             for mode in ('off', 'warn', 'stop')}
    driver = harness.Driver('collision_driver')
    far = markers_of(cell(np.random.default_rng(3), offset=5.0))  # checked, never reached
    try:
        targets = {mode: latency.Target(driver, f'/{mode}', lambda q: PUMA.fk(q)[:3, 3])
                   for mode in ('off', 'warn', 'stop')}
        publishers = [driver.node.create_publisher(MarkerArray, f'/{mode}/obstacles',
                                                   OBSTACLES) for mode in targets]
        for publisher in publishers:
            publisher.publish(far)
        for target in targets.values():
            if not driver.spin_until(lambda: target.commands.get_subscription_count() > 0, 30):
                harness.fail('a node under test never subscribed')
        driver.spin_until(lambda: False, 1.0)  # the obstacles arrive
        latency.GAP = GAP
        walk = stream(rng, 200)
        latency.alternating_rounds(driver, list(targets.values()), rounds,
                                   lambda k: walk if k % 2 == 0 else walk[::-1],
                                   lambda: walk[:50])
    finally:
        driver.close()
        for process in nodes.values():
            process.stop()
    return targets


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    rng = np.random.default_rng(11)
    model = BodyModel(PUMA)
    configurations = [PUMA.random(rng) for _ in range(count)]
    print(f'1. one configuration of the Puma 560 ({len(model)} capsules), {count} configurations')
    for name, shapes in (('floor + 4 boxes, 3 spheres, 3 cylinders', None),
                         ('floor + 5 boxes, 5 spheres', (BOX,) * 5 + (SPHERE,) * 5)):
        obstacles = cell(np.random.default_rng(5)) if shapes is None else cell(
            np.random.default_rng(5), shapes=shapes)
        checker = CollisionChecker(model, floor=True, obstacles=obstacles)
        ours, theirs, gap = per_configuration(checker, configurations)
        print(f'   {name} ({checker.pair_count} pairs): dh_robot_sim {1e6 * ours:7.1f} us, '
              f'coal {1e6 * theirs:7.1f} us: {theirs / ours:.2f}x as fast as coal '
              f"(goal >= 1.5); overlapping pairs within {gap:.1e} m of coal's")
    print('2. batches, one call')
    ur5 = load_preset('ur5')
    self_only = CollisionChecker(BodyModel(ur5))
    print(f'   the UR5 against itself ({self_only.pair_count} pairs, the workspace filter): '
          f'{batch_rate(self_only, ur5, 20000, rng):,.0f} configurations/s')
    full = CollisionChecker(model, floor=True, obstacles=cell(np.random.default_rng(5)))
    print(f'   the Puma, floor and 10 obstacles ({full.pair_count} pairs): '
          f'{batch_rate(full, PUMA, 2000, rng):,.0f} configurations/s')
    targets = command_path(rounds, rng)
    print(f'3. command -> pose latency, {rounds} alternating rounds of a 100 Hz stream '
          f'({STREAM_STEP} rad steps), 10 obstacles 5 m away')
    figures = latency.report_latencies(targets, lambda mode: f'   collision_check {mode:>4}')
    for mode in ('warn', 'stop'):
        print(f'   {mode} / off: median {figures[mode][0] / figures["off"][0]:.2f}x, '
              f'p99 {figures[mode][2] / figures["off"][2]:.2f}x (goal: median <= 1.2x)')


if __name__ == '__main__':
    main()

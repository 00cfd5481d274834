"""
Command-to-pose latency across processes: dh_sim_node against a bare rclpy node, same run.

    python bench/latency.py [rounds] [commands per round]

Three processes: this driver, dh_sim_node (puma560, markers on with every frame drawn, and
subscribed to as RViz would) under /sim, and a bare rclpy node under /bare that turns each
JointState into a PoseStamped and does nothing else. The driver sends one command, times the
arrival of the pose it produces, then sends the next; rounds alternate between the two nodes
(and which goes first), so both see the same machine load. Goal: median at most 1.5x the
bare node's (aim 1.2x), p99 at most 2x, nothing lost.
"""

import sys
import time

from geometry_msgs.msg import PoseStamped
import harness
import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

PUMA_LOWER = np.radians([-160.0, -45.0, -225.0, -110.0, -100.0, -266.0])
PUMA_UPPER = np.radians([160.0, 225.0, 45.0, 170.0, 100.0, 266.0])
TIMEOUT = 1.0
GAP = 0.005


def bare_node(node):
    """Make ``node`` the baseline: each joint_commands JointState becomes one pose."""
    poses = node.create_publisher(PoseStamped, 'end_effector_pose', 10)

    def on_command(message):
        pose = PoseStamped()
        pose.header.stamp = node.get_clock().now().to_msg()
        pose.header.frame_id = 'world'
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = message.position[:3]
        pose.pose.orientation.w = 1.0
        poses.publish(pose)

    node.create_subscription(JointState, 'joint_commands', on_command, 10)


class Target:
    """One node under test: where to send, what pose to expect, the latencies measured."""

    def __init__(self, driver, namespace, expected_position):
        self.commands = driver.node.create_publisher(JointState, f'{namespace}/joint_commands',
                                                     10)
        self.expected_position = expected_position
        self.latencies = []
        self.lost = 0
        self.waiting = None
        driver.node.create_subscription(PoseStamped, f'{namespace}/end_effector_pose',
                                        self.on_pose, 10)

    def on_pose(self, message):
        """Record the latency when the pose awaited arrives."""
        if self.waiting is None:
            return
        expected, sent = self.waiting
        p = message.pose.position
        if abs(p.x - expected[0]) < 1e-9 and abs(p.y - expected[1]) < 1e-9 \
                and abs(p.z - expected[2]) < 1e-9:
            self.latencies.append(time.perf_counter() - sent)
            self.waiting = None


def run_round(driver, target, configurations):
    """Send each configuration in turn, waiting for its pose; count the ones that never came."""
    for q in configurations:
        message = JointState(name=[f'joint{i}' for i in range(1, 7)], position=q.tolist())
        target.waiting = (target.expected_position(q), time.perf_counter())
        target.commands.publish(message)
        if not driver.spin_until(lambda: target.waiting is None, TIMEOUT):
            target.lost += 1
            target.waiting = None
        pause = time.monotonic() + GAP
        driver.spin_until(lambda: time.monotonic() > pause, 1.0)


def alternating_rounds(driver, targets, rounds, steps, warm_up):
    """
    Run ``rounds`` rounds of each of ``targets`` in turn, the order reversed every other one.

    ``steps(k)`` gives the configurations of round k, ``warm_up()`` those of a first
    round whose latencies are dropped: the two see the same machine, in the same run.
    """
    for target in targets:
        run_round(driver, target, warm_up())
        target.latencies.clear()
    for k in range(rounds):
        for target in (targets if k % 2 == 0 else targets[::-1]):
            run_round(driver, target, steps(k))


def report_latencies(targets, label):
    """
    Print each target's latency percentiles and counts; return {key: percentiles (s)}.

    ``targets``: {key: Target}; ``label(key)`` is printed first on its line.
    """
    figures = {}
    for key, target in targets.items():
        figures[key] = harness.percentiles(target.latencies)
        median, p90, p99, worst = (v * 1e3 for v in figures[key])
        print(f'{label(key)}: median {median:6.3f} ms, p90 {p90:6.3f}, p99 {p99:6.3f}, '
              f'max {worst:6.3f}; {len(target.latencies)} received, {target.lost} lost')
    return figures


def main():
    if '--bare' in sys.argv:
        return harness.spin_node('bare_pose_node', bare_node)
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    per_round = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    from dh_robot_sim import load_preset
    puma = load_preset('puma560')
    simulator = harness.Process.simulator('-r', '__ns:=/sim', '-p', 'preset:=puma560',
                                          '-p', 'show_frames:=true')
    bare = harness.Process([sys.executable, __file__, '--bare', '--ros-args',
                            '-r', '__ns:=/bare'])
    driver = harness.Driver('latency_driver')
    try:
        targets = {'dh_sim_node': Target(driver, '/sim', lambda q: puma.fk(q)[:3, 3]),
                   'bare node': Target(driver, '/bare', lambda q: q[:3])}
        # an RViz stand-in: with a subscriber the node builds and sends every marker update
        watched = []
        driver.node.create_subscription(
            MarkerArray, '/sim/robot_markers', lambda m: watched.append(len(m.markers)),
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        for target in targets.values():
            if not driver.spin_until(lambda: target.commands.get_subscription_count() > 0, 30):
                harness.fail('a node under test never subscribed')
        rng = np.random.default_rng(7)
        alternating_rounds(driver, list(targets.values()), rounds,
                           lambda k: rng.uniform(PUMA_LOWER, PUMA_UPPER, (per_round, 6)),
                           lambda: rng.uniform(PUMA_LOWER, PUMA_UPPER, (20, 6)))
    finally:
        driver.close()
        for process in (simulator, bare):
            process.stop()
    print(f'command -> pose latency, {rounds} alternating rounds of {per_round} commands, '
          f'puma560 with markers and frames on ({len(watched)} marker arrays received)')
    figures = report_latencies(targets, lambda name: f'{name:>12}')
    sim, bare_figures = figures['dh_sim_node'], figures['bare node']
    print(f'ratio median {sim[0] / bare_figures[0]:.2f}x (goal <= 1.5x, aim 1.2x), '
          f'p99 {sim[2] / bare_figures[2]:.2f}x (goal <= 2x), '
          f"lost {targets['dh_sim_node'].lost} (goal 0)")


if __name__ == '__main__':
    main()

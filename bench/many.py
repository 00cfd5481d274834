"""
Many robots: namespaced dh_sim_nodes in one graph, each commanded at 100 Hz; a check.

    python bench/many.py [robots] [seconds] [rate Hz]     (default 10 30 100)
    python bench/many.py --short                          (CI: 3 robots, 5 s)

Robot k (under /robot<k>) is commanded with joint2 = 0.1 k and joint1 = the command number
times 1e-4, so every command is distinct and says whom it was for. Passes when every
robot reports every command it was sent (none lost) and never a joint2 of another robot
(no cross-talk). Prints the command-to-state latency per robot.
"""

import sys
import time

import harness
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState


def main():
    arguments = [a for a in sys.argv[1:] if a != '--short']
    defaults = ['3', '5', '100'] if '--short' in sys.argv else ['10', '30', '100']
    robots, seconds, rate = (float(a) for a in (arguments + defaults[len(arguments):])[:3])
    robots = int(robots)
    presets = ('puma560', 'stanford', 'puma560_modified')  # all name joints joint1..joint6
    simulators = [harness.Process.simulator('-r', f'__ns:=/robot{k}', '-p',
                                            f'preset:={presets[k % len(presets)]}')
                  for k in range(robots)]
    driver = harness.Driver('many_driver')
    sent = [{} for _ in range(robots)]
    received = [{} for _ in range(robots)]
    strangers = [0] * robots
    try:
        publishers = []
        for k in range(robots):
            publishers.append(driver.node.create_publisher(JointState,
                                                           f'/robot{k}/joint_commands', 10))

            def on_state(message, k=k):
                tick = round(message.position[0] * 1e4)
                if tick == 0 and abs(message.position[1] - 0.1 * k) < 1e-12:
                    received[k]['warm'] = True
                if abs(message.position[1] - 0.1 * k) > 1e-12 and tick:
                    strangers[k] += 1
                received[k].setdefault(tick, time.perf_counter())

            driver.node.create_subscription(
                JointState, f'/robot{k}/joint_states', on_state,
                QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        if not driver.spin_until(lambda: all(p.get_subscription_count() for p in publishers),
                                 60):
            harness.fail('not every dh_sim_node subscribed')
        # warm-up: each robot answers a command (tick 0) before the counted ones begin
        for k, publisher in enumerate(publishers):
            for _ in range(30):
                publisher.publish(JointState(name=['joint1', 'joint2'], position=[0.0, 0.1 * k]))
                if driver.spin_until(lambda: 'warm' in received[k], 1.0):
                    break
            else:
                harness.fail(f'/robot{k} never answered a command')
        for r in received:
            r.clear()
        ticks = int(seconds * rate)
        start = time.perf_counter()
        for tick in range(1, ticks + 1):
            while time.perf_counter() < start + tick / rate:
                driver.executor.spin_once(timeout_sec=0.0005)
            for k, publisher in enumerate(publishers):
                sent[k][tick] = time.perf_counter()
                publisher.publish(JointState(name=['joint1', 'joint2'],
                                             position=[tick * 1e-4, 0.1 * k]))
        driver.spin_until(lambda: all(ticks in r for r in received), 5.0)
        alive = [s.alive() for s in simulators]
    finally:
        driver.close()
        exits = [s.stop()[0] for s in simulators]
    print(f'{robots} namespaced robots, each commanded at {rate:g} Hz for {seconds:g} s')
    lost_total = 0
    for k in range(robots):
        lost = [t for t in sent[k] if t not in received[k]]
        lost_total += len(lost)
        latencies = [received[k][t] - sent[k][t] for t in sent[k] if t in received[k]]
        median, p90, p99, worst = harness.percentiles(latencies) if latencies else (0, 0, 0, 0)
        print(f'/robot{k} ({presets[k % len(presets)]}): {len(latencies)} of {len(sent[k])} '
              f'commands seen, latency median {median * 1e3:.2f} ms, p99 {p99 * 1e3:.2f} ms, '
              f'max {worst * 1e3:.2f} ms; foreign states {strangers[k]}')
    if not all(alive) or any(code != 0 for code in exits):
        harness.fail(f'a robot did not stay up: alive {alive}, exit codes {exits}')
    if any(strangers):
        harness.fail(f"cross-talk: {sum(strangers)} states carried another robot's command")
    if lost_total:
        harness.fail(f'{lost_total} commands lost')
    print('many robots: passed')


if __name__ == '__main__':
    main()

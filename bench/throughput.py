"""
Throughput: joint commands at 1 kHz for 10 s into one dh_sim_node (puma560, markers on).

    python bench/throughput.py [rate Hz] [seconds]

The node keeps up when there is no growing backlog: the last command is applied within
20 ms of its send, and the lag of the first and the last second are alike. Prints the lag,
how many commands were never seen applied (joint_commands is reliable, depth 100, so a
node that falls 100 commands behind loses the oldest), and the node's CPU time per 1000
commands, net of its idle CPU measured over as long before the run.
"""

import sys
import time

import harness
import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

NAMES = [f'joint{i}' for i in range(1, 7)]


def main():
    rate = float(sys.argv[1]) if len(sys.argv) > 1 else 1000.0
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
    count = int(rate * seconds)
    simulator = harness.Process.simulator('-r', '__ns:=/throughput', '-p', 'preset:=puma560')
    driver = harness.Driver('throughput_driver')
    applied = {}
    try:
        commands = driver.node.create_publisher(JointState, '/throughput/joint_commands', 10)

        def on_state(message):
            applied.setdefault(round(message.position[0] * 1e6), time.perf_counter())

        driver.node.create_subscription(JointState, '/throughput/joint_states', on_state,
                                        QoSProfile(depth=1000,
                                                   reliability=ReliabilityPolicy.RELIABLE))
        if not driver.spin_until(lambda: commands.get_subscription_count() > 0 and applied, 30):
            harness.fail('dh_sim_node never came up')
        idle_start = simulator.cpu_seconds()
        driver.spin_until(lambda: False, seconds)
        idle = simulator.cpu_seconds() - idle_start
        # command k sets joint1 to (k + 1) microradians: every value distinct and in limits
        sent = np.empty(count)
        busy_start = simulator.cpu_seconds()
        start = time.perf_counter()
        for k in range(count):
            while time.perf_counter() < start + k / rate:
                driver.executor.spin_once(timeout_sec=0.0)
            sent[k] = time.perf_counter()
            commands.publish(JointState(name=NAMES[:1], position=[(k + 1) * 1e-6]))
        last = count
        driver.spin_until(lambda: last in applied, 5.0)
        busy = simulator.cpu_seconds() - busy_start
        driver.spin_until(lambda: False, 0.5)
    finally:
        driver.close()
        code, err = simulator.stop()
    lags = np.array([applied[k + 1] - sent[k] if k + 1 in applied else np.nan
                     for k in range(count)])
    seen = ~np.isnan(lags)
    window = int(rate)
    first, final = lags[:window][seen[:window]], lags[-window:][seen[-window:]]
    print(f'{count} commands at {rate:g} Hz for {seconds:g} s into dh_sim_node (puma560, '
          'markers on)')
    if last in applied:
        print(f'last command applied {1e3 * lags[-1]:.2f} ms after its send (goal <= 20 ms)')
    else:
        print('last command never applied (goal: within 20 ms)')
    for label, values in (('first second', first), ('last second', final)):
        if len(values):
            median, p90, p99, worst = harness.percentiles(values)
            print(f'lag, {label}: median {1e3 * median:.2f} ms, p99 {1e3 * p99:.2f} ms, '
                  f'max {1e3 * worst:.2f} ms')
    print(f'never seen applied: {int(np.sum(~seen))} of {count}')
    print(f'CPU per 1000 commands: {1000 * (busy - idle) / count:.3f} s net of idle '
          f'({1000 * busy / count:.3f} s gross; idle {idle:.2f} s per {seconds:g} s)')
    if code != 0:
        harness.fail(f'dh_sim_node exited with {code}: {err.strip()[-300:]}')


if __name__ == '__main__':
    main()

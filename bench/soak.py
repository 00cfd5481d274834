"""
Soak: many commands, ~/random and ~/set calls against one dh_sim_node; a check, exit 1 on failure.

    python bench/soak.py [commands] [randoms] [sets]      (default 200000 1000 200)
    python bench/soak.py --short                          (CI: 20000 100 20)

After a warm-up (a tenth of each), the node's resident memory is the baseline. Then the
commands stream in as fast as this driver sends them, with the ~/random calls and the ~/set
calls (alternating the preset between puma560 and stanford, both 6 joints) spread among
them. Passes when the node is still up, obeys the last command, and its resident memory
grew by less than 5 MB over the baseline.
"""

import sys
import time

import harness
from rcl_interfaces.msg import Parameter as ParameterMessage, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

NAMES = [f'joint{i}' for i in range(1, 7)]
GROWTH_LIMIT_MB = 5.0


class Soak:
    """The driver's side: commands, services and the last state seen."""

    def __init__(self, driver, namespace):
        node = driver.node
        self.driver = driver
        self.commands = node.create_publisher(JointState, f'{namespace}/joint_commands', 10)
        self.random = node.create_client(Trigger, f'{namespace}/dh_sim_node/random')
        self.set = node.create_client(Trigger, f'{namespace}/dh_sim_node/set')
        self.parameters = node.create_client(SetParameters,
                                             f'{namespace}/dh_sim_node/set_parameters')
        self.states = []
        node.create_subscription(JointState, f'{namespace}/joint_states',
                                 lambda m: self.states.append(list(m.position)), 10)
        self.sent = 0
        self.presets = 0

    def send(self, count):
        """Publish ``count`` commands, each a distinct joint1 value, spinning in between."""
        for _ in range(count):
            self.sent += 1
            value = (self.sent % 100000) * 1e-5
            self.commands.publish(JointState(name=NAMES[:2], position=[value, 0.3]))
            self.driver.executor.spin_once(timeout_sec=0.0)
            if len(self.states) > 1000:
                del self.states[:-1]

    def call_random(self):
        """Call ~/random; return whether it answered with success."""
        response = self.driver.call(self.random, Trigger.Request())
        return response is not None and response.success

    def call_set(self):
        """Switch the preset and call ~/set; return whether both succeeded."""
        self.presets += 1
        value = ParameterValue(type=ParameterType.PARAMETER_STRING,
                               string_value='stanford' if self.presets % 2 else 'puma560')
        request = SetParameters.Request(parameters=[ParameterMessage(name='preset', value=value)])
        answer = self.driver.call(self.parameters, request)
        if answer is None or not answer.results[0].successful:
            return False
        response = self.driver.call(self.set, Trigger.Request())
        return response is not None and response.success

    def run(self, commands, randoms, sets):
        """Interleave the three; return the number of service calls that failed."""
        failures = 0
        total = randoms + sets
        chunk = max(1, commands // max(1, total))
        remaining = commands
        for i in range(total):
            step = min(chunk, remaining)
            self.send(step)
            remaining -= step
            spread_set = (i + 1) * sets // total > i * sets // total
            failures += not (self.call_set() if spread_set else self.call_random())
        self.send(remaining)
        return failures


def main():
    arguments = [a for a in sys.argv[1:] if a != '--short']
    if '--short' in sys.argv:
        commands, randoms, sets = 20000, 100, 20
    else:
        commands, randoms, sets = (int(a) for a in (arguments + ['200000', '1000', '200'])[:3])
    simulator = harness.Process.simulator('-r', '__ns:=/soak', '-p', 'preset:=puma560')
    driver = harness.Driver('soak_driver')
    try:
        soak = Soak(driver, '/soak')
        if not driver.spin_until(lambda: soak.commands.get_subscription_count() > 0, 30):
            harness.fail('dh_sim_node never subscribed')
        start = time.monotonic()
        warm_up_failures = soak.run(commands // 10, randoms // 10, sets // 10)
        driver.spin_until(lambda: False, 1.0)
        baseline = simulator.rss_mb()
        failures = warm_up_failures + soak.run(commands, randoms, sets)
        final_command = [0.123456, -0.5]
        soak.commands.publish(JointState(name=NAMES[:2], position=final_command))
        obeyed = driver.spin_until(
            lambda: soak.states and soak.states[-1][:2] == final_command, 10.0)
        driver.spin_until(lambda: False, 1.0)
        grown = simulator.rss_mb() - baseline
        alive = simulator.alive()
        elapsed = time.monotonic() - start
    finally:
        driver.close()
        code, err = simulator.stop()
    print(f'soak: {soak.sent} commands, {randoms + randoms // 10} ~/random, '
          f'{sets + sets // 10} ~/set in {elapsed:.0f} s; resident memory {baseline:.1f} MB '
          f'after warm-up, grew {grown:+.2f} MB (limit {GROWTH_LIMIT_MB:g} MB); '
          f'failed service calls: {failures}')
    if not alive or code != 0:
        harness.fail(f'dh_sim_node did not stay up (exit {code}): {err.strip()[-300:]}')
    if not obeyed:
        harness.fail('the last command was not obeyed')
    if failures:
        harness.fail(f'{failures} service calls failed')
    if grown >= GROWTH_LIMIT_MB:
        harness.fail(f'resident memory grew by {grown:.2f} MB')
    print('soak: passed')


if __name__ == '__main__':
    main()

"""
Restart: kill -9 a dh_sim_node and start it again with the same parameters; a check.

    python bench/restart.py

The first run is commanded away from home. After SIGKILL and a start with the same
parameters, it must be back at home with the same robot (the same robot_description),
and a subscriber that joins only afterwards must still get the latched robot_markers
(with the whole robot) and robot_description.
"""

import time

import harness
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
PARAMETERS = ('-r', '__ns:=/restart', '-p', 'preset:=stanford',
              '-p', 'base_xyz:=[0.5, -0.25, 0.1]', '-p', 'base_rpy:=[0.0, 0.0, 0.7]')


class Watcher:
    """A driver that joins the graph now: robot_description, robot_markers, joint_states."""

    def __init__(self, name):
        self.driver = harness.Driver(name)
        node = self.driver.node
        self.descriptions, self.markers, self.states = [], [], []
        node.create_subscription(String, '/restart/robot_description',
                                 self.descriptions.append, LATCHED)
        node.create_subscription(MarkerArray, '/restart/robot_markers', self.markers.append,
                                 LATCHED)
        node.create_subscription(JointState, '/restart/joint_states', self.states.append, 10)
        self.commands = node.create_publisher(JointState, '/restart/joint_commands', 10)

    def whole_robot(self):
        """Return whether the markers received so far include the static room and base."""
        names = {m.ns for array in self.markers for m in array.markers}
        return {'room', 'base', 'joints', 'links'} <= names


def main():
    first = harness.Process.simulator(*PARAMETERS)
    second = None
    try:
        watcher = Watcher('restart_first')
        try:
            if not watcher.driver.spin_until(lambda: watcher.descriptions and watcher.states,
                                             30):
                harness.fail('the first run never published its robot')
            before = watcher.descriptions[-1].data
            watcher.commands.publish(JointState(name=['joint1'], position=[0.8]))
            if not watcher.driver.spin_until(lambda: watcher.states[-1].position[0] == 0.8, 10):
                harness.fail('the first run did not move')
        finally:
            watcher.driver.close()
        first.kill9()
        started = time.monotonic()
        second = harness.Process.simulator(*PARAMETERS)
        up = harness.Driver('restart_wait')
        commands = up.node.create_publisher(JointState, '/restart/joint_commands', 10)
        came_up = up.spin_until(lambda: commands.get_subscription_count() > 0, 30)
        up.close()
        if not came_up:
            harness.fail('the second run never came up')
        came_back = time.monotonic() - started
        late = Watcher('restart_late')
        got_all = late.driver.spin_until(
            lambda: late.descriptions and late.states and late.whole_robot(), 10)
        description = late.descriptions[-1].data if late.descriptions else ''
        position = list(late.states[-1].position) if late.states else None
        late.driver.close()
    finally:
        first.kill9()
        code, err = second.stop() if second is not None else (None, '')
    print(f'restart: back in {came_back:.2f} s after kill -9; late joiner got '
          f'robot_description {bool(description)}, the whole robot in robot_markers '
          f'{got_all}, joint_states {position}')
    if not got_all:
        harness.fail('the late joiner did not get the latched description and markers')
    if description != before:
        harness.fail('the robot after the restart is not the same robot')
    from dh_robot_sim import load_preset
    if position != load_preset('stanford').home.tolist():
        harness.fail(f'not at home after the restart: {position}')
    if code != 0:
        harness.fail(f'the second run exited with {code}: {err.strip()[-300:]}')
    print('restart: passed')


if __name__ == '__main__':
    main()

"""
The controller interface and /tf, measured: what they cost the command path, and how goals go.

    python bench/controller.py [rounds] [commands per round]

Two dh_sim_node processes of the Puma 560: /with (the defaults: /tf, the action server and
controller_state) and /without (publish_tf:=false, controller_name:=''). Rounds alternate
between them, as bench/latency.py does, so both see the same load; the figure is the ratio
of their median command -> pose latencies (goal: at most 1.1). Then, on /with:

- the time from a goal's acceptance to the first joint_states that moved;
- the feedback and controller_state rates while a 3 s goal runs (action_monitor_rate 20 Hz,
  sim_rate 100 Hz);
- the largest |error| in the feedback with no speed limit (goal: zero);
- at rest: the controller_state rate while read (update_rate 100 Hz, goal within 2%), and
  the CPU share of each process with nobody reading it (goal: at most 3% of a core more);
- the CPU time TfPublisher.publish takes per state, in this process, against the state's
  own StatePublisher.publish.
"""

import sys
import time

from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTrajectoryControllerState
from dh_robot_sim import load_preset
from geometry_msgs.msg import PoseStamped
import harness
import numpy as np
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

PUMA = load_preset('puma560')
TIMEOUT = 1.0


def latencies(driver, namespace, count):
    """Return how long (s) each of ``count`` commands to ``namespace`` takes to its pose."""
    publisher = driver.node.create_publisher(JointState, f'{namespace}/joint_commands', 10)
    arrived = []
    driver.node.create_subscription(PoseStamped, f'{namespace}/end_effector_pose',
                                    lambda message: arrived.append(time.perf_counter()), 10)
    driver.spin_until(lambda: publisher.get_subscription_count() > 0, 20.0)
    rng = np.random.default_rng(1)
    measured = []
    for _ in range(count):
        q = PUMA.random(rng)
        before = len(arrived)
        sent = time.perf_counter()
        publisher.publish(JointState(name=list(PUMA.joint_names), position=q.tolist()))
        if driver.spin_until(lambda: len(arrived) > before, TIMEOUT):
            measured.append(arrived[before] - sent)
        time.sleep(0.005)
    driver.node.destroy_publisher(publisher)
    return measured


def goal_figures(driver):
    """Run one 3 s goal on /with; return its timings, rates and largest feedback error."""
    client = ActionClient(driver.node, FollowJointTrajectory,
                          '/with/joint_trajectory_controller/follow_joint_trajectory')
    states, controller_states, feedback = [], [], []
    readers = [driver.node.create_subscription(
        JointState, '/with/joint_states', lambda m: states.append((time.perf_counter(), m)),
        100), driver.node.create_subscription(
        JointTrajectoryControllerState, '/with/joint_trajectory_controller/controller_state',
        lambda m: controller_states.append(time.perf_counter()), 100)]
    assert client.wait_for_server(timeout_sec=20.0)
    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = list(PUMA.joint_names)
    target = np.radians([30, -20, 20, 10, 30, 40])
    goal.trajectory.points = [JointTrajectoryPoint(positions=target.tolist(),
                                                   time_from_start=Duration(sec=3))]
    driver.spin_until(lambda: states, 5.0)
    sent = time.perf_counter()
    future = client.send_goal_async(goal, feedback_callback=lambda m: feedback.append(
        (time.perf_counter(), m.feedback)))
    driver.spin_until(future.done, 10.0)
    accepted = time.perf_counter()
    handle = future.result()
    result = handle.get_result_async()
    start = states[-1][1].position
    driver.spin_until(result.done, 15.0)
    moved = next(t for t, m in states if t > sent and list(m.position) != list(start))
    during = [t for t, _ in feedback]
    rate = (len(during) - 1) / (during[-1] - during[0]) if len(during) > 1 else 0.0
    running = [t for t in controller_states if during and during[0] <= t <= during[-1]]
    state_rate = (len(running) - 1) / (running[-1] - running[0]) if len(running) > 1 else 0.0
    error = max(max(map(abs, f.error.positions)) for _, f in feedback)
    for reader in readers:  # at rest, nobody reads them (at_rest)
        driver.node.destroy_subscription(reader)
    client.destroy()
    return (accepted - sent, moved - accepted, rate, state_rate, error,
            result.result().result.error_code)


def at_rest(driver, with_them, without, seconds=10.0):
    """
    Return (controller_state Hz read at rest, CPU share of /with, of /without) at rest.

    The CPU shares (of one core) are measured with nobody reading controller_state.
    """
    stamps = []
    reader = driver.node.create_subscription(
        JointTrajectoryControllerState, '/with/joint_trajectory_controller/controller_state',
        lambda m: stamps.append(time.perf_counter()), 100)
    driver.spin_until(lambda: False, seconds)
    driver.node.destroy_subscription(reader)
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0]) if len(stamps) > 1 else 0.0
    driver.spin_until(lambda: False, 1.0)
    before = with_them.cpu_seconds(), without.cpu_seconds()
    driver.spin_until(lambda: False, seconds)
    return (rate, (with_them.cpu_seconds() - before[0]) / seconds,
            (without.cpu_seconds() - before[1]) / seconds)


def tf_cost():
    """Return the CPU s per state of TfPublisher.publish and StatePublisher.publish."""
    import rclpy
    from dh_robot_sim.ros.state_publisher import StatePublisher
    from dh_robot_sim.ros.tf_publisher import TfPublisher
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_tf_cost', context=context)
    state, tf = StatePublisher(node, 'world'), TfPublisher(node, '')
    state.install(PUMA)
    tf.install(PUMA, 'world')
    # /tf goes out only to a listener: one of this process's own, as tf2 would be
    from tf2_msgs.msg import TFMessage
    node.create_subscription(TFMessage, '/tf', lambda message: None, 10)
    deadline = time.monotonic() + 10.0
    while not node.count_subscribers('/tf') and time.monotonic() < deadline:
        time.sleep(0.05)
    rng = np.random.default_rng(2)
    configurations = [PUMA.random(rng) for _ in range(2000)]
    figures = []
    for publish in (lambda q: state.publish(q), lambda q: tf.publish(q, stamp)):
        stamp = node.get_clock().now().to_msg()
        begun = time.process_time()
        for q in configurations:
            publish(q)
        figures.append((time.process_time() - begun) / len(configurations))
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    return figures


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    per_round = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    with_them = harness.Process.simulator('-r', '__ns:=/with', '-p', 'preset:=puma560')
    without = harness.Process.simulator('-r', '__ns:=/without', '-p', 'preset:=puma560',
                                        '-p', 'publish_tf:=false', '-p', "controller_name:=''")
    driver = harness.Driver()
    try:
        measured = {'/with': [], '/without': []}
        for k in range(rounds):
            order = ['/with', '/without'] if k % 2 == 0 else ['/without', '/with']
            for namespace in order:
                measured[namespace] += latencies(driver, namespace, per_round)
        medians = {name: float(np.median(values)) for name, values in measured.items()}
        for name, values in measured.items():
            median, p90, p99, worst = harness.percentiles(values)
            print(f'{name:9s} command -> pose: median {median * 1e3:.2f} ms, p90 '
                  f'{p90 * 1e3:.2f}, p99 {p99 * 1e3:.2f}, max {worst * 1e3:.2f} '
                  f'({len(values)} of {rounds * per_round})')
        ratio = medians['/with'] / medians['/without']
        print(f'ratio with /tf and the action server / without: {ratio:.2f} (goal <= 1.1)')
        answer, first_motion, rate, state_rate, error, code = goal_figures(driver)
        print(f'goal: accepted in {answer * 1e3:.1f} ms, first motion {first_motion * 1e3:.1f} '
              f'ms after; feedback {rate:.1f} Hz (action_monitor_rate 20), controller_state '
              f'{state_rate:.1f} Hz (sim_rate 100); largest |feedback error| {error:.3g} '
              f'(goal 0); error_code {code}')
        rate, cpu_with, cpu_without = at_rest(driver, with_them, without)
        print(f'at rest: controller_state {rate:.1f} Hz read (update_rate 100, goal within '
              f'2%); CPU with nobody reading it {100 * cpu_with:.1f}% of a core on /with, '
              f'{100 * cpu_without:.1f}% on /without (goal: at most 3% more)')
        state, tf = tf_cost()
        print(f'CPU per state: StatePublisher.publish {state * 1e6:.0f} us, '
              f'TfPublisher.publish {tf * 1e6:.0f} us more ({tf / state:.2f}x)')
    finally:
        driver.close()
        for process in (with_them, without):
            process.stop()


if __name__ == '__main__':
    main()

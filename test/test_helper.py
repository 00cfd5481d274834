"""The helper thread's hand-off to a node's thread: work runs there, once, or not at all."""

import threading

from dh_robot_sim.ros.helper import Handoff
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

pytestmark = pytest.mark.ros


@pytest.fixture
def node(context):
    """Yield a node, and an executor for it that the test spins (or not) by hand."""
    made = Node('handoff_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(made)
    yield made, executor
    executor.shutdown()
    made.destroy_node()


def test_called_work_runs_on_the_nodes_thread_and_its_answer_comes_back(node):
    made, executor = node
    handoff = Handoff(made)
    spinner = threading.Thread(target=lambda: [executor.spin_once(timeout_sec=0.05)
                                               for _ in range(40)])
    spinner.start()
    ran_on = []
    answer = handoff.call(lambda: ran_on.append(threading.current_thread()) or 42, 5.0,
                          threading.Event())
    spinner.join()
    assert answer == 42 and ran_on == [spinner]


def test_work_not_begun_in_time_never_runs(node):
    made, executor = node
    handoff = Handoff(made)
    ran = []
    assert handoff.call(lambda: ran.append(1), 0.3, threading.Event()) is None
    stopping = threading.Event()
    stopping.set()
    assert handoff.call(lambda: ran.append(2), 60.0, stopping) is None  # at once
    for _ in range(5):
        executor.spin_once(timeout_sec=0.05)  # the node's thread comes round at last
    assert ran == []
    handoff.hand(lambda: ran.append(3))
    for _ in range(5):
        executor.spin_once(timeout_sec=0.05)
    assert ran == [3]

"""Work handed to a node's thread: from a helper, once or not at all; or later, once a kind."""

import threading
import time

from dh_robot_sim.ros.helper import Handoff, HelperThread, Later, MemoryRelease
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


def test_later_work_runs_once_a_kind_one_a_turn_with_the_state_it_finds(node):
    made, executor = node
    later = Later(made)
    state = {'value': 1}
    ran = []
    later.run('description', lambda: ran.append(('description', state['value'])))
    later.run('markers', lambda: ran.append(('markers', state['value'])))
    later.run('description', lambda: ran.append(('second description', state['value'])))
    assert ran == []  # not inside the callback that asked
    state['value'] = 2
    executor.spin_once(timeout_sec=1.0)
    assert ran == [('description', 2)]  # one a turn: a command may come between
    executor.spin_once(timeout_sec=1.0)
    assert ran == [('description', 2), ('markers', 2)]
    for _ in range(3):
        executor.spin_once(timeout_sec=0.05)
    assert len(ran) == 2 and list(made.timers) == []  # nothing due: no timer left spinning
    later.run('description', lambda: ran.append(('again', state['value'])))
    executor.spin_once(timeout_sec=1.0)
    assert ran[-1] == ('again', 2)


def test_a_helper_whose_callback_raises_says_so_in_one_line_and_goes_on(node, capfd):
    made, _ = node
    helper = HelperThread(made, 'failing')
    calls = []

    def fails_twice():
        calls.append(len(calls))
        if len(calls) <= 2:
            raise ValueError('an unpacking gone wrong\nsecond line')
    helper.node.create_timer(0.02, fails_twice)
    helper.start()
    try:
        deadline = time.monotonic() + 10.0
        while len(calls) < 6 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert len(calls) >= 6 and helper._thread.is_alive()
    finally:
        assert helper.stop()
    lines = [line for line in capfd.readouterr().err.splitlines() if 'callback failed' in line]
    assert len(lines) == 1  # the second, within the throttle's second, is not logged
    assert lines[0].endswith('a callback failed and was skipped; the node goes on: '
                             'ValueError: an unpacking gone wrong (in fails_twice)')


def test_memory_is_handed_back_at_most_once_a_period():
    release = MemoryRelease(period=30.0)
    assert release._trim is not None  # glibc, as on every Linux this runs on
    trims = []
    real = release._trim
    release._trim = lambda pad: trims.append(real(pad))
    release()
    release()  # within the period: not again
    assert trims == [1] or trims == [0]  # malloc_trim: 1 if memory went back, else 0

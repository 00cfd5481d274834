"""
A hidden helper node of a node, spun by an executor on a thread of its own.

rclpy runs a node's callbacks one at a time on the executor's thread; a multi-threaded
executor would free it but slows every command. So work that a peer can make heavy (a
dense ~/workspace, a parameter request of 100,000 names) is served by a helper node (its
name starts with '_', as ``ros2 node list`` hides) under the node's own service names,
and what must change the node is handed to the node's thread (``Handoff``).
"""

import ctypes
import ctypes.util
import gc
import queue
import threading
import time
import weakref

from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from .lifecycle import FailureReport, spin_resiliently

STOP_WAIT = 0.2  # s between a waiting caller's looks at whether to give up
STOP_JOIN = 0.5  # s that stop() waits for a callback in progress to end
_UNSTOPPED = weakref.WeakSet()  # every HelperThread made and not yet stopped


class HelperStopped(Exception):
    """The helper is stopping; the callback that raised it is abandoned."""


class HelperThread:
    """
    A helper node ``_<node>_<role>`` of ``node``, spun on a daemon thread named ``role``.

    Given a ``name``, the node is a visible one of that name in ``node``'s namespace,
    which takes the command line's parameters and remappings as any node does.
    """

    def __init__(self, node, role, name=None):
        self.parent = node
        self.stopping = threading.Event()
        # a named one keeps its name under the command line's __node:= (launch_ros always
        # gives one), which would rename every node of the process: rcl takes a node's own
        # rules first
        own = ['--ros-args', '-r', f'__node:={name}'] if name is not None else None
        self.node = Node(name or f'_{node.get_name()}_{role}', namespace=node.get_namespace(),
                         context=node.context, use_global_arguments=name is not None,
                         cli_args=own, start_parameter_services=False)
        # stop() wakes the thread with this, and destroys it only once the thread has left
        # rcl's wait: rclpy's Executor.shutdown destroys its own guard conditions at once,
        # and a thread then building its wait set waits with no way to wake.
        self._wake = self.node.create_guard_condition(lambda: None)
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(self.node)
        self._report = FailureReport(node.get_logger())
        self._thread = _HelperSpin(target=self._spin, name=role, daemon=True)
        _UNSTOPPED.add(self)

    def start(self):
        """Start spinning, once the helper's services are created."""
        self._thread.start()

    def adopt(self, node):
        """Spin ``node`` too, on this thread, until it is released."""
        self._executor.add_node(node)
        self._wake.trigger()

    def release(self, node):
        """Stop spinning ``node`` (adopted before)."""
        self._executor.remove_node(node)
        self._wake.trigger()

    def wake(self):
        """Wake the thread from rcl's wait: a coroutine it runs has something to do."""
        self._wake.trigger()

    def _spin(self):
        """
        Spin until stopped; a callback that raises is reported in one line, and skipped.

        An error once stopping (a handle destroyed under the thread, or rcl's own when a
        signal ends the context between a wake and the next wait) ends the thread quietly.
        """
        def keep_going():
            return not self.stopping.is_set() and self.node.context.ok()

        def report(error):
            if isinstance(error, HelperStopped):
                raise error
            self._report(error)
        try:
            spin_resiliently(self._executor, keep_going, report)
        except (ExternalShutdownException, HelperStopped):
            pass
        except Exception:  # noqa: B902 - see above: raised only once stopping
            pass

    def stop(self):
        """
        Stop the thread and destroy the helper node; return True if the thread has ended.

        A callback in progress is given STOP_JOIN. A thread still busy after it is a daemon,
        left to end with the process (see helpers_alive).
        """
        self.stopping.set()
        _UNSTOPPED.discard(self)
        if self._thread.ident is not None:  # started
            self._wake.trigger()
            self._thread.join(STOP_JOIN)
        if self._thread.is_alive():
            return False
        self._executor.shutdown(timeout_sec=0)
        self.node.destroy_node()
        return True


class Later:
    """
    Work for ``node``'s own thread once the callback asking for it has returned.

    Each kind of work is due once however often it is asked for, and one runs per executor
    turn, so the commands go on between two heavy ones (a 100-joint robot's URDF, then its
    markers). Work reads the node's state when it runs, not when it was asked for.
    """

    def __init__(self, node):
        self._node = node
        self._due = {}  # kind: work, in the order first asked for
        self._timer = None

    def run(self, kind, work):
        """Run ``work()`` soon, unless work of ``kind`` is already due (that one runs)."""
        self._due.setdefault(kind, work)
        if self._timer is None:
            self._timer = self._node.create_timer(0.0, self._run_one)

    def _run_one(self):
        kind = next(iter(self._due))
        work = self._due.pop(kind)
        if not self._due:
            self._node.destroy_timer(self._timer)
            self._timer = None
        work()


class MemoryRelease:
    """
    Hand freed memory back to the system (glibc's malloc_trim), at most once a ``period`` s.

    Python frees a large message's objects to its allocator, which keeps the pages; after
    a goal of millions of values the process would stay that large. A no-op without glibc.
    """

    def __init__(self, period):
        self._period = period
        self._last = -float('inf')
        self._lock = threading.Lock()
        try:
            self._trim = ctypes.CDLL(ctypes.util.find_library('c') or 'libc.so.6').malloc_trim
        except (OSError, AttributeError):
            self._trim = None

    def __call__(self):
        """Release now, unless it was done within the period."""
        with self._lock:
            now = time.monotonic()
            if self._trim is None or now - self._last < self._period:
                return
            self._last = now
        gc.collect(0)
        self._trim(0)


def stop_helpers_of(node):
    """
    Stop every helper of ``node`` not stopped yet, theirs first; return True if all ended.

    What a constructor made before it raised is left to no one else: its nodes would be
    destroyed by the collector once rclpy has shut down.
    """
    stopped = True
    for helper in [helper for helper in list(_UNSTOPPED) if helper.parent is node]:
        stopped = stop_helpers_of(helper.node) and stopped
        stopped = helper.stop() and stopped
    return stopped


def helpers_alive():
    """
    Return True if a helper's thread still runs: one busy past STOP_JOIN, or never stopped.

    Such a thread, woken in rcl's wait as the interpreter ends, aborts the process
    (std::terminate); a program ends with os._exit instead (scripts/dh_sim_launcher).
    """
    return any(isinstance(thread, _HelperSpin) and thread.is_alive()
               for thread in threading.enumerate())


class _HelperSpin(threading.Thread):
    """The thread of a HelperThread, told apart by helpers_alive()."""


class Handoff:
    """Run work on ``node``'s executor thread from other threads: handed, or called."""

    def __init__(self, node):
        self._work = queue.SimpleQueue()
        self._wake = node.create_guard_condition(self._run_handed)

    def hand(self, work):
        """Run ``work()`` on the node's thread soon; return at once."""
        self._work.put(work)
        self._wake.trigger()

    def call(self, work, timeout, stopping):
        """
        Return ``work()`` as run on the node's thread; None if not begun within ``timeout`` s.

        ``stopping`` (an Event) ends the wait early: the node is shutting down. Work not
        begun by then never runs, so a caller told None knows nothing was done.
        """
        done = threading.Event()
        answer = []
        turn = threading.Lock()  # held by the work while it runs, and by a caller giving up

        def run():
            with turn:
                if not done.is_set():
                    answer.append(work())
                    done.set()
        self.hand(run)
        deadline = time.monotonic() + timeout
        while not done.wait(STOP_WAIT):
            if stopping.is_set() or time.monotonic() >= deadline:
                with turn:  # waits for work already begun; work not begun is skipped
                    done.set()
        return answer[0] if answer else None

    def _run_handed(self):
        while True:
            try:
                work = self._work.get_nowait()
            except queue.Empty:
                return
            work()


__all__ = ['Handoff', 'helpers_alive', 'HelperStopped', 'HelperThread', 'Later',
           'MemoryRelease', 'STOP_JOIN', 'STOP_WAIT', 'stop_helpers_of']

"""
The ~/workspace cloud made in a process of its own, and handed back ready to publish.

A cloud of 200,000 samples is seconds of Python: the poses, a collision check of each
configuration, and two message objects per sample. On a thread of the node it shared the
interpreter's lock with the command path, which then waited up to 95 ms at a time. The
worker process does all of it and answers with the MarkerArray already serialised (CDR),
which the node publishes as it is (``Publisher.publish(bytes)``): the node's part is a
read from a pipe and one copy.

The worker is started at the first request and serves the ones after it, at the lowest
priority. It takes no signal from the terminal (a session of its own), and ends when the
node closes its pipe, when the node kills it, or when it finds the node gone.
"""

import gc
import os
import pickle
import signal
import subprocess
import sys
import threading

import numpy as np
from rclpy.serialization import serialize_message
from visualization_msgs.msg import MarkerArray

from .conversions import delete_all_marker, marker_from_spec
from ..collision import self_collision_free
from ..workspace import sample_workspace, workspace_spec

PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# With -c, the current folder is first on the path; the package this file is in goes first.
# A worker that cannot start says so in one line on the node's standard error.
WORKER_CODE = '\n'.join((
    'import sys',
    'sys.path.insert(0, sys.argv[1])',
    'try:',
    '    from dh_robot_sim.ros.workspace_worker import main',
    'except ImportError as error:',
    "    sys.exit(f'dh_sim_node ~/workspace worker: cannot start, {error}')",
    'sys.exit(main(sys.argv[2]))'))
WORKER_NICENESS = 19  # the lowest priority: CPU time the node's threads do not want


def worker_command(node_pid):
    """Return the argv of a worker process for the node of process ``node_pid``."""
    return [sys.executable, '-c', WORKER_CODE, PACKAGE_PARENT, str(node_pid)]


class WorkerEnded(Exception):
    """The worker process ended before it answered: killed, or out of memory."""


class WorkspaceWorker:
    """The node's side of the worker: ``cloud()`` from any one thread, ``stop()`` from any."""

    def __init__(self):
        self._process = None
        self._stopped = False
        self._lock = threading.Lock()  # around starting and killing the process

    def cloud(self, bodies, samples, seed, size, frame_id, stamp, collision_free):
        """
        Return (the workspace's description, its MarkerArray as CDR bytes).

        The array holds a DELETEALL and the POINTS cloud of ``samples`` configurations of
        ``bodies.robot`` (drawn by a numpy Generator seeded with ``seed``; only those free
        of self-collision when ``collision_free``), in ``frame_id``, stamped ``stamp`` (a
        builtin_interfaces/Time), with dots scaled by ``size``. Raises WorkerEnded if the
        worker ended first (and after stop(), always), or RuntimeError with the worker's
        reason if it could not make the cloud.
        """
        process = self._running()
        request = {'bodies': bodies, 'samples': samples, 'seed': seed, 'size': size,
                   'frame_id': frame_id, 'stamp': (stamp.sec, stamp.nanosec),
                   'collision_free': collision_free}
        try:
            pickle.dump(request, process.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            process.stdin.flush()
            reply = pickle.load(process.stdout)
        except (EOFError, OSError, pickle.UnpicklingError, ValueError):
            self._forget(process)
            raise WorkerEnded()
        if reply[0] != 'cloud':
            raise RuntimeError(reply[1])
        return reply[1], reply[2]

    def _running(self):
        """Return the worker process, started if it is not running."""
        with self._lock:
            if self._stopped:
                raise WorkerEnded()
            if self._process is None or self._process.poll() is not None:
                self._process = subprocess.Popen(
                    worker_command(os.getpid()), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                    start_new_session=True)
            return self._process

    def _forget(self, process):
        """Reap an ended ``process``; the next request starts another."""
        with self._lock:
            if self._process is process:
                self._process = None
        process.kill()
        process.wait()

    def stop(self):
        """End the worker at once: a cloud in progress is abandoned (cloud() raises)."""
        with self._lock:
            self._stopped = True
            process, self._process = self._process, None
        if process is not None:
            process.kill()
            process.wait()


def make_cloud(request, abandoned):
    """
    Return (description, CDR bytes) for a request of WorkspaceWorker.cloud, or None.

    ``abandoned()`` is asked between slices of the sampling; None when it says True.
    """
    bodies = request['bodies']
    keep = self_collision_free(bodies) if request['collision_free'] else None
    workspace = sample_workspace(bodies.robot, request['samples'],
                                 np.random.default_rng(request['seed']), abandoned, keep)
    if workspace is None:
        return None
    delete_all = delete_all_marker(request['frame_id'])
    cloud = marker_from_spec(workspace_spec(workspace, request['size']), request['frame_id'])
    cloud.header.stamp.sec, cloud.header.stamp.nanosec = request['stamp']
    return workspace.describe(), serialize_message(MarkerArray(markers=[delete_all, cloud]))


def main(node_pid):
    """Answer requests on standard input until it closes, or the node is gone; return 0."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # On a machine of few cores the worker would take one from the node's own thread, or
    # its DDS threads: it runs on what they leave.
    os.nice(WORKER_NICENESS)
    node_pid = int(node_pid)
    requests = sys.stdin.buffer
    replies = os.fdopen(os.dup(sys.stdout.fileno()), 'wb')
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())  # a stray print cannot garble a reply
    gc.disable()  # two message objects per sample, and nothing here lives long

    def abandoned():
        return os.getppid() != node_pid
    while True:
        try:
            request = pickle.load(requests)
        except (EOFError, OSError, pickle.UnpicklingError):
            return 0
        try:
            made = make_cloud(request, abandoned)
        except Exception as error:  # noqa: B902 - any reason is the node's to report
            reply = ('failed', f'{type(error).__name__}: {error}')
        else:
            if made is None:
                return 0
            reply = ('cloud', *made)
        try:
            pickle.dump(reply, replies, protocol=pickle.HIGHEST_PROTOCOL)
            replies.flush()
        except OSError:  # the node closed the pipe
            return 0


__all__ = ['make_cloud', 'worker_command', 'WorkerEnded', 'WorkspaceWorker']

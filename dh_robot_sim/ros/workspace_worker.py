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
import json
import os
import pickle
import select
import signal
import site
import subprocess
import sys
import threading
import time

import numpy as np
from rclpy.serialization import serialize_message
from visualization_msgs.msg import MarkerArray

from .conversions import delete_all_marker, marker_from_spec
from ..collision import self_collision_free
from ..workspace import sample_workspace, workspace_spec

PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Run isolated (-I: no working folder, user site or PYTHON* variables on the module path),
# the worker is given the node's own path explicitly. A worker that cannot start says so
# in one line on the node's standard error.
WORKER_CODE = '\n'.join((
    'import sys',
    "sys.path[:0] = __import__('json').loads(sys.argv[1])",
    'try:',
    '    from dh_robot_sim.ros.workspace_worker import main',
    'except ImportError as error:',
    "    sys.exit(f'dh_sim_node ~/workspace worker: cannot start, {error}')",
    'sys.exit(main(sys.argv[2]))'))
WORKER_NICENESS = 19  # the lowest priority: CPU time the node's threads do not want
# s a worker may take to answer one request: 200,000 samples of a 100-joint arm take 2-3 s
# on a quiet machine, and the worker runs on the CPU time the node leaves
REPLY_TIMEOUT = 60.0
LENGTH_BYTES = 8  # a reply's length, before it


def module_path():
    """
    Return the folders the worker imports from: this package's parent, then the node's own.

    Left out: the working folder, any relative entry (both stand for it), and the user's
    site folder, so that nobody who can write there has code run as the node's user.
    """
    working = os.path.realpath(os.getcwd())
    user_site = site.getusersitepackages() if site.ENABLE_USER_SITE else None
    kept = [PACKAGE_PARENT]
    for folder in sys.path:
        if (folder and os.path.isabs(folder) and os.path.realpath(folder) != working
                and folder != user_site and folder not in kept):
            kept.append(folder)
    return kept


def worker_command(node_pid, path=None):
    """
    Return the argv of a worker process for the node of process ``node_pid``.

    ``path``: the folders it imports from, module_path() when None.
    """
    folders = module_path() if path is None else path
    return [sys.executable, '-I', '-c', WORKER_CODE, json.dumps(folders), str(node_pid)]


class WorkerEnded(Exception):
    """The worker process ended before it answered: killed, or out of memory."""


class WorkerSilent(WorkerEnded):
    """The worker did not answer within its time: it was killed (the next call starts one)."""


class WorkspaceWorker:
    """The node's side of the worker: ``cloud()`` from any one thread, ``stop()`` from any."""

    def __init__(self, timeout=REPLY_TIMEOUT):
        self._process = None
        self._stopped = False
        self._lock = threading.Lock()  # around starting and killing the process
        self.timeout = timeout

    def cloud(self, bodies, samples, seed, size, frame_id, stamp, collision_free):
        """
        Return (the workspace's description, its MarkerArray as CDR bytes).

        The array holds a DELETEALL and the POINTS cloud of ``samples`` configurations of
        ``bodies.robot`` (drawn by a numpy Generator seeded with ``seed``; only those free
        of self-collision when ``collision_free``), in ``frame_id``, stamped ``stamp`` (a
        builtin_interfaces/Time), with dots scaled by ``size``. Raises WorkerEnded if the
        worker ended first (and after stop(), always), WorkerSilent if it gave no answer
        within ``timeout`` s, or RuntimeError with the worker's reason if it could not make
        the cloud.
        """
        process = self._running()
        request = {'bodies': bodies, 'samples': samples, 'seed': seed, 'size': size,
                   'frame_id': frame_id, 'stamp': (stamp.sec, stamp.nanosec),
                   'collision_free': collision_free}
        deadline = time.monotonic() + self.timeout
        try:
            _write_all(process.stdin.fileno(), pickle.dumps(
                request, protocol=pickle.HIGHEST_PROTOCOL), deadline)
            length = int.from_bytes(_read_exactly(process.stdout.fileno(), LENGTH_BYTES,
                                                  deadline), 'little')
            reply = pickle.loads(_read_exactly(process.stdout.fileno(), length, deadline))
        except TimeoutError:
            self._forget(process)
            raise WorkerSilent()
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
                    start_new_session=True, bufsize=0)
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


def _write_all(descriptor, data, deadline):
    """Write ``data`` to a pipe; raise TimeoutError if it is not all taken by ``deadline``."""
    view = memoryview(data)
    while view:
        if not select.select([], [descriptor], [], max(0.0, deadline - time.monotonic()))[1]:
            raise TimeoutError()
        view = view[os.write(descriptor, view[:select.PIPE_BUF]):]


def _read_exactly(descriptor, count, deadline):
    """
    Return ``count`` bytes read from a pipe.

    Raise EOFError if it closes first, TimeoutError if they have not come by ``deadline``.
    """
    chunks, missing = [], count
    while missing:
        if not select.select([descriptor], [], [], max(0.0, deadline - time.monotonic()))[0]:
            raise TimeoutError()
        chunk = os.read(descriptor, min(missing, 1 << 20))
        if not chunk:
            raise EOFError()
        chunks.append(chunk)
        missing -= len(chunk)
    return b''.join(chunks)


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
        data = pickle.dumps(reply, protocol=pickle.HIGHEST_PROTOCOL)
        try:
            replies.write(len(data).to_bytes(LENGTH_BYTES, 'little') + data)
            replies.flush()
        except OSError:  # the node closed the pipe
            return 0


__all__ = ['make_cloud', 'module_path', 'REPLY_TIMEOUT', 'worker_command', 'WorkerEnded',
           'WorkerSilent', 'WorkspaceWorker']

"""
~/workspace on a thread of its own, so that sampling a dense cloud never holds the commands.

rclpy runs a node's callbacks one at a time on the executor's thread; a multi-threaded
executor would free it but slows every command. So the service lives on a hidden helper
node (its name starts with '_', as ros2 node list hides) with an executor and a thread of
its own, under the simulator's name: <namespace>/dh_sim_node/workspace. The cloud is
sampled in slices, between which a stop is honoured, and published on the simulator's
latched workspace_markers. A robot installed meanwhile discards the cloud.
"""

import gc
import threading

import numpy as np
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .conversions import delete_all_marker, marker_from_spec
from ..workspace import sample_workspace, workspace_spec

STOP_WAIT = 0.2  # s that destroy() waits for a slice in progress


class WorkspaceStopped(Exception):
    """The node is shutting down; the cloud is dropped."""


class WorkspaceServer:
    """
    The ~/workspace service of ``node``, served on a thread of its own.

    ``snapshot()`` is called on the helper thread and returns what the cloud is made of:
    (robot, samples, frame_id, dot size); ``publisher`` is the latched workspace_markers.
    """

    def __init__(self, node, snapshot, publisher):
        self._snapshot = snapshot
        self._publisher = publisher
        self._rng = np.random.default_rng()
        self._stop = threading.Event()
        self.lock = threading.Lock()  # held while the cloud or its deletion is published
        self._generation = 0  # bumped (under the lock) whenever another robot is installed
        self._shown = False
        self._helper = Node(f'_{node.get_name()}_workspace', namespace=node.get_namespace(),
                            context=node.context, use_global_arguments=False,
                            start_parameter_services=False)
        self._helper.create_service(
            Trigger, f'{node.get_fully_qualified_name()}/workspace', self._on_workspace)
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(self._helper)
        self._thread = threading.Thread(target=self._spin, name='workspace', daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self._executor.spin()
        except (ExternalShutdownException, WorkspaceStopped):
            pass
        except Exception:  # noqa: B902 - a handle destroyed under a stopping thread, or
            # rcl's own error when a signal ends the context between a wake and the next wait
            if not self._stop.is_set() and self._helper.context.ok():
                raise

    def clear(self, frame_id):
        """Delete a published cloud: the robot changed. Call with ``lock`` held."""
        self._generation += 1
        if self._shown:
            self._publisher.publish(MarkerArray(markers=[delete_all_marker(frame_id)]))
            self._shown = False

    def _on_workspace(self, request, response):
        """Sample the reachable positions and publish them; answer with the box."""
        with self.lock:
            generation = self._generation
        robot, samples, frame_id, size = self._snapshot()
        workspace = sample_workspace(robot, samples, self._rng, self._stop.is_set)
        if workspace is None:
            raise WorkspaceStopped()
        collecting = gc.isenabled()
        # The message is two objects per sample; a collection among them would pause every
        # thread, the command path too, for as long as it scans them.
        gc.disable()
        try:
            published = self._publish(workspace, size, frame_id, generation)
        finally:
            if collecting:
                gc.enable()
        if not published:
            response.success = False
            response.message = ('workspace discarded: another robot was set while it was '
                                'sampled; call again')
            return response
        response.success = True
        response.message = f'workspace: {workspace.describe()}'
        return response

    def _publish(self, workspace, size, frame_id, generation):
        """Publish the cloud, unless the robot changed since ``generation``; return whether."""
        marker = marker_from_spec(workspace_spec(workspace, size), frame_id)
        marker.header.stamp = self._helper.get_clock().now().to_msg()
        if self._stop.is_set():
            raise WorkspaceStopped()
        with self.lock:
            if generation != self._generation:
                return False
            self._publisher.publish(MarkerArray(markers=[delete_all_marker(frame_id), marker]))
            self._shown = True
        return True

    def destroy(self):
        """
        Stop the thread and destroy the helper node.

        A slice in progress is given STOP_WAIT; a thread still busy after it (building the
        message of a dense cloud) is a daemon, left to end with the process.
        """
        self._stop.set()
        if self._executor.shutdown(timeout_sec=STOP_WAIT):
            self._thread.join(STOP_WAIT)
        if not self._thread.is_alive():
            self._helper.destroy_node()

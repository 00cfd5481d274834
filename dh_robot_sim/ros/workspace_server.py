"""
~/workspace on a thread of its own, so that sampling a dense cloud never holds the commands.

The service lives on a helper node (see ``helper``) under the simulator's name:
<namespace>/dh_sim_node/workspace. The cloud is sampled in slices, between which a stop
is honoured, and published on the simulator's latched workspace_markers. A robot
installed meanwhile discards the cloud; installing one never waits for the sampling.
"""

import gc

import numpy as np
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .conversions import delete_all_marker, marker_from_spec
from .helper import HelperStopped, HelperThread
from ..workspace import sample_workspace, workspace_spec


class WorkspaceServer:
    """
    The ~/workspace service of ``node``, served on a thread of its own.

    ``snapshot()`` is called on the helper thread and returns what the cloud is made of:
    (robot, samples, frame_id, dot size, keep: which configurations count, or None);
    ``publisher`` is the latched workspace_markers.
    """

    def __init__(self, node, snapshot, publisher):
        self._snapshot = snapshot
        self._publisher = publisher
        self._rng = np.random.default_rng()
        # Bumped by the node's thread whenever another robot is installed; read, never
        # waited on, by the helper's, so a ~/set never waits behind a cloud being published.
        self._generation = 0
        self._shown = False
        self._helper = HelperThread(node, 'workspace')
        self._helper.node.create_service(
            Trigger, f'{node.get_fully_qualified_name()}/workspace', self._on_workspace)

    def start(self):
        """Start serving, once the node has a robot to sample."""
        self._helper.start()

    def clear(self, frame_id):
        """Delete a published cloud, and discard one being made: the robot changed."""
        self._generation += 1
        if self._shown:
            self._shown = False
            self._publisher.publish(MarkerArray(markers=[delete_all_marker(frame_id)]))

    def _on_workspace(self, request, response):
        """Sample the reachable positions and publish them; answer with the box."""
        generation = self._generation
        robot, samples, frame_id, size, keep = self._snapshot()
        workspace = sample_workspace(robot, samples, self._rng, self._helper.stopping.is_set,
                                     keep)
        if workspace is None:
            raise HelperStopped()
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
        marker.header.stamp = self._helper.node.get_clock().now().to_msg()
        if self._helper.stopping.is_set():
            raise HelperStopped()
        if generation != self._generation:
            return False
        # Shown first, so that a clear() from here on deletes it; and checked again after,
        # for a clear() that came between the check above and the publish.
        self._shown = True
        self._publisher.publish(MarkerArray(markers=[delete_all_marker(frame_id), marker]))
        if generation != self._generation:
            self._publisher.publish(MarkerArray(markers=[delete_all_marker(frame_id)]))
            return False
        return True

    def destroy(self):
        """Stop the thread and destroy the helper node; return False if the thread lives on."""
        return self._helper.stop()

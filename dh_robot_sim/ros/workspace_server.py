"""
~/workspace on a thread of its own, its cloud made in a process of its own.

The service lives on a helper node (see ``helper``) under the simulator's name:
<namespace>/dh_sim_node/workspace. The cloud is sampled, checked and serialised by the
worker process (see ``workspace_worker``), so that the commands never wait for it, and
published on the simulator's latched workspace_markers. A robot installed meanwhile
discards the cloud; installing one never waits for the sampling.
"""

import numpy as np
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .conversions import answer_trigger, delete_all_marker
from .helper import HelperStopped, HelperThread
from .workspace_worker import WorkerEnded, WorkerSilent, WorkspaceWorker


class WorkspaceServer:
    """
    The ~/workspace service of ``node``, served on a thread of its own.

    ``snapshot()`` is called on the helper thread and returns what the cloud is made of:
    (bodies: the robot's BodyModel, samples, frame_id, dot size, whether only configurations
    free of self-collision count); ``publisher`` is the latched workspace_markers.
    """

    def __init__(self, node, snapshot, publisher):
        self._snapshot = snapshot
        self._publisher = publisher
        self._rng = np.random.default_rng()
        # Bumped by the node's thread whenever another robot is installed; read, never
        # waited on, by the helper's, so a ~/set never waits behind a cloud being published.
        self._generation = 0
        self._shown = False
        self._worker = WorkspaceWorker()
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
        bodies, samples, frame_id, size, collision_free = self._snapshot()
        stamp = self._helper.node.get_clock().now().to_msg()
        try:
            description, cloud = self._worker.cloud(
                bodies, samples, int(self._rng.integers(2 ** 63)), size, frame_id, stamp,
                collision_free)
        except WorkerSilent:
            return answer_trigger(response, False, 'workspace failed: its worker process gave '
                                  f'no answer within {self._worker.timeout:g} s and was '
                                  'stopped; call again')
        except WorkerEnded:
            if self._helper.stopping.is_set():
                raise HelperStopped()
            return answer_trigger(response, False, 'workspace failed: its worker process '
                                  'ended before it answered; call again')
        except RuntimeError as error:
            return answer_trigger(response, False, f'workspace failed: {error}')
        if self._helper.stopping.is_set():
            raise HelperStopped()
        if not self._publish(cloud, frame_id, generation):
            return answer_trigger(response, False, 'workspace discarded: another robot was '
                                  'set while it was sampled; call again')
        return answer_trigger(response, True, f'workspace: {description}')

    def _publish(self, cloud, frame_id, generation):
        """Publish the cloud, unless the robot changed since ``generation``; return whether."""
        if generation != self._generation:
            return False
        # Shown first, so that a clear() from here on deletes it; and checked again after,
        # for a clear() that came between the check above and the publish.
        self._shown = True
        self._publisher.publish(cloud)
        if generation != self._generation:
            self._publisher.publish(MarkerArray(markers=[delete_all_marker(frame_id)]))
            return False
        return True

    def destroy(self):
        """End the worker, stop the thread and destroy the helper node; False if it lives on."""
        self._worker.stop()
        return self._helper.stop()

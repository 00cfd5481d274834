"""
JointTrajectory topics in: joint_trajectory, and the trajectory controller's own.

They come in raw on the trajectory helper's thread, so that unpacking a large one never
holds up the command path; each is followed on the node's thread. The controller's topic
refuses what joint_trajectory_controller's validation refuses, and is not followed while
the controller is inactive.
"""

import threading
import time

from trajectory_msgs.msg import JointTrajectory

from .compat import quiet_subscription, take_queued
from .conversions import stamp_seconds, trajectory_arrays, trajectory_point_count, unpacked
from .qos import DEFAULT_DEPTH
from ..concurrency import MAX_UNPACK_REST
from ..motion import MAX_TRAJECTORY_BYTES, trajectory_size_problem, TrajectoryRefused
from ..simulator import controller_problem, goal_start

EMPTY = 'a JointTrajectory with no points'


class TrajectoryTopics:
    """
    Follow the JointTrajectory ``topics``, taken on ``helper_node``, on ``node``'s thread.

    ``controller`` (the TrajectoryServer) gives ``name``, ``controller_active`` and
    ``parameters``: a topic under ``<name>/`` is the controller's. ``handoff`` runs work on
    the node's thread; ``log(kind, detail)`` warns.
    """

    def __init__(self, node, helper_node, topics, controller, handoff, log):
        self._node = node
        self._controller = controller
        self._handoff = handoff
        self._log = log
        self._lock = threading.Lock()  # guards _pending, between the helper and the node
        self._pending = None  # the newest trajectory unpacked, for the node's thread
        self._unpack_cost = 0.0  # s the last unpacking took, and when it ended (monotonic)
        self._unpacked_at = 0.0
        for topic in topics:
            # The node's own name for it: the helper takes no remapping of its own.
            taken = [None]
            controllers = bool(controller.name) and topic.startswith(f'{controller.name}/')
            taken[0] = helper_node.create_subscription(
                JointTrajectory, node.resolve_topic_name(topic),
                lambda serialized, taken=taken, controllers=controllers: self._take(
                    serialized, taken[0], controllers),
                DEFAULT_DEPTH, raw=True, **quiet_subscription())

    def _take(self, serialized, subscription, controllers=False):
        """
        Unpack a JointTrajectory (helper thread) and hand it to the node's thread.

        ``controllers``: it came on the trajectory controller's topic, which an inactive
        controller does not follow.

        Each replaces the one before, so of a backlog only the newest is unpacked, and of
        those unpacked while the node's thread was busy only the newest is followed. After
        an unpacking this thread rests as long as it took, so that a stream of large ones
        leaves the interpreter to the command path half the time.
        """
        if controllers and not self._controller.controller_active:
            self._log('joint_trajectory ignored', 'the trajectory controller is not active')
            return
        rest = self._unpack_cost - (time.monotonic() - self._unpacked_at)
        if rest > 0.0:
            time.sleep(min(rest, MAX_UNPACK_REST))
        for _ in range(DEFAULT_DEPTH):
            newer = take_queued(subscription)
            if newer is None:
                break
            serialized = newer
        begun = time.monotonic()
        unpacked = self.unpack(serialized)
        self._unpacked_at = time.monotonic()
        self._unpack_cost = self._unpacked_at - begun
        if unpacked is None:
            return
        if controllers:
            refusal = self._controller_refusal(unpacked)
            if refusal:
                self._log(f'{self._controller.name}/joint_trajectory refused', refusal)
                return
        with self._lock:
            waiting, self._pending = self._pending is not None, unpacked
        if not waiting:
            self._handoff.hand(self._follow_pending)

    def _controller_refusal(self, unpacked):
        """
        Return why the trajectory controller's topic refuses ``unpacked``, or None.

        What JTC's validation refuses on its topic as in a goal: no points, joints it does
        not move (or some of them missing), a last point that moves, an end in the past.
        """
        if unpacked is EMPTY:
            return 'no points'
        (names, times, positions, velocities, accelerations), stamp = unpacked
        try:
            settings = self._controller.parameters.goal_settings()
        except Exception:  # noqa: B902 - a ~/set re-declaring the constraints meanwhile
            return 'the controller is being reconfigured'
        try:
            controller_problem(self._node.simulator.robot.joint_names, names, velocities,
                               settings)
            goal_start(stamp_seconds(stamp), self._node.now(), times)
        except TrajectoryRefused as refusal:
            return str(refusal)
        return None

    def unpack(self, serialized):
        """
        Return a serialized JointTrajectory as (arrays, stamp), EMPTY, or None if refused.

        One refused for its size is refused, with a warning, before it is unpacked.
        """
        if len(serialized) > MAX_TRAJECTORY_BYTES:
            self._log('joint_trajectory refused', f'{len(serialized):,} bytes, more than the '
                      f'{MAX_TRAJECTORY_BYTES:,} a trajectory may have')
            return None
        points = trajectory_point_count(serialized)
        if points is None:
            self._log('joint_trajectory refused', 'not a JointTrajectory in CDR')
            return None
        problem = trajectory_size_problem(points)
        if problem:
            self._log('joint_trajectory refused', problem)
            return None
        message = unpacked(serialized, JointTrajectory)
        if message is None:
            self._log('joint_trajectory refused', 'not a trajectory_msgs/JointTrajectory of '
                      'this ROS release in CDR')
            return None
        if not message.points:
            return EMPTY
        return trajectory_arrays(message), message.header.stamp

    def _follow_pending(self):
        with self._lock:
            pending, self._pending = self._pending, None
        if pending is not None:
            self.follow(pending)

    def follow(self, unpacked):
        """Follow an unpacked trajectory, or stop for EMPTY (node's thread)."""
        if unpacked is EMPTY:
            self._node.apply(self._node.simulator.stop_following(
                'a joint_trajectory with no points'))
            self._node.log.info('joint_trajectory with no points', 'stopped')
        elif unpacked is not None:
            arrays, stamp = unpacked
            self._node.follow_trajectory_arrays(arrays, stamp, 'a joint_trajectory message')


__all__ = ['EMPTY', 'TrajectoryTopics']

"""
The node's collision topics: obstacles in, collision_distance out.

Obstacles arrive on ``obstacles`` (visualization_msgs/MarkerArray, reliable and transient
local): CUBE, SPHERE and CYLINDER markers in frame_id are solids keyed by ns and id, and
ADD, DELETE and DELETEALL work as in RViz. What they mean for the robot is the
simulator's CollisionGuard (dh_robot_sim.collision_guard).

A message is unpacked, applied to a copy of the cell and its checker built on a helper
thread (``_dh_sim_node_obstacles``), so that a full cell at 30 Hz costs the command path
only the swap; of those built while the node's thread was busy, only the newest is taken.
"""

import threading

from std_msgs.msg import Float64
from visualization_msgs.msg import Marker, MarkerArray

from .compat import quiet_publisher, quiet_subscription, take_queued
from .conversions import obstacle_from_marker, unpacked
from .helper import Handoff, HelperThread
from .qos import DEFAULT_DEPTH, OBSTACLES
from ..collision_guard import describe_contact

MAX_OBSTACLE_BYTES = 48 * 1024  # of one obstacles message: about 200 solids


class CollisionMonitor:
    """
    The collision topics of ``node`` for ``guard`` (the simulator's CollisionGuard).

    ``warn(kind, detail)`` logs a throttled warning; ``changed()`` is called once the cell
    changed, for q to be checked again.
    """

    def __init__(self, node, guard, frame_id, warn, changed):
        self._guard = guard
        self._frame_id = frame_id
        self._warn = warn
        self._changed = changed
        self._publisher = node.create_publisher(Float64, 'collision_distance', DEFAULT_DEPTH,
                                                **quiet_publisher())
        self._cell = guard.obstacles.copy()  # the helper's: each message changes a copy
        self._lock = threading.Lock()  # guards _pending
        self._pending = None  # the newest PreparedCell, for the node's thread
        self._handoff = Handoff(node)
        self._helper = HelperThread(node, 'obstacles')
        # raw: a message past MAX_OBSTACLE_BYTES is refused before rclpy unpacks it, which
        # costs about 60 us a marker
        self._subscription = self._helper.node.create_subscription(
            MarkerArray, node.resolve_topic_name('obstacles'), self._on_obstacles, OBSTACLES,
            raw=True, **quiet_subscription())

    def start(self):
        """Start taking obstacles, once the node has a robot to check."""
        self._helper.start()

    def publish(self):
        """Publish collision_distance, unless checking is off."""
        if self._guard.active:
            self._publisher.publish(Float64(data=self._guard.distance))

    def _on_obstacles(self, serialized):
        """
        Apply a MarkerArray to the obstacles, marker by marker, as RViz does.

        The messages queued behind it are applied too, in order, and the checker is built
        once for them all.
        """
        cell = self._cell.copy()
        refusals = self._apply_message(cell, serialized)
        for _ in range(OBSTACLES.depth):
            queued = take_queued(self._subscription)
            if queued is None:
                break
            refusals += self._apply_message(cell, queued)
        if refusals:
            self._warn('obstacle refused', lambda: refusals[0] + (
                f' (and {len(refusals) - 1} more)' if len(refusals) > 1 else ''))
        if cell.version == self._cell.version:
            return
        self._cell = cell
        prepared = self._guard.prepare_cell(cell)
        with self._lock:
            waiting, self._pending = self._pending is not None, prepared
        if not waiting:
            self._handoff.hand(self._take_pending)

    def _apply_message(self, cell, serialized):
        """Apply one serialized MarkerArray to ``cell``; return the words of each refusal."""
        if len(serialized) > MAX_OBSTACLE_BYTES:
            size = len(serialized)
            self._warn('obstacles refused', lambda: (
                f'a message of {size:,} bytes, more than the {MAX_OBSTACLE_BYTES:,} '
                f'(about {MAX_OBSTACLE_BYTES // 232} solids) one may have'))
            return []
        markers = unpacked(serialized, MarkerArray)
        if markers is None:
            self._warn('obstacles refused', 'not a visualization_msgs/MarkerArray of this ROS '
                       'release in CDR (a Humble Marker lacks texture and mesh_file)')
            return []
        return [problem for problem in (self._apply(cell, m) for m in markers.markers)
                if problem]

    def _take_pending(self):
        """Swap the newest prepared cell in (node's thread); check q against it."""
        with self._lock:
            prepared, self._pending = self._pending, None
        if prepared is not None:
            self._guard.take_cell(prepared)
            self._changed()

    def destroy(self):
        """Stop the helper's thread; return False if it lives on."""
        return self._helper.stop()

    def _apply(self, cell, marker):
        """Apply one marker to ``cell`` (an ObstacleSet); return why it was refused, or None."""
        obstacles = cell
        key = (marker.ns, marker.id)
        if marker.action == Marker.DELETEALL:
            obstacles.delete_all()
        elif marker.action == Marker.DELETE:
            obstacles.delete(key)
        elif marker.action == Marker.ADD:
            problem = obstacles.refusal(key)  # a full set: the marker is not read
            if problem is not None:
                return problem
            obstacle = obstacle_from_marker(marker, self._frame_id)
            return obstacle if isinstance(obstacle, str) else obstacles.add(key, obstacle)
        else:
            return (f'obstacle {marker.ns[:64]}/{marker.id}: action {marker.action} is not '
                    'ADD, DELETE or DELETEALL')
        return None


__all__ = ['CollisionMonitor', 'describe_contact', 'MAX_OBSTACLE_BYTES']

"""
robot_markers for one node: cached Marker messages, updates of what moved, the refresh.

A move resends only the markers that move, at most ``marker_rate``, and only while someone
subscribes; the static ones (room, base) stay, since RViz keeps a marker until it is
replaced or deleted. While anyone subscribes the whole array goes out every
``REFRESH_PERIOD``, so a volatile display picks it up and a late joiner has the whole,
current robot. Both timers sleep when nothing moves.
"""

from visualization_msgs.msg import MarkerArray

from .compat import quiet_publisher
from .conversions import delete_all_marker, marker_from_spec, update_marker
from .qos import LATCHED

REFRESH_PERIOD = 1.0


class MarkerPublisher:
    """
    Publish a RobotScene on ``robot_markers`` of ``node``.

    ``configuration()`` gives q, ``colliding()`` the indices of the bodies drawn red.
    """

    def __init__(self, node, frame_id, marker_rate, configuration, colliding=frozenset):
        self._node = node
        self._frame_id = frame_id
        self._configuration = configuration
        self._colliding = colliding
        self.publisher = node.create_publisher(MarkerArray, 'robot_markers', LATCHED,
                                               **quiet_publisher())
        self.scene = None
        self.messages = None
        self._dirty = False
        self._whole_due = False
        self._timer = node.create_timer(1.0 / marker_rate, self._on_timer)
        self._refresh_timer = node.create_timer(REFRESH_PERIOD, self._on_refresh_timer)

    @property
    def watched(self):
        """Return True while anyone subscribes to robot_markers."""
        return self.publisher.get_subscription_count() > 0

    def install(self, scene):
        """Draw ``scene`` from now on: a DELETEALL and every marker, at the next tick."""
        self.scene = scene
        self.messages = None
        self._whole_due = True
        self._timer.reset()

    def moved(self):
        """Note that the robot moved: the markers that move go out at the next tick."""
        # With no one watching, the first refresh after someone subscribes brings the
        # latched array up to date.
        if not self._dirty and self.watched:
            self._dirty = True
            self._timer.reset()

    def _on_refresh_timer(self):
        """Have the marker timer publish every marker, while anyone listens."""
        if self.watched:
            self._whole_due = True
            if self._timer.is_canceled():
                self._timer.reset()

    def _on_timer(self):
        """Publish what moved (or everything, when due), at most marker_rate; else sleep."""
        if self._dirty or self._whole_due:
            self.publish(whole=self._whole_due)
        else:
            self._timer.cancel()

    def publish(self, whole=True):
        """
        Publish robot_markers for the current q: after install(), a DELETEALL and new messages.

        Otherwise the cached messages are updated in place; unless ``whole``, the static
        ones are left out.
        """
        specs = self.scene.markers(self._configuration(), self._colliding())
        if self.messages is None:
            self.messages = [marker_from_spec(spec, self._frame_id) for spec in specs]
            markers = [delete_all_marker(self._frame_id)] + self.messages
            whole = True
        else:
            markers = []
            for message, spec in zip(self.messages, specs):
                if whole or not spec.static:
                    update_marker(message, spec, spec.moving_points)
                    markers.append(message)
        stamp = self._node.get_clock().now().to_msg()
        for marker in markers:
            marker.header.stamp = stamp
        self.publisher.publish(MarkerArray(markers=markers))
        self._dirty = False
        if whole:
            self._whole_due = False


__all__ = ['MarkerPublisher', 'REFRESH_PERIOD']

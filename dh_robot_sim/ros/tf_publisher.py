"""
/tf and /tf_static for one node, as robot_state_publisher gives them from its URDF.

/tf carries each moving joint's child link at every state, while anyone listens; /tf_static
(latched) the fixed joints, again whenever the robot changes. Every link of the robot is named with
``frame_prefix`` first, as robot_state_publisher names them; the root, ``frame_id``, is
not the robot's own, and is the frame that robots side by side share.
"""

from geometry_msgs.msg import TransformStamped

from .compat import quiet_publisher
from .qos import LATCHED, STATE_HISTORY_DEPTH
from ..kinematics import matrix_to_quaternion
from ..urdf import MovingJoints, urdf_joints

try:
    from tf2_msgs.msg import TFMessage
except ImportError:  # a bare PyPI environment: make build was not run (interfaces/README.md)
    TFMessage = None


def tf_available():
    """Return True if tf2_msgs can be imported here."""
    return TFMessage is not None


class TfPublisher:
    """Publish the TF tree of a robot's URDF (rooted at ``root_link``) for ``node``."""

    def __init__(self, node, frame_prefix):
        self._node = node
        self._prefix = frame_prefix
        # Absolute, as tf2 listeners read them; the prefix keeps robots apart on one tree.
        self._dynamic = node.create_publisher(TFMessage, '/tf', STATE_HISTORY_DEPTH,
                                              **quiet_publisher())
        self._static = node.create_publisher(TFMessage, '/tf_static', LATCHED,
                                             **quiet_publisher())
        self._root = None
        self._joints = None
        self._moving = None
        self._message = None

    def install(self, robot, root_link):
        """Take ``robot`` rooted at ``root_link``; publish_static() sends its fixed joints."""
        self._joints = urdf_joints(robot, root_link)
        self._root = root_link
        self._moving = MovingJoints(self._joints)
        self._message = None  # made when a tf2 listener first wants it

    def publish_static(self):
        """Publish the fixed joints of the robot installed on /tf_static (latched)."""
        stamp = self._node.get_clock().now().to_msg()
        static = []
        for joint in self._joints:
            if joint.row is None:
                transform = self._transform(joint.parent, joint.child)
                transform.header.stamp = stamp
                fill_transform(transform.transform, joint.origin[:3, 3],
                               matrix_to_quaternion(joint.origin[:3, :3]))
                static.append(transform)
        self._static.publish(TFMessage(transforms=static))

    def publish(self, q, stamp):
        """Publish every moving joint's transform at q (rad / m), stamped ``stamp``."""
        if not self._dynamic.get_subscription_count():
            return  # no tf2 listener: the next state after one joins carries the tree
        if self._message is None:
            # One message, refilled for every state: publish serialises at once.
            self._message = TFMessage(transforms=[
                self._transform(parent, child)
                for parent, child in zip(self._moving.parents, self._moving.children)])
        xyz, quaternion = self._moving.poses(q)
        for transform, translation, rotation in zip(self._message.transforms, xyz.tolist(),
                                                    quaternion.tolist()):
            transform.header.stamp = stamp
            fill_transform(transform.transform, translation, rotation)
        self._dynamic.publish(self._message)

    def _transform(self, parent, child):
        transform = TransformStamped()
        transform.header.frame_id = parent if parent == self._root else self._prefix + parent
        transform.child_frame_id = self._prefix + child
        return transform


def fill_transform(transform, translation, quaternion):
    """Set a geometry_msgs/Transform from a translation (m) and a quaternion (x, y, z, w)."""
    target = transform.translation
    target.x, target.y, target.z = (float(value) for value in translation)
    rotation = transform.rotation
    rotation.x, rotation.y, rotation.z, rotation.w = (float(value) for value in quaternion)


__all__ = ['fill_transform', 'tf_available', 'TfPublisher']

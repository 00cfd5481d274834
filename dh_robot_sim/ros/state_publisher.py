"""
The robot's state for one node, for one configuration and one stamp.

joint_states and end_effector_pose always; end_effector_transform, manipulability and
dynamic_joint_states (joint_state_broadcaster's, with each joint's position and velocity
interfaces) only while someone reads them.
"""

from geometry_msgs.msg import PoseStamped
import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

from .compat import quiet_publisher
from .conversions import fill_pose, transform_message
from .qos import DEFAULT_DEPTH, STATE_HISTORY_DEPTH

try:
    from control_msgs.msg import DynamicJointState, InterfaceValue
except ImportError:  # a bare PyPI environment: make build was not run (interfaces/README.md)
    DynamicJointState = None


class StatePublisher:
    """Publish the state of a robot at q on ``node``'s topics, in ``frame_id``."""

    def __init__(self, node, frame_id):
        self._node = node
        self._frame_id = frame_id

        def publisher(kind, topic, depth):
            return node.create_publisher(kind, topic, depth, **quiet_publisher())
        self.joint_states = publisher(JointState, 'joint_states', STATE_HISTORY_DEPTH)
        self.pose = publisher(PoseStamped, 'end_effector_pose', STATE_HISTORY_DEPTH)
        self.transform = publisher(Float64MultiArray, 'end_effector_transform', DEFAULT_DEPTH)
        self.manipulability = publisher(Float64, 'manipulability', DEFAULT_DEPTH)
        self.dynamic = None if DynamicJointState is None else publisher(
            DynamicJointState, 'dynamic_joint_states', DEFAULT_DEPTH)
        self._last = None  # (q, s) of the last state, for the velocity interfaces
        self._state_message = None
        self._pose_message = None
        self.broadcasting = True  # joint_states goes out: its broadcaster is active

    def install(self, robot):
        """Publish the state of ``robot`` from now on."""
        self.robot = robot
        self._state_message = JointState(name=list(robot.joint_names))
        self._pose_message = PoseStamped()
        self._pose_message.header.frame_id = self._frame_id
        self._last = None

    def publish(self, q):
        """
        Publish the pose, joint_states, and for their readers the transform and w, at q.

        Return the stamp they carry (builtin_interfaces/Time).
        """
        robot = self.robot
        stamp = self._node.get_clock().now().to_msg()
        wants_manipulability = self.manipulability.get_subscription_count() > 0
        if wants_manipulability:
            transform, jacobian = robot.pose_and_jacobian(q)
        else:
            transform = robot.fk(q)
        # One message of each, refilled: publish serialises at once.
        pose, state = self._pose_message, self._state_message
        pose.header.stamp = stamp
        fill_pose(pose.pose, transform)
        self.pose.publish(pose)
        state.header.stamp = stamp
        state.position = q.tolist()
        if self.broadcasting:
            self.joint_states.publish(state)
            if self.dynamic is not None:
                # q is the simulator's, never changed in place: kept as is, read or not
                last, self._last = self._last, (q, stamp.sec + stamp.nanosec * 1e-9)
                if self.dynamic.get_subscription_count():
                    self.dynamic.publish(self._dynamic(q, stamp, last))
        if self.transform.get_subscription_count():
            self.transform.publish(transform_message(transform))
        if wants_manipulability:
            self.manipulability.publish(
                Float64(data=robot.manipulability(q, jacobian=jacobian)))
        return stamp

    def _dynamic(self, q, stamp, last):
        """
        Return dynamic_joint_states at q: each joint's position and velocity interfaces.

        The velocity is the change since ``last`` (q, s) over the time between them (rad/s
        or m/s; 0 without one, and at rest).
        """
        now = stamp.sec + stamp.nanosec * 1e-9
        velocity = np.zeros(len(q))
        if last is not None and len(last[0]) == len(q) and now > last[1]:
            velocity = (q - last[0]) / (now - last[1])
        message = DynamicJointState(joint_names=list(self.robot.joint_names))
        message.header.stamp = stamp
        message.interface_values = [
            InterfaceValue(interface_names=['position', 'velocity'], values=[float(p), float(v)])
            for p, v in zip(q, velocity)]
        return message


__all__ = ['StatePublisher']

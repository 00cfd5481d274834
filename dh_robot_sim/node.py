# Copyright 2026 dh_robot_sim contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
dh_sim_node: the D-H simulator in a ROS 2 graph; a thin adapter over the pure core.

Parameters become a Robot, JointState commands become configurations, and the state
goes out as joint_states, end_effector_pose, end_effector_transform, robot_markers and
robot_description. All names are relative, so a namespace keeps robots apart.
"""

import datetime
import math
import os
import sys
import time

from geometry_msgs.msg import Point, PoseStamped
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
import rclpy
try:
    from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
except ImportError:  # Humble: the same classes, in rclpy.qos_event
    from rclpy.qos_event import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Float64, Float64MultiArray, MultiArrayDimension, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from .commands import CommandRefused, interpret_command
from .kinematics import matrix_to_quaternion, quaternion_to_matrix
from .markers import MARKER_KINDS, RobotScene
from .motion import step_toward, Trajectory, TrajectoryRefused, velocity_limits
from .presets import (POSE_PARAMETERS, preset_parameters, robot_from_parameters,
                      ROBOT_PARAMETERS, to_radians, write_parameters_file)
from .urdf import robot_to_urdf
from .workspace import DEFAULT_SAMPLES, sample_workspace, workspace_spec

NODE_NAME = 'dh_sim_node'
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
WARN_PERIOD = 1.0
MARKER_REFRESH_PERIOD = 1.0
# A second of commands at 100 Hz may wait while the node is busy or descheduled, and a
# second of states for a reliable subscriber that falls behind.
COMMAND_QUEUE_DEPTH = 100
STATE_HISTORY_DEPTH = 100

_STRING_ARRAYS = ('joint_names', 'joint_types')
_NUMBER_ARRAYS = ('theta', 'd', 'a', 'alpha', 'joint_min', 'joint_max') + POSE_PARAMETERS
_DESCRIPTIONS = {
    'preset': 'preset name or preset/params YAML path; setting it fills the table parameters',
    'joint_names': 'joint names, one per D-H row (default joint1..jointN)',
    'joint_types': "per D-H row: 'revolute' (variable theta) or 'prismatic' (variable d)",
    'theta': 'D-H theta per row (rad); the home value of revolute joints',
    'd': 'D-H d per row (m); the home value of prismatic joints',
    'a': 'D-H a per row (m)',
    'alpha': 'D-H alpha per row (rad)',
    'joint_min': 'lower limit of each joint variable (rad or m)',
    'joint_max': 'upper limit of each joint variable (rad or m)',
    'convention': "'standard' (Rz Tz Tx Rx) or 'modified' (Craig: Rx Tx Rz Tz)",
    'base_xyz': 'position of D-H frame 0 in frame_id (m)',
    'base_rpy': 'orientation of D-H frame 0 in frame_id, roll pitch yaw (rad)',
    'tool_xyz': 'tool position in the last D-H frame (m)',
    'tool_rpy': 'tool orientation in the last D-H frame, roll pitch yaw (rad)',
    'frame_id': 'frame of the published pose and markers',
    'publish_rate': 'periodic republish of joint_states and the pose (Hz)',
    'marker_rate': 'upper bound on robot_markers publishing (Hz)',
    'show_frames': 'draw x/y/z axes of every D-H frame in robot_markers',
    'show_readout': 'draw the n, o, a, P readout in robot_markers',
    'workspace_samples': 'configurations sampled by ~/workspace (at least 1)',
    'max_joint_velocity': 'joint speed limits (rad/s or m/s): one for all or one per joint; '
                          '0 = instantaneous',
    'sim_rate': 'rate of the motion toward targets and along trajectories (Hz)',
    'save_path': 'file ~/save writes (default ~/.ros/dh_robot_sim/<robot_name>.yaml)',
    'robot_name': "name of the saved robot (default: the preset's name)",
}
_MARKER_TYPES = {name: getattr(Marker, name) for name in MARKER_KINDS}


class StartupError(Exception):
    """The node cannot start with these parameters; the message says why, in one line."""


def _descriptor(name, **kwargs):
    """Return the ParameterDescriptor of parameter ``name`` with its description."""
    return ParameterDescriptor(name=name, description=_DESCRIPTIONS[name], **kwargs)


def _parameter_error(name, value):
    """Return why ``value`` cannot be parameter ``name``, or None when it can."""
    if name in _STRING_ARRAYS:
        if isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
            return None
        return f'{name} must be a list of strings'
    if name in _NUMBER_ARRAYS:
        if hasattr(value, '__len__') and not isinstance(value, str) and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return None
        return f'{name} must be a list of numbers'
    if name in ('publish_rate', 'marker_rate', 'sim_rate'):
        if isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(value) and value > 0:
            return None
        return f'{name} must be a positive number of Hz'
    if name == 'workspace_samples':
        if isinstance(value, int) and not isinstance(value, bool) and value >= 1:
            return None
        return 'workspace_samples must be an integer of at least 1'
    return None


def _as_numbers(value):
    """Return a parameter value (int or float list) as a list of floats."""
    return [float(v) for v in value]


class DhSimNode(Node):
    """The simulator node. Raises StartupError when the start-up table is not a robot."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        try:
            self._declare_parameters()
            robot = self._robot_from_parameters()
            self._set_velocity_limits(velocity_limits(
                self.get_parameter('max_joint_velocity').value, robot.dof))
        except ValueError as error:
            self.destroy_node()
            raise StartupError(str(error))
        except Exception as error:  # noqa: B902 - rclpy's parameter exceptions vary by distro
            self.destroy_node()
            raise StartupError(f'{type(error).__name__}: {error}'.splitlines()[0])
        self._rng = np.random.default_rng()
        self._goal = None
        self._trajectory = None
        self._sim_period = 1.0 / self.get_parameter('sim_rate').value
        self._last_step = 0.0
        self._pending_preset = None
        self._preset_timer = None
        self._frame_id = self.get_parameter('frame_id').value
        self._matrix_layout = [MultiArrayDimension(label='rows', size=4, stride=16),
                               MultiArrayDimension(label='cols', size=4, stride=4)]

        # No default QoS-event handlers: each one costs every executor wake-up (a third of
        # the CPU of a command at 100 Hz), and the peer logs an incompatible QoS anyway.
        quiet = {'event_callbacks': PublisherEventCallbacks(use_default_callbacks=False)}
        self._state_pub = self.create_publisher(JointState, 'joint_states', STATE_HISTORY_DEPTH,
                                                **quiet)
        self._pose_pub = self.create_publisher(PoseStamped, 'end_effector_pose',
                                               STATE_HISTORY_DEPTH, **quiet)
        self._transform_pub = self.create_publisher(Float64MultiArray,
                                                    'end_effector_transform', 10, **quiet)
        self._manipulability_pub = self.create_publisher(Float64, 'manipulability', 10,
                                                         **quiet)
        self._marker_pub = self.create_publisher(MarkerArray, 'robot_markers', LATCHED, **quiet)
        self._description_pub = self.create_publisher(String, 'robot_description', LATCHED,
                                                      **quiet)
        self._workspace_pub = self.create_publisher(MarkerArray, 'workspace_markers', LATCHED,
                                                    **quiet)
        self._workspace_shown = False
        quiet = {'event_callbacks': SubscriptionEventCallbacks(use_default_callbacks=False)}
        self._command_sub = self.create_subscription(JointState, 'joint_commands',
                                                     self._on_command, COMMAND_QUEUE_DEPTH,
                                                     **quiet)
        self._target_sub = self.create_subscription(PoseStamped, 'target_pose',
                                                    self._on_target_pose, 10, **quiet)
        self._trajectory_sub = self.create_subscription(JointTrajectory, 'joint_trajectory',
                                                        self._on_trajectory, 10, **quiet)
        # Not self._services: rclpy's Node keeps its own list under that name, and the
        # parameter services would drop out of the wait set.
        self._trigger_services = [
            self.create_service(Trigger, f'~/{name}', callback) for name, callback in (
                ('home', self._on_home), ('random', self._on_random), ('set', self._on_set),
                ('workspace', self._on_workspace), ('save', self._on_save))]
        self.add_on_set_parameters_callback(self._on_parameters)

        self._install(robot, self._robot_parameters())
        self._motion_timer = None
        self._state_timer = self.create_timer(
            1.0 / self.get_parameter('publish_rate').value, self._publish_state)
        # Both marker timers sleep when nothing moves: a node idles on its state timer.
        self._marker_timer = self.create_timer(
            1.0 / self.get_parameter('marker_rate').value, self._on_marker_timer)
        self._refresh_timer = self.create_timer(MARKER_REFRESH_PERIOD, self._on_refresh_timer)
        self.get_logger().info(
            f'{robot!r}: {", ".join(robot.joint_names)}; commands on '
            f'{self._command_sub.topic_name}')

    # ------------------------------------------------------------------ parameters
    def _declare_parameters(self):
        """Declare every parameter; fill the table from ``preset`` unless it was given."""
        dynamic = {'dynamic_typing': True}
        self.declare_parameter('preset', 'default', _descriptor('preset'))
        for name in _STRING_ARRAYS + ('theta', 'd', 'a', 'alpha', 'joint_min', 'joint_max'):
            self.declare_parameter(name, [], _descriptor(name, **dynamic))
        self.declare_parameter('convention', 'standard', _descriptor('convention'))
        for name in POSE_PARAMETERS:
            self.declare_parameter(name, [0.0, 0.0, 0.0], _descriptor(name, **dynamic))
        self.declare_parameter('frame_id', 'world', _descriptor('frame_id', read_only=True))
        self.declare_parameter('publish_rate', 10.0, _descriptor('publish_rate',
                                                                 read_only=True, **dynamic))
        self.declare_parameter('marker_rate', 30.0, _descriptor('marker_rate',
                                                                read_only=True, **dynamic))
        self.declare_parameter('show_frames', False, _descriptor('show_frames'))
        self.declare_parameter('show_readout', True, _descriptor('show_readout'))
        self.declare_parameter('workspace_samples', DEFAULT_SAMPLES,
                               _descriptor('workspace_samples', **dynamic))
        self.declare_parameter('max_joint_velocity', 0.0,
                               _descriptor('max_joint_velocity', **dynamic))
        self.declare_parameter('sim_rate', 100.0, _descriptor('sim_rate', read_only=True,
                                                              **dynamic))
        self.declare_parameter('save_path', '', _descriptor('save_path'))
        self.declare_parameter('robot_name', '', _descriptor('robot_name'))
        for name in ROBOT_PARAMETERS + ('publish_rate', 'marker_rate', 'sim_rate',
                                        'workspace_samples'):
            problem = _parameter_error(name, self.get_parameter(name).value)
            if problem:
                raise ValueError(problem)
        if len(self.get_parameter('joint_types').value) == 0:
            self._fill_table(to_radians(preset_parameters(self.get_parameter('preset').value)))
        else:
            self._normalise_numbers()

    def _fill_table(self, values):
        """Set the robot parameters to ``values``, a preset as returned by to_radians."""
        self.set_parameters([Parameter(name, value=values[name]) for name in ROBOT_PARAMETERS])

    def _normalise_numbers(self):
        """Rewrite integer-list parameters as float lists, so param get shows doubles."""
        updates = [Parameter(name, value=_as_numbers(self.get_parameter(name).value))
                   for name in _NUMBER_ARRAYS
                   if any(isinstance(v, int) for v in self.get_parameter(name).value)]
        if updates:
            self.set_parameters(updates)

    def _robot_parameters(self):
        """Return the robot parameters as a plain mapping."""
        return {name: self.get_parameter(name).value for name in ROBOT_PARAMETERS}

    def _robot_from_parameters(self):
        """Return the Robot the current parameters describe; ValueError if they do not."""
        return robot_from_parameters(self._robot_parameters())

    def _on_parameters(self, parameters):
        """Refuse values of the wrong kind; a new preset is loaded into the table after."""
        preset, limits = None, None
        for parameter in parameters:
            problem = _parameter_error(parameter.name, parameter.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
            try:
                if parameter.name == 'preset':
                    preset = to_radians(preset_parameters(parameter.value))
                elif parameter.name == 'max_joint_velocity':
                    limits = velocity_limits(parameter.value, self.robot.dof)
            except ValueError as error:
                return SetParametersResult(successful=False, reason=str(error))
        if preset is not None:
            self._schedule_preset(preset)
        if limits is not None:
            self._set_velocity_limits(limits)
        return SetParametersResult(successful=True)

    def _schedule_preset(self, values):
        """Fill the table with a loaded preset once this parameter callback has returned."""
        self._pending_preset = values
        if self._preset_timer is None:
            self._preset_timer = self.create_timer(0.0, self._apply_pending_preset)

    def _apply_pending_preset(self):
        """Fill the table from the preset set last, if one is waiting."""
        if self._preset_timer is not None:
            self.destroy_timer(self._preset_timer)
            self._preset_timer = None
        values, self._pending_preset = self._pending_preset, None
        if values is not None:
            self._fill_table(values)

    # ------------------------------------------------------------------ robot and state
    def _install(self, robot, parameters):
        """Make ``robot`` (built from ``parameters``) the simulated robot, at home; publish it."""
        self.robot = robot
        self._state_message = JointState(name=list(robot.joint_names))
        self._pose_message = PoseStamped()
        self._pose_message.header.frame_id = self._frame_id
        self._installed_parameters = parameters
        self.q = robot.home.copy()
        self._goal = None
        self._trajectory = None
        self._scene = RobotScene(robot, show_frames=self.get_parameter('show_frames').value,
                                 show_readout=self.get_parameter('show_readout').value)
        self._marker_messages = None
        self._markers_dirty = False
        self._whole_due = False
        urdf = robot_to_urdf(robot, root_link=self._frame_id)
        self._description_pub.publish(String(data=urdf))
        self._publish_markers(rebuild=True)
        self._publish_state()
        if self._workspace_shown:
            self._workspace_pub.publish(MarkerArray(markers=[self._delete_all()]))
            self._workspace_shown = False

    def _publish_state(self):
        """Publish end_effector_pose, joint_states, the transform and manipulability for q."""
        stamp = self.get_clock().now().to_msg()
        wants_manipulability = self._manipulability_pub.get_subscription_count() > 0
        if wants_manipulability:
            transform, jacobian = self.robot.pose_and_jacobian(self.q)
        else:
            transform = self.robot.fk(self.q)
        # One message of each, refilled: publish serialises at once, and building new ones
        # was a tenth of a command's CPU.
        pose, state = self._pose_message, self._state_message
        pose.header.stamp = stamp
        position, orientation = pose.pose.position, pose.pose.orientation
        position.x, position.y, position.z = transform[:3, 3].tolist()
        orientation.x, orientation.y, orientation.z, orientation.w = \
            matrix_to_quaternion(transform[:3, :3]).tolist()
        self._pose_pub.publish(pose)
        state.header.stamp = stamp
        state.position = self.q.tolist()
        self._state_pub.publish(state)
        # These two cost a fifth of a command; a controller streaming at 1 kHz rarely reads them.
        if self._transform_pub.get_subscription_count():
            matrix = Float64MultiArray()
            matrix.layout.dim = self._matrix_layout
            matrix.data = transform.ravel().tolist()
            self._transform_pub.publish(matrix)
        if wants_manipulability:
            self._manipulability_pub.publish(
                Float64(data=self.robot.manipulability(self.q, jacobian=jacobian)))

    def _move_to(self, q):
        """Take configuration ``q`` (inside the limits) and publish the new state."""
        self.q = q
        # With no one watching, the first refresh after someone subscribes brings the
        # latched array up to date.
        if not self._markers_dirty and self._marker_pub.get_subscription_count():
            self._markers_dirty = True
            self._marker_timer.reset()
        self._publish_state()
        # The periodic republish is for a robot at rest: while states go out faster than
        # publish_rate, it waits.
        self._state_timer.reset()

    @property
    def _heading(self):
        """Return where the robot is going: its goal under speed limits, else where it is."""
        return self.q if self._goal is None else self._goal

    def _command_to(self, q):
        """Take ``q`` (inside the limits) as the new target: at once, or at the speed limits."""
        self._trajectory = None
        if self._instantaneous:
            self._goal = None
            self._move_to(q)
        else:
            self._goal = q
            self._wake_motion()

    def _on_command(self, message):
        """Apply a joint_commands JointState, then those already queued behind it."""
        self._apply_command(message)
        # When the executor has fallen behind, the queue drains here at the cost of a take
        # each, instead of an executor wake-up each (most of a command's CPU).
        for _ in range(COMMAND_QUEUE_DEPTH):
            queued = _take_queued(self._command_sub)
            if queued is None:
                break
            self._apply_command(queued)

    def _apply_command(self, message):
        """Apply a joint_commands JointState, or refuse it whole with a warning."""
        try:
            outcome = interpret_command(self.robot, self._heading, message.name,
                                        message.position)
        except CommandRefused as refusal:
            self.get_logger().warning(f'joint_commands refused: {refusal}',
                                      throttle_duration_sec=WARN_PERIOD)
            return
        if outcome.unknown_names:
            self.get_logger().warning(
                f"joint_commands: skipped unknown joint(s) {', '.join(outcome.unknown_names)}",
                throttle_duration_sec=WARN_PERIOD)
        if outcome.clamped:
            self.get_logger().warning(
                f'joint_commands clamped to the limits: {outcome.clamp_report(self.robot)}',
                throttle_duration_sec=WARN_PERIOD)
        self._command_to(outcome.q)

    def _on_target_pose(self, message):
        """Move to an IK solution for a target_pose from the current configuration, if any."""
        frame = message.header.frame_id
        if frame and frame != self._frame_id:
            self.get_logger().warning(
                f"target_pose refused: frame '{frame}' is not frame_id '{self._frame_id}'",
                throttle_duration_sec=WARN_PERIOD)
            return
        p, o = message.pose.position, message.pose.orientation
        quaternion = np.array([o.x, o.y, o.z, o.w])
        target = np.eye(4)
        target[:3, 3] = p.x, p.y, p.z
        norm = np.linalg.norm(quaternion)
        if not (np.all(np.isfinite(target)) and math.isfinite(norm) and norm > 1e-6):
            self.get_logger().warning('target_pose refused: a NaN or infinite position, or a '
                                      'zero or non-finite quaternion',
                                      throttle_duration_sec=WARN_PERIOD)
            return
        target[:3, :3] = quaternion_to_matrix(quaternion)
        result = self.robot.ik(target, q0=self._heading)
        if not result.success:
            self.get_logger().warning(
                f'target_pose unreachable, the robot stays where it is: residual '
                f'{result.position_error:.3g} m, {result.orientation_error:.3g} rad',
                throttle_duration_sec=WARN_PERIOD)
            return
        self._command_to(result.q)

    def _on_trajectory(self, message):
        """Follow a joint_trajectory from now (or its stamp); an empty one stops the current."""
        if not message.points:
            self._trajectory = None
            self.get_logger().info('joint_trajectory with no points: stopped')
            return
        try:
            trajectory = Trajectory(
                self.robot, list(message.joint_names),
                [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                 for p in message.points],
                [list(p.positions) for p in message.points],
                [list(p.velocities) for p in message.points])
        except TrajectoryRefused as refusal:
            self.get_logger().warning(f'joint_trajectory refused: {refusal}',
                                      throttle_duration_sec=WARN_PERIOD)
            return
        if trajectory.clamped:
            self.get_logger().warning('joint_trajectory clamped to the limits: '
                                      + '; '.join(trajectory.clamped),
                                      throttle_duration_sec=WARN_PERIOD)
        stamp = message.header.stamp
        start = stamp.sec * 10 ** 9 + stamp.nanosec or self.get_clock().now().nanoseconds
        self._goal = None
        self._trajectory = (trajectory, start, self.q[trajectory.joints].copy())
        self._wake_motion()

    # ------------------------------------------------------------------ motion
    def _set_velocity_limits(self, limits):
        """Take per-joint speed limits (inf = none) for the motion toward targets."""
        self._velocity_limits = limits
        self._instantaneous = bool(np.all(np.isinf(limits)))

    def _wake_motion(self):
        """Create the sim_rate motion timer, if it is not running."""
        if self._motion_timer is None:
            self._last_step = time.monotonic() - self._sim_period
            self._motion_timer = self.create_timer(self._sim_period, self._on_motion_timer)

    def _stop_motion_timer(self):
        """Destroy the motion timer: nothing moves until the next target."""
        if self._motion_timer is not None:
            self.destroy_timer(self._motion_timer)
            self._motion_timer = None

    def _on_motion_timer(self):
        """Step toward the goal, or along the trajectory, within the speed limits."""
        now = time.monotonic()
        dt = min(now - self._last_step, 5.0 * self._sim_period)
        self._last_step = now
        finished = False
        if self._trajectory is not None:
            trajectory, start, start_values = self._trajectory
            elapsed = (self.get_clock().now().nanoseconds - start) * 1e-9
            desired = self.q.copy()
            desired[trajectory.joints] = trajectory.setpoint(elapsed, start_values)
            desired = self.robot.clamp(desired)
            finished = elapsed >= trajectory.duration
        elif self._goal is not None:
            desired = self._goal
        else:
            self._stop_motion_timer()
            return
        q = step_toward(self.q, desired, self._velocity_limits, dt)
        if not np.array_equal(q, self.q):
            self._move_to(q)
        if np.array_equal(q, desired) and (self._trajectory is None or finished):
            self._goal = None
            self._trajectory = None
            self._stop_motion_timer()

    # ------------------------------------------------------------------ markers
    def _on_refresh_timer(self):
        """Have the marker timer publish every marker, once a second while anyone listens."""
        if self._marker_pub.get_subscription_count():
            self._whole_due = True
            if self._marker_timer.is_canceled():
                self._marker_timer.reset()

    def _on_marker_timer(self):
        """Publish what moved (or everything, when due), at most marker_rate; else sleep."""
        if self._markers_dirty or self._whole_due:
            self._publish_markers(rebuild=False, whole=self._whole_due)
        else:
            self._marker_timer.cancel()

    def _publish_markers(self, rebuild, whole=True):
        """
        Publish robot_markers: on ``rebuild`` a DELETEALL first and new messages.

        Otherwise the messages are updated in place; unless ``whole``, the static ones (room,
        base) are left out, since RViz keeps a marker until it is replaced or deleted. A
        late joiner thus has the whole robot within MARKER_REFRESH_PERIOD.
        """
        specs = self._scene.markers(self.q)
        if rebuild or self._marker_messages is None:
            self._marker_messages = [self._marker_message(spec) for spec in specs]
            markers = [self._delete_all()] + self._marker_messages
            whole = True
        else:
            markers = []
            for message, spec in zip(self._marker_messages, specs):
                if whole or not spec.static:
                    self._update_marker(message, spec, spec.moving_points)
                    markers.append(message)
        stamp = self.get_clock().now().to_msg()
        for marker in markers:
            marker.header.stamp = stamp
        self._marker_pub.publish(MarkerArray(markers=markers))
        self._markers_dirty = False
        if whole:
            self._whole_due = False

    def _delete_all(self):
        """Return a DELETEALL Marker in frame_id."""
        delete_all = Marker(action=Marker.DELETEALL)
        delete_all.header.frame_id = self._frame_id
        return delete_all

    def _marker_message(self, spec):
        """Return a new Marker message for a MarkerSpec."""
        marker = Marker()
        marker.header.frame_id = self._frame_id
        marker.ns = spec.ns
        marker.id = spec.id
        marker.type = _MARKER_TYPES[spec.kind]
        marker.action = Marker.ADD
        marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
        marker.color = ColorRGBA(r=spec.color[0], g=spec.color[1], b=spec.color[2],
                                 a=spec.color[3])
        if spec.colors is not None:
            marker.colors = [ColorRGBA(r=r, g=g, b=b, a=a)
                             for r, g, b, a in np.asarray(spec.colors, dtype=float).tolist()]
        self._update_marker(marker, spec, spec.points is not None)
        return marker

    @staticmethod
    def _update_marker(marker, spec, with_points):
        """Copy the pose and text of ``spec``, and its points ``with_points``, into ``marker``."""
        pose = marker.pose
        pose.position.x, pose.position.y, pose.position.z = spec.pose[:3, 3].tolist()
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = \
            matrix_to_quaternion(spec.pose[:3, :3]).tolist()
        if with_points:
            marker.points = [Point(x=x, y=y, z=z) for x, y, z in spec.points.tolist()]
        if spec.text is not None:
            marker.text = spec.text

    # ------------------------------------------------------------------ services
    def _on_home(self, request, response):
        """~/home: move to the home configuration."""
        self._command_to(self.robot.home.copy())
        response.success = True
        response.message = f'home: {self._describe(self.robot.home)}'
        return response

    def _on_random(self, request, response):
        """~/random: move to a configuration drawn uniformly inside the limits."""
        q = self.robot.random(self._rng)
        self._command_to(q)
        response.success = True
        response.message = f'random: {self._describe(q)}'
        return response

    def _on_set(self, request, response):
        """~/set, the seed's Set button: build the robot from the parameters and go home."""
        if self._pending_preset is not None:
            self._apply_pending_preset()
        parameters = self._robot_parameters()
        try:
            robot = robot_from_parameters(parameters)
            limits = velocity_limits(self.get_parameter('max_joint_velocity').value, robot.dof)
        except ValueError as error:
            response.success = False
            response.message = f'set refused, the running robot is unchanged: {error}'
            self.get_logger().warning(response.message)
            return response
        self._set_velocity_limits(limits)
        self._install(robot, parameters)
        response.success = True
        response.message = f'set: {robot!r}, home {self._describe(self.q)}'
        self.get_logger().info(response.message)
        return response

    def _on_workspace(self, request, response):
        """~/workspace: sample the reachable positions; publish them on workspace_markers."""
        workspace = sample_workspace(self.robot, self.get_parameter('workspace_samples').value,
                                     self._rng)
        marker = self._marker_message(workspace_spec(workspace, self._scene.size))
        marker.header.stamp = self.get_clock().now().to_msg()
        self._workspace_pub.publish(MarkerArray(markers=[self._delete_all(), marker]))
        self._workspace_shown = True
        response.success = True
        response.message = f'workspace: {workspace.describe()}'
        return response

    def _on_save(self, request, response):
        """~/save: write the running robot as a params file; answer with its path."""
        name = self.get_parameter('robot_name').value or os.path.splitext(
            os.path.basename(self.get_parameter('preset').value))[0] or 'robot'
        path = self.get_parameter('save_path').value or os.path.join(
            '~', '.ros', 'dh_robot_sim', f'{name}.yaml')
        saved = datetime.datetime.now().astimezone().isoformat(timespec='seconds')
        header = (f'# {name}: {self.robot!r}, saved by dh_sim_node ~/save at {saved}.\n'
                  f'# Load it with --params-file or -p preset:=<this file>.\n')
        try:
            response.message = write_parameters_file(self._installed_parameters, path,
                                                     node_name='/**', header=header)
        except (OSError, ValueError) as error:
            response.success = False
            response.message = f'save failed: {error}'
            self.get_logger().warning(response.message)
            return response
        response.success = True
        self.get_logger().info(f'saved {self.robot!r} to {response.message}')
        return response

    def _describe(self, q):
        """Return ``name=value`` pairs of a configuration (rad / m), 6 significant digits."""
        return ', '.join(f'{name}={value:.6g}' for name, value in zip(self.robot.joint_names, q))


def _take_queued(subscription):
    """Return the next message queued on ``subscription`` without the executor, or None."""
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    return None if taken is None else taken[0]


def main(args=None):
    """Run dh_sim_node until Ctrl-C or SIGTERM; return 0, or 1 for a bad start-up robot."""
    rclpy.init(args=args)
    node = None
    try:
        node = DhSimNode()
        rclpy.spin(node)
    except StartupError as error:
        get_logger(NODE_NAME).error(str(error))
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""
dh_sim_node: the D-H simulator in a ROS 2 graph; messages in, the simulator's outcomes out.

Parameters become a Robot, JointState commands become configurations, and the state
goes out as joint_states, end_effector_pose, end_effector_transform, manipulability,
robot_markers and robot_description. All names are relative, so a namespace keeps robots
apart. The robot's state and every rule are the pure core's: dh_robot_sim.simulator holds
them; this node turns messages into its calls and its outcomes into messages and logs.
"""

import math
import sys
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .collision_monitor import CollisionMonitor
from .compat import guard_clock, quiet_publisher, quiet_subscription, take_queued
from .conversions import answer_trigger, stamp_seconds
from .helper import Handoff, Later
from .lifecycle import init_or_report, run_node, shortened, StartupError
from .marker_publisher import MarkerPublisher
from .node_parameters import NodeParameters
from .parameter_server import ParameterServer
from .qos import COMMAND_QUEUE_DEPTH, DEFAULT_DEPTH, LATCHED
from .state_publisher import StatePublisher
from .tf_publisher import tf_available, TfPublisher
from .trajectory_action import actions_available, TrajectoryServer
from .workspace_server import WorkspaceServer
from ..bodies import BodyModel
from ..collision_guard import CollisionGuard, describe_contact
from ..commands import CommandRefused, interpret_target
from ..concurrency import IK_TIME_BUDGET, SWITCH_INTERVAL
from ..markers import RobotScene
from ..motion import velocity_limits
from ..parameters import collision_mode
from ..presets import save_header, save_target, Saves
from ..simulator import Outcome, Simulator
from ..urdf import robot_to_urdf

NODE_NAME = 'dh_sim_node'
WARN_PERIOD = 1.0


class DhSimNode(Node):
    """The simulator node. Raises StartupError when the start-up table is not a robot."""

    def __init__(self, **kwargs):
        # The parameter services are ParameterServer's, on a thread of their own.
        super().__init__(NODE_NAME, start_parameter_services=False, **kwargs)
        try:
            self._build()
        except BaseException:  # a bad table, or a Ctrl-C or SIGTERM while the node is built
            self.destroy_node()
            raise

    def _build(self):
        """Check the parameters, start the helper threads, then open the topics and services."""
        self._later = Later(self)
        self._logged = {}  # the last time (monotonic s) a line of each kind went out
        robot, limits = self._start_up_robot()
        self._value = self._parameters_of.value
        self._frame_id = self._value('frame_id')
        self._rng = np.random.default_rng()
        self._saves = Saves()
        self._parameter_server = ParameterServer(self, lambda text: self._warn(
            'parameter request refused', text))
        if self._parameters_of.rclpy_parameters.get('use_sim_time'):
            guard_clock(self, lambda text: self._warn('/clock refused', text))
            self.get_logger().info('use_sim_time: the motion, the rates and the stamps follow '
                                   '/clock; nothing moves until it is published')
        bodies = self._bodies_of(robot)
        self.simulator = Simulator(robot, bodies, limits, 1.0 / self._value('sim_rate'),
                                   CollisionGuard(*self._collision_settings()))
        self._motion_timer = None
        self._state = StatePublisher(self, self._frame_id)
        self._tf = TfPublisher(self, self._value('frame_prefix')) \
            if self._value('publish_tf') and tf_available() else None
        self._trajectories = self._trajectory_server()
        self._description_pub = self.create_publisher(String, 'robot_description', LATCHED,
                                                      **quiet_publisher())
        self._markers = MarkerPublisher(self, self._frame_id, self._value('marker_rate'),
                                        lambda: self.q, lambda: self.simulator.guard.colliding)
        self._collisions = CollisionMonitor(self, self.simulator.guard, self._frame_id,
                                            self._warn, lambda: self._note_check(
                                                *self.simulator.guard.recheck()))
        self._workspace = WorkspaceServer(self, self._workspace_snapshot, self.create_publisher(
            MarkerArray, 'workspace_markers', LATCHED, **quiet_publisher()))
        self._command_sub = self.create_subscription(
            JointState, 'joint_commands', self._on_command, COMMAND_QUEUE_DEPTH,
            **quiet_subscription())
        self.create_subscription(PoseStamped, 'target_pose', self._on_target_pose,
                                 DEFAULT_DEPTH, **quiet_subscription())
        # Not self._services: rclpy's Node keeps its own list under that name, and the
        # parameter services would drop out of the wait set.
        self._trigger_services = [
            self.create_service(Trigger, f'~/{name}', callback) for name, callback in (
                ('home', self._on_home), ('random', self._on_random), ('set', self._on_set),
                ('save', self._on_save))]
        self._install(robot, self._parameters_of.robot_parameters(), Outcome(moved=True))
        self._state_timer = self.create_timer(1.0 / self._value('publish_rate'),
                                              self._publish_state)
        # Their threads serve peers at once: only now is there a robot to serve.
        self._workspace.start()
        self._trajectories.start()
        self.get_logger().info(shortened(f'{robot!r}: {", ".join(robot.joint_names)}; commands '
                                         f'on {self._command_sub.topic_name}'))

    def _start_up_robot(self):
        """Return (the start-up Robot, its speed limits); StartupError when there is none."""
        self._parameters_of = NodeParameters(
            self, self._later, None, lambda limits: self.simulator.set_limits(limits),
            self._recheck_collisions, self._publish_description)
        try:
            robot = self._parameters_of.declare()
            return robot, velocity_limits(self._parameters_of.value('max_joint_velocity'),
                                          robot.dof)
        except ValueError as error:
            raise StartupError(shortened(str(error)))
        except Exception as error:  # noqa: B902 - rclpy's parameter exceptions vary by distro
            if not self.context.ok():  # a signal ended the context: an ending, not a bad table
                raise
            raise StartupError(shortened(f'{type(error).__name__}: {error}'.splitlines()[0]))

    def _trajectory_server(self):
        """Return the TrajectoryServer: joint_trajectory, and JTC's topic and action."""
        controller = self._value('controller_name')
        server = TrajectoryServer(
            self, ['joint_trajectory'] + ([f'{controller}/joint_trajectory'] if controller
                                          else []),
            controller if actions_available() else '', Handoff(self), self._value,
            lambda kind, detail: self._warn(kind, detail))
        missing = [(package, lost) for package, wanted, available, lost in (
            ('control_msgs', controller, actions_available(), 'no FollowJointTrajectory'),
            ('tf2_msgs', self._value('publish_tf'), tf_available(), 'no /tf'))
            if wanted and not available]
        if missing:
            self.get_logger().warning(
                f"{' and '.join(p for p, _ in missing)} not installed: "
                f"{', '.join(lost for _, lost in missing)} (on the PyPI route `make build` "
                'builds them; see interfaces/README.md)')
        return server

    def _collision_settings(self):
        return collision_mode(self._value('collision_check')), self._value('collision_floor')

    def _bodies_of(self, robot):
        """Return the BodyModel of ``robot`` at link_radius: its markers, URDF and checks."""
        return BodyModel(robot, float(self._value('link_radius')) or None)

    # ------------------------------------------------------------------ robot and state
    @property
    def robot(self):
        """Return the simulated Robot."""
        return self.simulator.robot

    @property
    def q(self):
        """Return the simulated robot's configuration (rad / m)."""
        return self.simulator.q

    def _install(self, robot, parameters, installed):
        """
        Publish ``robot`` (built from ``parameters``), just installed in the simulator.

        ``installed``: the Outcome of installing it.
        """
        self._workspace.clear(self._frame_id)
        self._state.install(robot)
        self._installed_parameters = parameters
        self._parameters_of.dof = robot.dof
        # Each of the URDF, the markers and /tf_static of 100 joints is up to 13 ms of
        # Python: they go out from turns of their own, after this state.
        self._later.run('description', self._publish_description)
        self._later.run('ik starts', lambda: self.robot.prepare_ik())
        if self._tf is not None:
            self._tf.install(robot, self._frame_id)
            self._later.run('tf static', self._tf.publish_static)
        self._markers.install(RobotScene(robot, show_frames=self._value('show_frames'),
                                         show_readout=self._value('show_readout'),
                                         bodies=self.simulator.bodies))
        self.apply(installed)

    def _publish_description(self):
        """Publish the URDF of the robot, with its joints' speed limits, on robot_description."""
        self._description_pub.publish(String(data=robot_to_urdf(
            self.robot, root_link=self._frame_id, velocity_limits=self.simulator.motion.limits,
            bodies=self.simulator.bodies)))

    def _publish_state(self):
        """Publish the state at q: pose, joint_states, /tf, collision_distance."""
        stamp = self._state.publish(self.q)
        if self._tf is not None:
            self._tf.publish(self.q, stamp)
        self._note_check(*self.simulator.guard.check_due())
        self._collisions.publish()

    def _note_check(self, changed, words):
        if changed:
            self._markers.moved()
        if words:
            self._warn('collision', words)

    def _recheck_collisions(self):
        """Check q again: collision_check or collision_floor was set, or the cell changed."""
        self.simulator.guard.configure(*self._collision_settings())
        self._note_check(*self.simulator.guard.recheck())
        self._publish_state()

    def apply(self, outcome):
        """
        Carry out what an Outcome of the simulator says: state, warnings, goals, motion.

        The state goes out first, then its collision check, so a check never delays it.
        """
        if outcome.moved:
            self._markers.moved()
            stamp = self._state.publish(self.q)
            if self._tf is not None:
                self._tf.publish(self.q, stamp)
            for kind, words in self.simulator.check():
                self._warn(kind, words)
            self._collisions.publish()
            # The periodic republish is for a robot at rest: while states go out faster than
            # publish_rate, it waits.
            if getattr(self, '_state_timer', None) is not None:
                self._state_timer.reset()
        for kind, words in outcome.notes:
            self._warn(kind, words)
        self._trajectories.report(outcome.ended)
        self._trajectories.observe(outcome)
        if outcome.moving and self._motion_timer is None:
            self._motion_timer = self.create_timer(self.simulator.motion.period,
                                                   self._on_motion_timer)
        return outcome

    def _on_motion_timer(self):
        """Step toward the goal, or along the trajectory, within the speed limits."""
        outcome = self.apply(self.simulator.step(self.now()))
        if not outcome.moving and self._motion_timer is not None:
            self.destroy_timer(self._motion_timer)
            self._motion_timer = None

    def now(self):
        """Return the time (s) on the node's clock: the motion's, and the stamps'."""
        return self.get_clock().now().nanoseconds * 1e-9

    # ------------------------------------------------------------------ logging
    def _warn(self, kind, detail):
        """
        Log ``kind: detail`` as a warning, at most once a WARN_PERIOD for each kind.

        ``detail`` may be a function giving it, so that a line throttled away costs the
        command path nothing to write.
        """
        if self._due(kind):
            detail = detail() if callable(detail) else detail
            self.get_logger().warning(shortened(f'{kind}: {detail}'))

    def info(self, kind, detail):
        """Log ``kind: detail`` as an INFO line, at most once a WARN_PERIOD for each kind."""
        if self._due(kind):
            self.get_logger().info(shortened(f'{kind}: {detail}'))

    def _due(self, kind):
        """Return whether a line of ``kind``, one of the node's own words, may go out now."""
        now = time.monotonic()
        if now - self._logged.get(kind, -math.inf) < WARN_PERIOD:
            return False
        self._logged[kind] = now
        return True

    # ------------------------------------------------------------------ subscriptions
    def _on_command(self, message):
        """Apply a joint_commands JointState, then those already queued behind it."""
        self._apply_command(message)
        # A backlog drains here at the cost of a take each, instead of an executor wake-up.
        for _ in range(COMMAND_QUEUE_DEPTH):
            queued = take_queued(self._command_sub)
            if queued is None:
                break
            self._apply_command(queued)

    def _apply_command(self, message):
        """Apply a joint_commands JointState, or refuse it whole with a warning."""
        outcome = self.simulator.command(message.name, message.position)
        if outcome.refusal is not None:
            self._warn('joint_commands refused', outcome.refusal)
        self.apply(outcome)

    def _on_target_pose(self, message):
        """Move to an IK solution for a target_pose from the current configuration, if any."""
        p, o = message.pose.position, message.pose.orientation
        try:
            target = interpret_target(message.header.frame_id, self._frame_id,
                                      (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))
        except CommandRefused as refusal:
            self._warn('target_pose refused', refusal)
            return
        outcome = self.simulator.target(target, IK_TIME_BUDGET)
        if outcome.refusal is not None:
            self._warn('target_pose unreachable, the robot stays where it is', outcome.refusal)
        self.apply(outcome)

    def follow_trajectory_arrays(self, arrays, stamp, what):
        """
        Follow a trajectory (from trajectory_arrays) from ``stamp``, or now for a zero one.

        Refused with a warning when it is not a trajectory of this robot; ``what`` names
        it to a goal it takes over.
        """
        start = stamp_seconds(stamp) if stamp.sec or stamp.nanosec else self.now()
        outcome = self.simulator.follow(arrays, start, what)
        if outcome.refusal is not None:
            self._warn('joint_trajectory refused', outcome.refusal)
        self.apply(outcome)

    # ------------------------------------------------------------------ services
    def _on_home(self, request, response):
        """~/home: move to the home configuration."""
        return self._answer_move(response, 'home', self.simulator.home())

    def _on_random(self, request, response):
        """~/random: move to a configuration drawn uniformly inside the limits, collision-free."""
        return self._answer_move(response, 'random', self.simulator.random(self._rng))

    def _answer_move(self, response, service, outcome):
        """
        Answer ~/``service`` with what its Outcome did.

        Success with q once there; with "heading for" the target while it moves at the
        speed limits; failure, with where the robot stopped and the pair ahead, after a
        protective stop, or with the refusal.
        """
        self.apply(outcome)
        if outcome.refusal is not None:
            return answer_trigger(response, False, f'{service}: {outcome.refusal}; the robot '
                                  'stays')
        target = self._describe(outcome.target)
        if outcome.stopped is not None:
            return answer_trigger(response, False, shortened(
                f'{service}: stopped short at {self._describe(self.q)} by a protective stop, '
                f'{describe_contact(outcome.stopped)} ahead; the target was {target}'))
        if outcome.moving:
            return answer_trigger(response, True, shortened(
                f'{service}: heading for {target} at the joint speed limits'))
        return answer_trigger(response, True, f'{service}: {target}')

    def _on_set(self, request, response):
        """~/set, the seed's Set button: build the robot from the parameters and go home."""
        try:
            robot, parameters = self._parameters_of.robot()
            limits = velocity_limits(self._value('max_joint_velocity'), robot.dof)
            bodies = self._bodies_of(robot)
            problem = self.simulator.install_refusal(bodies)
            if problem:
                raise ValueError(problem)
        except ValueError as error:
            kind = 'set refused, the running robot is unchanged'
            self._warn(kind, error)
            return answer_trigger(response, False, shortened(f'{kind}: {error}'))
        self.simulator.set_limits(limits)
        self._install(robot, parameters, self.simulator.install(robot, bodies))
        detail = f'{robot!r}, home {self._describe(self.q)}'
        self.info('set', detail)
        return answer_trigger(response, True, f'set: {detail}')

    def _workspace_snapshot(self):
        """Return what ~/workspace samples: (bodies, samples, frame_id, dot size, free only)."""
        return (self.simulator.bodies, self._value('workspace_samples'), self._frame_id,
                self._markers.scene.size, bool(self._value('workspace_collision_free')))

    def _on_save(self, request, response):
        """~/save: write the running robot as a params file; answer with its path."""
        save_path = self._value('save_path')
        name, path = save_target(self._value('robot_name'), self._value('preset'), save_path)
        try:
            written = self._saves.save(self._installed_parameters, path,
                                       save_header(name, self.robot),
                                       create_folder=not save_path)
        except (ValueError, OSError) as error:
            kind = 'save refused' if isinstance(error, ValueError) else 'save failed'
            self._warn(kind, error)
            return answer_trigger(response, False, shortened(f'{kind}: {error}'))
        self.info('saved', f'{self.robot!r} to {written}')
        return answer_trigger(response, True, written)

    def destroy_node(self):
        """Stop the trajectory, ~/workspace and parameter threads, then destroy the node."""
        for helper in ('_trajectories', '_workspace', '_parameter_server'):
            if getattr(self, helper, None) is not None:
                getattr(self, helper).destroy()
                setattr(self, helper, None)
        return super().destroy_node()

    def _describe(self, q):
        """Return ``name=value`` pairs of a configuration (rad / m), 6 significant digits."""
        return ', '.join(f'{name}={value:.6g}' for name, value in zip(self.robot.joint_names, q))


def main(args=None):
    """Run dh_sim_node until Ctrl-C or SIGTERM; return 0, or 1 for a bad start-up robot."""
    if not init_or_report(NODE_NAME, args):
        return 1
    sys.setswitchinterval(SWITCH_INTERVAL)
    return run_node(NODE_NAME, DhSimNode)


if __name__ == '__main__':
    sys.exit(main())

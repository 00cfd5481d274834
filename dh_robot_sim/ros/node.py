"""
dh_sim_node: the D-H simulator in a ROS 2 graph; messages in, the simulator's outcomes out.

Parameters become a Robot, JointState commands become configurations, and the state
goes out as joint_states, end_effector_pose, end_effector_transform, manipulability,
robot_markers and robot_description. All names are relative, so a namespace keeps robots
apart. The robot's state and every rule are the pure core's: dh_robot_sim.simulator holds
them; this node turns messages into its calls and its outcomes into messages and logs.
"""

import sys

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from .collision_monitor import CollisionMonitor
from .compat import guard_clock, quiet_publisher, quiet_subscription, take_queued
from .controllers import Controllers, ControllersFile
from .conversions import stamp_seconds
from .helper import Handoff, Later, stop_helpers_of
from .lifecycle import init_or_report, run_node, shortened, ThrottledLog
from .marker_publisher import MarkerPublisher
from .node_parameters import NodeParameters
from .node_services import TriggerServices
from .parameter_server import ParameterServer
from .qos import COMMAND_QUEUE_DEPTH, DEFAULT_DEPTH, LATCHED
from .state_publisher import StatePublisher
from .tf_publisher import tf_available, TfPublisher
from .trajectory_action import actions_available, TrajectoryServer
from .workspace_server import WorkspaceServer
from ..bodies import BodyModel
from ..collision_guard import CollisionGuard
from ..commands import CommandRefused, interpret_target
from ..concurrency import IK_TIME_BUDGET, SWITCH_INTERVAL
from ..markers import RobotScene
from ..parameters import collision_mode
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
        self.log = ThrottledLog(self.get_logger(), WARN_PERIOD)
        self._warn = self.log.warn
        self.settings = NodeParameters(
            self, self._later, lambda limits: self.simulator.set_limits(limits),
            self._recheck_collisions, self._publish_description)
        robot, limits = self.settings.start_up()
        self.value = self.settings.value
        self._frame_id = self.value('frame_id')
        self._parameter_server = ParameterServer(self, lambda text: self._warn(
            'parameter request refused', text))
        if self.settings.rclpy_parameters.get('use_sim_time'):
            guard_clock(self, lambda text: self._warn('/clock refused', text))
            self.get_logger().info('use_sim_time: the motion, the rates and the stamps follow '
                                   '/clock; nothing moves until it is published')
        bodies = self.bodies_of(robot)
        self.simulator = Simulator(robot, bodies, limits, 1.0 / self.value('sim_rate'),
                                   CollisionGuard(*self._collision_settings()))
        self._motion_timer = self._state_timer = None
        self._state = StatePublisher(self, self._frame_id)
        self._tf = TfPublisher(self, self.value('frame_prefix')) \
            if self.value('publish_tf') and tf_available() else None
        listed = ControllersFile()
        controller = listed.trajectory_controller(self.value('controller_name'))
        self._trajectories = self._trajectory_server(controller)
        # no trajectory controller without its action (control_msgs not installed)
        self._controllers = Controllers(
            self, self._trajectories, self._state, controller if actions_available() else '',
            self.value('sim_rate'), listed, self.value('inactive_controllers'))
        self._description_pub = self.create_publisher(String, 'robot_description', LATCHED,
                                                      **quiet_publisher())
        self._markers = MarkerPublisher(self, self._frame_id, self.value('marker_rate'),
                                        lambda: self.q, lambda: self.simulator.guard.colliding)
        self._collisions = CollisionMonitor(self, self.simulator.guard, self._frame_id,
                                            self._warn, self._cell_changed)
        self._workspace = WorkspaceServer(self, self._workspace_snapshot, self.create_publisher(
            MarkerArray, 'workspace_markers', LATCHED, **quiet_publisher()))
        self._command_sub = self.create_subscription(
            JointState, 'joint_commands', self._on_command, COMMAND_QUEUE_DEPTH,
            **quiet_subscription())
        self.create_subscription(PoseStamped, 'target_pose', self._on_target_pose,
                                 DEFAULT_DEPTH, **quiet_subscription())
        self._triggers = TriggerServices(self)
        self.install(robot, self.settings.robot_parameters(), Outcome(moved=True))
        self._state_timer = self.create_timer(1.0 / self.value('publish_rate'),
                                              self._publish_state)
        # Their threads serve peers at once: only now is there a robot to serve.
        self._workspace.start()
        self._collisions.start()
        self._trajectories.start()
        self._controllers.start()
        self.get_logger().info(shortened(f'{robot!r}: {", ".join(robot.joint_names)}; commands '
                                         f'on {self._command_sub.topic_name}'))

    def _trajectory_server(self, controller):
        """Return the TrajectoryServer: joint_trajectory, and the topic and action of JTC."""
        topics = ['joint_trajectory'] + ([f'{controller}/joint_trajectory'] if controller else [])
        server = TrajectoryServer(self, topics, controller if actions_available() else '',
                                  Handoff(self), self._warn)
        missing = missing_packages(controller, self.value('publish_tf'))
        if missing:
            self.get_logger().warning(missing)
        return server

    def _collision_settings(self):
        return collision_mode(self.value('collision_check')), self.value('collision_floor')

    def bodies_of(self, robot):
        """Return the BodyModel of ``robot`` at link_radius: its markers, URDF and checks."""
        return BodyModel(robot, float(self.value('link_radius')) or None)

    # ------------------------------------------------------------------ robot and state
    @property
    def robot(self):
        """Return the simulated Robot."""
        return self.simulator.robot

    @property
    def q(self):
        """Return the simulated robot's configuration (rad / m)."""
        return self.simulator.q

    def install(self, robot, parameters, installed):
        """
        Publish ``robot`` (built from ``parameters``), just installed in the simulator.

        ``installed``: the Outcome of installing it.
        """
        self._workspace.clear(self._frame_id)
        self._state.install(robot)
        self.installed_parameters = parameters
        self.settings.dof = robot.dof
        if self._state_timer is not None:  # a ~/set: the start-up's controllers are new
            self._controllers.install(robot)
        # Each of the URDF, the markers and /tf_static of 100 joints is up to 13 ms of
        # Python: they go out from turns of their own, after this state.
        self._later.run('description', self._publish_description)
        self._later.run('ik starts', lambda: self.simulator.ik_solver.prepare())
        if self._tf is not None:
            self._tf.install(robot, self._frame_id)
            self._later.run('tf static', self._tf.publish_static)
        self._markers.install(RobotScene(robot, show_frames=self.value('show_frames'),
                                         show_readout=self.value('show_readout'),
                                         bodies=self.simulator.bodies))
        self.apply(installed)

    def _publish_description(self):
        """Publish the URDF of the robot, with its joints' speed limits, on robot_description."""
        self._description_pub.publish(String(data=robot_to_urdf(
            self.robot, root_link=self._frame_id, velocity_limits=self.simulator.motion.limits,
            bodies=self.simulator.bodies)))

    def _publish_state(self, moved=False):
        """
        Publish the state at q: pose, joint_states, /tf, then collision_distance.

        ``moved``: q is new, and checked once its state is out, so a check never delays it;
        else a check put off (an expensive one, see CollisionGuard) is made if it is due.
        """
        stamp = self._state.publish(self.q)
        if self._tf is not None:
            self._tf.publish(self.q, stamp)
        if moved:
            for kind, words in self.simulator.check():
                self._warn(kind, words)
        else:
            self._note_check(*self.simulator.guard.check_due())
        self._collisions.publish()

    def _note_check(self, changed, words):
        if changed:
            self._markers.moved()
        if words:
            self._warn('collision', words)

    def _cell_changed(self):
        self._note_check(*self.simulator.guard.recheck())

    def _recheck_collisions(self):
        """Check q again: collision_check or collision_floor was set."""
        self.simulator.guard.configure(*self._collision_settings())
        self._cell_changed()
        self._publish_state()

    def apply(self, outcome):
        """Carry out what an Outcome of the simulator says: state, warnings, goals, motion."""
        if outcome.moved:
            self._markers.moved()
            self._publish_state(moved=True)
            # The periodic republish is for a robot at rest: while states go out faster than
            # publish_rate, it waits.
            if self._state_timer is not None:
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

    # ------------------------------------------------------------------ subscriptions
    def _on_command(self, message):
        """Apply a joint_commands JointState, then those already queued behind it."""
        self.command(message.name, message.position, 'joint_commands')
        # A backlog drains here at the cost of a take each, instead of an executor wake-up.
        for _ in range(COMMAND_QUEUE_DEPTH):
            queued = take_queued(self._command_sub)
            if queued is None:
                break
            self.command(queued.name, queued.position, 'joint_commands')

    def command(self, names, positions, source):
        """Command the joints ``names`` to ``positions``; refuse it whole, naming ``source``."""
        outcome = self.simulator.command(names, positions)
        if outcome.refusal is not None:
            self._warn(f'{source} refused', outcome.refusal)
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

    def _workspace_snapshot(self):
        """Return what ~/workspace samples: (bodies, samples, frame_id, dot size, free only)."""
        return (self.simulator.bodies, self.value('workspace_samples'), self._frame_id,
                self._markers.scene.size, bool(self.value('workspace_collision_free')))

    def destroy_node(self):
        """Stop the trajectory, ~/workspace and parameter threads, then destroy the node."""
        for helper in ('_controllers', '_trajectories', '_collisions', '_workspace',
                       '_parameter_server'):
            if getattr(self, helper, None) is not None:
                getattr(self, helper).destroy()
                setattr(self, helper, None)
        stop_helpers_of(self)  # those of a build that raised before it kept them
        return super().destroy_node()


def missing_packages(controller, publish_tf):
    """Return the line saying which wanted message packages are not installed, or None."""
    missing = [(package, lost) for package, wanted, available, lost in (
        ('control_msgs', controller, actions_available(), 'no FollowJointTrajectory'),
        ('tf2_msgs', publish_tf, tf_available(), 'no /tf'))
        if wanted and not available]
    if not missing:
        return None
    return (f"{' and '.join(p for p, _ in missing)} not installed: "
            f"{', '.join(lost for _, lost in missing)} (on the PyPI route `make build` "
            'builds them; see interfaces/README.md)')


def main(args=None):
    """Run dh_sim_node until Ctrl-C or SIGTERM; return 0, or 1 for a bad start-up robot."""
    if not init_or_report(NODE_NAME, args):
        return 1
    sys.setswitchinterval(SWITCH_INTERVAL)
    return run_node(NODE_NAME, DhSimNode)


if __name__ == '__main__':
    sys.exit(main())

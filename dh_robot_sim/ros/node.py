"""
dh_sim_node: the D-H simulator in a ROS 2 graph; wiring, callbacks and service handlers.

Parameters become a Robot, JointState commands become configurations, and the state
goes out as joint_states, end_effector_pose, end_effector_transform, manipulability,
robot_markers and robot_description. All names are relative, so a namespace keeps robots
apart. The rules live in the pure core: parameters, commands, motion, markers, urdf.
"""

import math
import sys
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .collision_monitor import CollisionMonitor, describe_contact
from .compat import (compat_parameter_overrides, guard_clock, quiet_publisher,
                     quiet_subscription, take_queued)
from .conversions import answer_trigger, stamp_seconds
from .helper import Handoff, Later
from .lifecycle import init_or_report, run_node, shortened, StartupError
from .marker_publisher import MarkerPublisher
from .parameter_server import ParameterServer
from .qos import COMMAND_QUEUE_DEPTH, DEFAULT_DEPTH, LATCHED
from .state_publisher import StatePublisher
from .tf_publisher import tf_available, TfPublisher
from .trajectory_action import actions_available, TrajectoryServer
from .workspace_server import WorkspaceServer
from ..bodies import BodyModel
from ..commands import CommandRefused, interpret_command, interpret_target
from ..markers import RobotScene
from ..motion import Motion, Trajectory, TrajectoryRefused, velocity_limits
from ..parameters import (as_floats, NUMBER_LISTS, parameter_problem, PARAMETERS,
                          robot_from_parameters, ROBOT_PARAMETERS, to_radians)
from ..presets import preset_parameters, save_header, save_target, Saves
from ..urdf import robot_to_urdf, root_link_problem

NODE_NAME = 'dh_sim_node'
WARN_PERIOD = 1.0
IK_TIME_BUDGET = 0.03  # s of CPU time searching for a target_pose, so commands keep flowing
# A helper thread busy in Python (a goal at its 2,000-point cap) keeps the interpreter's lock
# to the switch interval each time the command path's numpy lets it go; 5 ms by default,
# so a few hundred such hand-overs in one check of a large robot made a 200 ms gap. At
# 0.5 ms the helpers are a little slower and the command path holds. The node's only: in
# the panel, viser's server is read and written from two threads, and a faster switch made
# a race between them likelier.
SWITCH_INTERVAL = 0.0005  # s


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
        # rclpy's own (use_sim_time, start_type_description_service): start-up only.
        self._rclpy_parameters = {name: parameter.value
                                  for name, parameter in self._parameters.items()}
        try:
            robot = self._declare_parameters()
            limits = velocity_limits(self._value('max_joint_velocity'), robot.dof)
        except ValueError as error:
            raise StartupError(shortened(str(error)))
        except Exception as error:  # noqa: B902 - rclpy's parameter exceptions vary by distro
            if not self.context.ok():  # a signal ended the context: an ending, not a bad table
                raise
            raise StartupError(shortened(f'{type(error).__name__}: {error}'.splitlines()[0]))
        self._rng = np.random.default_rng()
        self._saves = Saves()
        self._logged = {}  # the last time (monotonic s) a line of each kind went out
        self._parameter_server = ParameterServer(self, lambda text: self._warn(
            'parameter request refused', text))
        if self._rclpy_parameters.get('use_sim_time'):
            guard_clock(self, lambda text: self._warn('/clock refused', text))
            self.get_logger().info('use_sim_time: the motion, the rates and the stamps follow '
                                   '/clock; nothing moves until it is published')
        self._motion = Motion(limits, 1.0 / self._value('sim_rate'))
        self._motion_timer = None
        self._last_step = None
        self._pending_preset = None
        self._later = Later(self)
        self._frame_id = self._value('frame_id')

        self._state = StatePublisher(self, self._frame_id)
        self._tf = None
        if self._value('publish_tf') and tf_available():
            self._tf = TfPublisher(self, self._value('frame_prefix'))
        controller = self._value('controller_name')
        # joint_trajectory, and JTC's topic and action, come in on a thread of their own.
        self._trajectories = TrajectoryServer(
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
        self._description_pub = self.create_publisher(String, 'robot_description', LATCHED,
                                                      **quiet_publisher())
        workspace_pub = self.create_publisher(MarkerArray, 'workspace_markers', LATCHED,
                                              **quiet_publisher())
        self._markers = MarkerPublisher(self, self._frame_id, self._value('marker_rate'),
                                        lambda: self.q, lambda: self._collisions.colliding)
        self._collisions = CollisionMonitor(self, self._frame_id, self._value, self._warn,
                                            self._markers.moved)
        self._workspace = WorkspaceServer(self, self._workspace_snapshot, workspace_pub)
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
        self.add_on_set_parameters_callback(self._on_parameters)
        self._install(robot, self._robot_parameters())
        self._state_timer = self.create_timer(1.0 / self._value('publish_rate'),
                                              self._publish_state)
        # Their threads serve peers at once: only now is there a robot to serve.
        self._workspace.start()
        self._trajectories.start()
        self.get_logger().info(shortened(f'{robot!r}: {", ".join(robot.joint_names)}; commands '
                                         f'on {self._command_sub.topic_name}'))

    # ------------------------------------------------------------------ parameters
    def _value(self, name):
        return self.get_parameter(name).value

    def _declare_parameters(self):
        """Declare and check every parameter; return the Robot they (or ``preset``) give."""
        for spec in PARAMETERS:
            self.declare_parameter(spec.name, spec.default, ParameterDescriptor(
                name=spec.name, description=spec.description, read_only=spec.read_only,
                dynamic_typing=spec.dynamic_typing))
        for spec in PARAMETERS:
            problem = spec.problem(self._value(spec.name))
            if problem:
                raise ValueError(problem)
        if len(self._value('joint_types')) == 0:
            # What the command line or a params file gives beside the preset wins over it.
            given = set(ROBOT_PARAMETERS) & set(compat_parameter_overrides(self))
            self._fill_table(to_radians(preset_parameters(self._value('preset'))), keep=given)
        else:  # integer lists as float lists, so that param get shows doubles
            self.set_parameters([Parameter(name, value=as_floats(self._value(name)))
                                 for name in NUMBER_LISTS
                                 if any(isinstance(v, int) for v in self._value(name))])
        robot = robot_from_parameters(self._robot_parameters())
        problem = root_link_problem(robot, self._value('frame_id'))
        if problem:
            raise ValueError(problem)
        return robot

    def _fill_table(self, values, keep=()):
        """Set the robot parameters but ``keep`` to ``values`` (a preset, from to_radians)."""
        values = dict(values)
        if not any(values['joint_offset']):  # empty = zeros, whatever the joint count
            values['joint_offset'] = []
        self.set_parameters([Parameter(name, value=values[name]) for name in ROBOT_PARAMETERS
                             if name not in keep])

    def _robot_parameters(self):
        return {name: self._value(name) for name in ROBOT_PARAMETERS}

    def _on_parameters(self, parameters):
        """Refuse what the table refuses; a new preset is loaded into the table after."""
        preset, limits = None, None
        # Of a request naming preset many times only the last counts, so only it is loaded.
        presets = [p for p in parameters if p.name == 'preset']
        try:
            for parameter in parameters:
                problem = (parameter_problem(parameter.name, parameter.value)
                           or self._rclpy_parameter_problem(parameter))
                if problem:
                    raise ValueError(problem)
                if parameter.name == 'max_joint_velocity':
                    limits = velocity_limits(parameter.value, self.robot.dof)
            if presets:
                preset = to_radians(preset_parameters(presets[-1].value))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=shortened(str(error)))
        if preset is not None:
            # The table is filled once this callback has returned.
            self._pending_preset = preset
            self._later.run('preset', self._apply_pending_preset)
        if limits is not None:
            self._motion.set_limits(limits)
            self._later.run('description', self._publish_description)
        if any(p.name in ('collision_check', 'collision_floor') for p in parameters):
            # the values are the node's once this callback has returned
            self._later.run('collisions', self._refresh_collisions)
        return SetParametersResult(successful=True)

    def _refresh_collisions(self):
        """Check q again under the collision parameters just set."""
        self._collisions.configure()
        self._collisions.refresh()
        self._publish_state()

    def _rclpy_parameter_problem(self, parameter):
        """Return why one of rclpy's own parameters cannot change now, or None."""
        if parameter.name not in self._rclpy_parameters:
            return None
        held = self._rclpy_parameters[parameter.name]
        if parameter.value == held and type(parameter.value) is type(held):
            return None
        return (f'{parameter.name} is taken at start-up only (--ros-args -p '
                f'{parameter.name}:=...); it stays {str(held).lower()}')

    def _apply_pending_preset(self):
        """Fill the table from the preset set last, if one is waiting."""
        values, self._pending_preset = self._pending_preset, None
        if values is not None:
            self._fill_table(values)

    # ------------------------------------------------------------------ robot and state
    def _install(self, robot, parameters, bodies=None):
        """
        Make ``robot`` (built from ``parameters``) the simulated robot, at home; publish it.

        ``bodies``: its BodyModel, when already made (from link_radius).
        """
        self.robot = robot
        self._workspace.clear(self._frame_id)
        self._state.install(robot)
        self._installed_parameters = parameters
        self.q = robot.home.copy()
        self._motion.stop()
        # for markers, URDF and checks
        self._bodies = bodies or BodyModel(robot, float(self._value('link_radius')) or None)
        # Each of the URDF, the markers and /tf_static of 100 joints is up to 13 ms of
        # Python: they go out from turns of their own, after this state.
        self._later.run('description', self._publish_description)
        # the IK's start table: 20 ms for 100 joints, which the first target_pose spent
        self._later.run('ik starts', lambda: self.robot.prepare_ik())
        if self._tf is not None:
            self._tf.install(robot, self._frame_id)
            self._later.run('tf static', self._tf.publish_static)
        self._collisions.install(self._bodies, self.q)
        self._markers.install(RobotScene(robot, show_frames=self._value('show_frames'),
                                         show_readout=self._value('show_readout'),
                                         bodies=self._bodies))
        self._publish_state()

    def _publish_description(self):
        """Publish the URDF of the robot, with its joints' speed limits, on robot_description."""
        self._description_pub.publish(String(data=robot_to_urdf(
            self.robot, root_link=self._frame_id, velocity_limits=self._motion.limits,
            bodies=self._bodies)))

    def _publish_state(self, observe=False, distances=None):
        """
        Publish the state at q: pose, joint_states, /tf, collision_distance.

        ``observe``: q is new, so it is checked for collisions (``distances``: already).
        """
        stamp = self._state.publish(self.q)
        if self._tf is not None:
            self._tf.publish(self.q, stamp)
        if observe:
            self._collisions.observe(self.q, distances)
        self._collisions.publish()

    def _move_to(self, q, distances=None):
        """
        Take configuration ``q`` (inside the limits) and publish the new state.

        ``distances``: the collision checks at ``q``, when a protective stop made them.
        """
        self.q = q
        self._markers.moved()
        # The state first, then the check of what it is in: a collision never delays it.
        self._publish_state(observe=True, distances=distances)
        # The periodic republish is for a robot at rest: while states go out faster than
        # publish_rate, it waits.
        self._state_timer.reset()

    def _command_to(self, q):
        """
        Take ``q`` (inside the limits) as the new target: at once, or at the speed limits.

        Return the Contact a protective stop halted the robot before, or None: the robot
        is at ``q`` or on its way there.
        """
        if self._motion.command(q):
            self._wake_motion()
            return None
        return self._go(q)

    def _go(self, q):
        """
        Move straight to ``q``, as far as a protective stop allows.

        Return the Contact that stopped the robot short, or None. A move too long to check
        at once goes on at the next motion steps.
        """
        guarded = self._collisions.guard(self.q, q)
        if guarded is None:
            self._move_to(q)
            return None
        if guarded.blocked is not None:
            self._protective_stop(guarded.blocked)
        elif not guarded.complete:
            self._motion.command(q, paced=True)
            self._wake_motion()
        if not np.array_equal(guarded.q, self.q):
            self._move_to(guarded.q, guarded.distances)
        return guarded.blocked

    def _protective_stop(self, contact):
        """Stop before a collision: motion dropped, a goal aborted, the pair named."""
        self._motion.stop()
        text = describe_contact(contact)
        self._trajectories.protective_stop(f'collision: {text} ahead; protective stop')
        self._warn('protective stop', f'{text} ahead; the robot stops before it')

    def _warn(self, kind, detail):
        """
        Log ``kind: detail`` as a warning, at most once a WARN_PERIOD for each kind.

        ``detail`` may be a function giving it, so that a line throttled away costs the
        command path nothing to write.
        """
        if self._due(kind):
            detail = detail() if callable(detail) else detail
            self.get_logger().warning(shortened(f'{kind}: {detail}'))

    def _info(self, kind, detail):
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
        try:
            outcome = interpret_command(self.robot, self._motion.heading(self.q), message.name,
                                        message.position)
        except CommandRefused as refusal:
            self._warn('joint_commands refused', refusal)
            return
        if outcome.unknown_names:
            self._warn('joint_commands', lambda: 'skipped unknown joint(s) '
                       + ', '.join(outcome.unknown_names))
        if outcome.clamped:
            self._warn('joint_commands clamped to the limits',
                       lambda: outcome.clamp_report(self.robot))
        self._take_over('a joint_commands message')
        self._command_to(outcome.q)

    def _on_target_pose(self, message):
        """Move to an IK solution for a target_pose from the current configuration, if any."""
        p, o = message.pose.position, message.pose.orientation
        try:
            target = interpret_target(message.header.frame_id, self._frame_id,
                                      (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))
        except CommandRefused as refusal:
            self._warn('target_pose refused', refusal)
            return
        result = self.robot.ik(target, q0=self._motion.heading(self.q),
                               time_budget=IK_TIME_BUDGET,
                               accept=self._collisions.acceptor())
        if not result.success:
            self._warn('target_pose unreachable, the robot stays where it is',
                       f'residual {result.position_error:.3g} m, '
                       f'{result.orientation_error:.3g} rad')
            return
        self._take_over('a target_pose')
        self._command_to(result.q)

    def follow_trajectory_arrays(self, arrays, stamp, what):
        """
        Follow a trajectory (from trajectory_arrays) from ``stamp``, or now for a zero one.

        Refused with a warning when it is not a trajectory of this robot; ``what`` names
        it to a goal it takes over.
        """
        try:
            trajectory = Trajectory(self.robot, *arrays)
        except TrajectoryRefused as refusal:
            self._warn('joint_trajectory refused', refusal)
            return
        if trajectory.clamped:
            self._warn('joint_trajectory clamped to the limits', '; '.join(trajectory.clamped))
        start = stamp_seconds(stamp) if stamp.sec or stamp.nanosec else self.now()
        self._take_over(what)
        self.follow(trajectory, start)

    def stop_motion(self, why):
        """Stop a trajectory being followed: ``why`` (a trajectory with no points) is logged."""
        if self._motion.trajectory is not None:
            self._motion.stop()
        self._info(why, 'stopped')

    # ------------------------------------------------------------------ motion
    def now(self):
        """Return the time (s) on the node's clock: the motion's, and the stamps'."""
        return self.get_clock().now().nanoseconds * 1e-9

    def follow(self, trajectory, start):
        """Follow ``trajectory`` from ``start`` (s), its first segment from where q is."""
        self._motion.follow(trajectory, start, self.q)
        self._last_step = None
        self._wake_motion()

    def hold(self):
        """Stop where the robot is: the goal or trajectory is dropped."""
        self._motion.stop()

    def moving(self):
        """Return True while the robot still heads for a goal or along a trajectory."""
        return self._motion.moving

    def following(self):
        """Return (trajectory, start s, its joints' values then) being followed, or None."""
        motion = self._motion
        if motion.trajectory is None:
            return None
        return motion.trajectory, motion.start, motion.start_values

    def _take_over(self, what):
        """Abort a FollowJointTrajectory goal that ``what`` now replaces."""
        self._trajectories.take_over(what)

    def _wake_motion(self):
        """Create the sim_rate motion timer, if it is not running."""
        if self._motion_timer is None:
            self._motion_timer = self.create_timer(self._motion.period, self._on_motion_timer)

    def _on_motion_timer(self):
        """Step toward the goal, or along the trajectory, within the speed limits."""
        now = self.now()
        q, done = self._motion.step(self.q, now, self.robot.lower, self.robot.upper)
        if not np.array_equal(q, self.q):
            # a move too long to check at once goes on: the motion has a goal again
            done = self._go(q) is not None or not self._motion.moving
        last, self._last_step = self._last_step, now
        self._trajectories.step(now, self._motion.period if last is None else now - last)
        if done and self._motion_timer is not None:
            self.destroy_timer(self._motion_timer)
            self._motion_timer = None

    # ------------------------------------------------------------------ services
    def _on_home(self, request, response):
        """~/home: move to the home configuration."""
        self._take_over('~/home')
        return self._answer_move(response, 'home', self.robot.home.copy())

    def _on_random(self, request, response):
        """~/random: move to a configuration drawn uniformly inside the limits, collision-free."""
        q = self._collisions.free_configuration(self._rng)
        if q is None:
            return answer_trigger(response, False, 'random: no collision-free configuration '
                                  f'in {self._collisions.draws()} draws; the robot stays')
        self._take_over('~/random')
        return self._answer_move(response, 'random', q)

    def _answer_move(self, response, service, q):
        """
        Command ``q`` and answer ~/``service`` with what happened.

        Success with q once there; with "heading for" q while it moves at the speed limits;
        failure, with where the robot stopped and the pair ahead, after a protective stop.
        """
        stopped = self._command_to(q)
        if stopped is not None:
            return answer_trigger(response, False, shortened(
                f'{service}: stopped short at {self._describe(self.q)} by a protective stop, '
                f'{describe_contact(stopped)} ahead; the target was {self._describe(q)}'))
        if np.array_equal(self.q, q):
            return answer_trigger(response, True, f'{service}: {self._describe(q)}')
        return answer_trigger(response, True, shortened(
            f'{service}: heading for {self._describe(q)} at the joint speed limits'))

    def _on_set(self, request, response):
        """~/set, the seed's Set button: build the robot from the parameters and go home."""
        self._apply_pending_preset()
        parameters = self._robot_parameters()
        try:
            robot = robot_from_parameters(parameters)
            limits = velocity_limits(self._value('max_joint_velocity'), robot.dof)
            problem = root_link_problem(robot, self._frame_id)
            if problem:
                raise ValueError(problem)
            bodies = BodyModel(robot, float(self._value('link_radius')) or None)
            contact = self._collisions.collision_at(bodies, robot.home)
            if contact is not None:
                raise ValueError(f'under collision_check stop, its home would put '
                                 f'{describe_contact(contact)}')
        except ValueError as error:
            kind = 'set refused, the running robot is unchanged'
            self._warn(kind, error)
            return answer_trigger(response, False, shortened(f'{kind}: {error}'))
        self._take_over('~/set')
        self._motion.set_limits(limits)
        self._install(robot, parameters, bodies)
        detail = f'{robot!r}, home {self._describe(self.q)}'
        self._info('set', detail)
        return answer_trigger(response, True, f'set: {detail}')

    def _workspace_snapshot(self):
        """Return what ~/workspace samples: (bodies, samples, frame_id, dot size, free only)."""
        return (self._bodies, self._value('workspace_samples'), self._frame_id,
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
        self._info('saved', f'{self.robot!r} to {written}')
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

"""
Trajectories in: FollowJointTrajectory goals, as the trajectory controller's action.

FollowJointTrajectory has joint_trajectory_controller's semantics; the following and the
judging are the simulator's (dh_robot_sim.simulator), and this adapter turns messages into
its calls and its GoalEnded into results. The JointTrajectory topics are TrajectoryTopics',
controller_state and query_state ControllerState's; all three run on one helper thread,
the controller's node ``/<controller>``.

Goals come in on that thread, so that unpacking a large goal never holds up the command
path; every decision is made on the node's thread: a goal is handed there to start, and
ends there, when the motion finds it done, out of tolerance, cancelled, or taken over. The
helper then reports the outcome.

A goal that cannot be followed (unknown, missing or repeated joints, sizes, NaN, times,
bounds, no points, effort, a last point that moves, an end in the past) is rejected in the
goal callback, as joint_trajectory_controller rejects it, and the reason is logged; the
goal running goes on. Tolerances that cannot be used are replaced by the controller's
defaults, with a warning.
"""

import threading

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.task import Future

from .controller_state import controller_order, ControllerState, fill_points
from .conversions import stamp_seconds, trajectory_arrays
from .helper import HelperThread, MemoryRelease
from .lifecycle import shortened
from .parameter_server import ParameterServer
from .trajectory_controller_parameters import TrajectoryControllerParameters
from .trajectory_topics import TrajectoryTopics
from ..concurrency import LARGE_GOAL_VALUES, RELEASE_PERIOD
from ..motion import MAX_TRAJECTORY_VALUES, trajectory_size_problem, TrajectoryRefused
from ..simulator import goal_start, prepare_goal
from ..tolerances import ToleranceRefused, Verdict

try:
    from control_msgs.action import FollowJointTrajectory
except ImportError:  # a bare PyPI environment: make build was not run (interfaces/README.md)
    FollowJointTrajectory = None

Result = FollowJointTrajectory.Result if FollowJointTrajectory is not None else None
MAX_OPEN_GOALS = 8  # accepted goals not yet reported: a flood is rejected beyond these
RESULT_TIMEOUT = 30  # s that a goal's result is kept for a client to ask for it
# A burst of goal or cancel requests from several clients waits here, not dropped at 10.
REQUESTS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
# how each Verdict ends a goal: the handle's method
OUTCOMES = {'succeeded': 'succeed', 'aborted': 'abort', 'canceled': 'canceled'}


def actions_available():
    """Return True if control_msgs can be imported here."""
    return FollowJointTrajectory is not None


class Goal:
    """A goal as its client sees it: its handle, its joint names, how it ended, its feedback."""

    def __init__(self, handle):
        self.handle = handle
        self.names = []
        self.ended = Future()  # (outcome, Result): 'succeed', 'abort' or 'canceled'
        self.feedback = None  # the latest (desired, desired velocity, actual, actual velocity)

    def end(self, outcome, error_code, error_string):
        """Resolve the goal (on the node's thread); its helper reports it to the client."""
        if not self.ended.done():
            self.ended.set_result((outcome, Result(error_code=error_code,
                                                   error_string=error_string)))


class TrajectoryServer:
    """
    Take trajectories into ``node``: from topics, and as goals of a controller.

    ``topics``: JointTrajectory topics; given ``controller_name``, also
    ``<controller_name>/follow_joint_trajectory``, ``<controller_name>/controller_state``
    and ``<controller_name>/query_state``.

    ``node`` provides simulator (the Simulator), apply(outcome), now(), log and
    follow_trajectory_arrays(arrays, stamp, what); ``handoff`` runs work on its thread;
    ``log(kind, detail)`` warns. ``parameters``: the controller's (None without one).
    """

    def __init__(self, node, topics, controller_name, handoff, log):
        self._node = node
        self._handoff = handoff
        self._log = log
        self._lock = threading.Lock()  # guards _goals and _prepared, read by the helper
        self._goals = {}  # goal id bytes -> Goal, until reported
        self._prepared = {}  # id(goal request) -> (the request, (PreparedGoal, start)), accepted
        self._release_due = False  # a large goal was let go of: hand its memory back
        self._release = MemoryRelease(RELEASE_PERIOD)
        # the trajectory controller's own node, with its parameters, as in ros2_control
        self.name = controller_name
        self._helper = HelperThread(node, 'trajectories', name=controller_name or None)
        self.parameters = self._parameter_server = self.state = self._server = None
        # False while the trajectory controller is not active: its goals are rejected and
        # its topic is not followed, as an inactive JTC does
        self.controller_active = True
        self.topics = TrajectoryTopics(node, self._helper.node, topics, self, handoff, log)
        if not controller_name:
            return
        self.parameters = TrajectoryControllerParameters(self._helper.node,
                                                         node.robot.joint_names)
        for words in self.parameters.ignored:
            node.get_logger().warning(shortened(
                f'{controller_name}: {words}; the simulator goes on as it can'))
        self._parameter_server = ParameterServer(self._helper.node, lambda text: log(
            'parameter request refused', text), start=False)
        self._server = ActionServer(
            self._helper.node, FollowJointTrajectory,
            node.resolve_topic_name(f'{controller_name}/follow_joint_trajectory'),
            self._execute, goal_callback=self._goal,
            handle_accepted_callback=self._accepted, cancel_callback=self._cancel,
            result_timeout=RESULT_TIMEOUT, goal_service_qos_profile=REQUESTS,
            cancel_service_qos_profile=REQUESTS)
        self.state = ControllerState(node, self._helper, self, handoff, log)
        self._feedback_timer = self._helper.node.create_timer(
            1.0 / self.parameters.value('action_monitor_rate'), self._publish_feedback)

    def start(self):
        """Start taking trajectories and goals, once the node has a robot to move."""
        self._helper.start()
        if self._parameter_server is not None:
            self._parameter_server.start()

    # ------------------------------------------------------------ helper thread
    def _goal(self, request):
        """
        Accept a goal that can be followed; reject a bad one, saying why, as JTC does.

        It is unpacked, checked and built here (see _prepare); a rejected goal is freed at
        once, and the one running goes on.
        """
        trajectory = request.trajectory
        if (len(trajectory.points) * max(len(trajectory.joint_names), 1)
                + len(request.path_tolerance) + len(request.goal_tolerance)
                > LARGE_GOAL_VALUES):
            self._release_due = True  # once rclpy has let go of it, after this callback
        if not self.controller_active:
            return self._reject('the trajectory controller is not active')
        with self._lock:
            open_goals = len(self._goals)
        if open_goals >= MAX_OPEN_GOALS:
            return self._reject(f'{open_goals} goals are still being reported')
        try:
            prepared = self._prepare(request)
        except (TrajectoryRefused, ToleranceRefused, ValueError) as refusal:
            return self._reject(str(refusal))
        except Exception as error:  # noqa: B902 - a goal must be answered, whatever happens
            return self._reject(f'it could not be prepared ({type(error).__name__}: {error}); '
                                'the controller may be reconfiguring')
        with self._lock:
            if len(self._prepared) >= MAX_OPEN_GOALS:  # accepted, then refused by rclpy
                self._prepared.clear()
            self._prepared[id(request)] = (request, prepared)
        return GoalResponse.ACCEPT

    def _reject(self, reason):
        self._log('FollowJointTrajectory goal rejected', reason)
        return GoalResponse.REJECT

    def _accepted(self, handle):
        """Take an accepted goal, prepared in _goal: start it on the node's thread."""
        goal = Goal(handle)
        with self._lock:
            self._goals[bytes(handle.goal_id.uuid)] = goal
            _, (prepared, start) = self._prepared.pop(id(handle.request))
        if hasattr(handle, '_goal_request'):  # rclpy keeps it for the result's 30 s
            handle._goal_request = None
        goal.names = prepared.names
        handle.execute()
        self._handoff.hand(lambda: self._start(goal, prepared, start))

    def _prepare(self, request):
        """
        Return (PreparedGoal, start) of a goal; raise a refusal for one JTC would reject.

        ``start``: s on the node's clock, None for "when it starts" (an unstamped goal).
        """
        trajectory = request.trajectory
        problem = trajectory_size_problem(len(trajectory.points), len(trajectory.joint_names))
        if problem:
            raise TrajectoryRefused(problem)
        if request.multi_dof_trajectory.points or request.multi_dof_trajectory.joint_names:
            raise TrajectoryRefused('a multi_dof_trajectory: the robot has no multi-DOF joints')
        if request.component_path_tolerance or request.component_goal_tolerance:
            raise ToleranceRefused('component tolerances: the robot has no multi-DOF joints')
        if not trajectory.points:
            raise TrajectoryRefused('no points')
        if any(len(point.effort) for point in trajectory.points):
            raise TrajectoryRefused('effort given: the controller commands positions only')
        tolerances = [[(t.name, t.position, t.velocity) for t in given]
                      for given in (request.path_tolerance, request.goal_tolerance)]
        if len(tolerances[0]) + len(tolerances[1]) > 2 * MAX_TRAJECTORY_VALUES:
            raise ToleranceRefused('more tolerances than joints a trajectory may have')
        names, times, *values = trajectory_arrays(trajectory)
        stamp = stamp_seconds(trajectory.header.stamp)
        start, times = goal_start(stamp, self._node.now(), times)
        prepared = prepare_goal(self._node.simulator.robot, (names, times, *values),
                                tolerances, stamp_seconds(request.goal_time_tolerance),
                                self._goal_settings())
        return prepared, start if stamp else None

    async def _execute(self, handle):
        """Wait for the node's thread to end the goal; report its outcome."""
        with self._lock:
            goal = self._goals[bytes(handle.goal_id.uuid)]
        outcome, result = await goal.ended
        with self._lock:
            self._goals.pop(bytes(handle.goal_id.uuid), None)
        getattr(handle, outcome)()
        return result

    def _cancel(self, handle):
        """Accept a cancel; the node's thread holds the robot where it is."""
        with self._lock:
            goal = self._goals.get(bytes(handle.goal_id.uuid))
        if goal is None:
            return CancelResponse.REJECT
        self._handoff.hand(lambda: self._cancel_on_node(goal))
        return CancelResponse.ACCEPT

    def _publish_feedback(self):
        """Send the active goal's latest desired, actual and error, at action_monitor_rate."""
        if self._release_due:
            self._release_due = False
            self._release()
        with self._lock:
            goals = list(self._goals.values())
        for goal in goals:
            if goal.ended.done():
                continue  # reported by its execute coroutine, on this wake
            taken, goal.feedback = goal.feedback, None
            if taken is not None and goal.handle.is_active:
                feedback = self._feedback(*taken)
                if feedback is not None:
                    goal.handle.publish_feedback(feedback)

    def _feedback(self, sample, q, robot):
        """
        Return the Feedback of a Sample taken at ``q``, or None if ~/set changed the robot.

        Every joint of the controller, in its order, as JTC sends it.
        """
        joints, order = controller_order(self.parameters, robot)
        feedback = FollowJointTrajectory.Feedback(joint_names=joints)
        feedback.header.stamp = self._helper.node.get_clock().now().to_msg()
        try:
            fill_points(sample, q, order, feedback.desired, feedback.actual, feedback.error)
        except (IndexError, ValueError):
            return None
        if hasattr(feedback, 'index'):  # Kilted's
            feedback.index = sample.index
        return feedback

    # ------------------------------------------------------------ node thread
    def _goal_settings(self):
        """Return the GoalSettings a goal is prepared with: the controller's parameters."""
        return self.parameters.goal_settings()

    def _start(self, goal, prepared, start):
        """Start following ``goal`` (node's thread) at ``start`` (s), or now for None."""
        node = self._node
        node.apply(node.simulator.start_goal(goal, prepared,
                                             node.now() if start is None else start))

    def _cancel_on_node(self, goal):
        self._node.apply(self._node.simulator.cancel_goal(goal))

    def report(self, ended):
        """Report each GoalEnded to its client (node's thread)."""
        for goal, verdict, text in ended:
            code = Result.SUCCESSFUL if verdict is Verdict.CANCELED else getattr(
                Result, verdict.name)
            goal.end(OUTCOMES[verdict.status], code, text)
        if ended:
            self._helper.wake()

    def observe(self, outcome):
        """
        Take an Outcome's Sample and feedback, as a step along a trajectory gives them.

        controller_state goes out, while a goal or a joint_trajectory runs and someone
        reads it.
        """
        simulator = self._node.simulator
        if outcome.feedback is not None:
            goal, sample = outcome.feedback
            goal.feedback = (sample, simulator.q.copy(), simulator.robot)
        if self.state is not None:
            self.state.observe(outcome.sample)

    def publish_state_at(self, update_rate):
        """Publish controller_state at ``update_rate`` (Hz) at rest too, while it is read."""
        if self.state is not None:
            self.state.publish_at(update_rate)

    def destroy(self):
        """Abort the running goal, stop the helper's thread, destroy the server."""
        self.report(self._node.simulator.end_goal('the node is shutting down').ended)
        # the parameter services first: their thread hands sets to the controller's node
        stopped = self._parameter_server is None or self._parameter_server.destroy()
        stopped = self._helper.stop() and stopped
        if stopped and self._server is not None:
            self._server.destroy()
        return stopped


__all__ = ['actions_available', 'Goal', 'TrajectoryServer']

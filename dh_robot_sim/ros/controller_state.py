"""
What the trajectory controller tells of its state: ``controller_state`` and ``query_state``.

controller_state goes out at each step along a trajectory, and at the update rate at rest,
while the controller is active and someone reads it, as joint_trajectory_controller
publishes it. query_state answers, on the controller's helper thread, with the reference
the simulator's trajectory gives at the requested time, sampled on the node's thread.
"""

from builtin_interfaces.msg import Duration
import numpy as np

from .compat import quiet_publisher
from .conversions import stamp_seconds
from .qos import DEFAULT_DEPTH
from ..simulator import reference_at, Sample

try:
    from control_msgs.msg import JointTrajectoryControllerState
    from control_msgs.srv import QueryTrajectoryState
except ImportError:  # a bare PyPI environment: make build was not run (interfaces/README.md)
    JointTrajectoryControllerState = QueryTrajectoryState = None

READERS_WATCH = 0.5  # s between two looks for controller_state's readers
QUERY_TIMEOUT = 1.0  # s that query_state waits for the node's thread to sample


class ControllerState:
    """
    Publish ``<controller>/controller_state`` of ``node`` and serve ``<controller>/query_state``.

    ``controller`` (the TrajectoryServer) gives ``name``, ``controller_active`` and
    ``parameters``; ``helper``: its HelperThread, which serves query_state; ``handoff``
    runs work on the node's thread; ``log(kind, detail)`` warns.
    """

    def __init__(self, node, helper, controller, handoff, log):
        self._node = node
        self._helper = helper
        self._controller = controller
        self._handoff = handoff
        self._log = log
        self._update_rate = self._rest_timer = None
        self._publisher = node.create_publisher(
            JointTrajectoryControllerState, f'{controller.name}/controller_state',
            DEFAULT_DEPTH, **quiet_publisher())
        helper.node.create_service(
            QueryTrajectoryState, node.resolve_topic_name(f'{controller.name}/query_state'),
            self._query_state)

    def observe(self, sample):
        """Publish controller_state of a step along a trajectory (node's thread), if read."""
        if sample is not None and self._publisher.get_subscription_count():
            self._publisher.publish(self._state(sample))

    def publish_at(self, update_rate):
        """
        Publish controller_state at ``update_rate`` (Hz) at rest too, as JTC does.

        Only while someone reads it: a look twice a second starts and stops the timer, so
        that a node nobody reads wakes no more often than before.
        """
        self._update_rate = update_rate
        self._node.create_timer(READERS_WATCH, self._watch_readers)

    def _watch_readers(self):
        read = (self._controller.controller_active
                and self._publisher.get_subscription_count() > 0)
        if read and self._rest_timer is None:
            self._rest_timer = self._node.create_timer(1.0 / self._update_rate,
                                                       self._state_at_rest)
        elif not read and self._rest_timer is not None:
            self._node.destroy_timer(self._rest_timer)
            self._rest_timer = None

    def _state_at_rest(self):
        """Publish controller_state of a robot holding still, while active and read."""
        node = self._node
        if (not self._controller.controller_active or node.simulator.motion.moving
                or not self._publisher.get_subscription_count()):
            return
        q = node.simulator.q
        still = np.zeros(len(q))
        self._publisher.publish(self._state(Sample(np.arange(len(q)), q, still, q, still)))

    def _state(self, sample):
        """Return controller_state of the controller's joints, in its order, as JTC has it."""
        simulator = self._node.simulator
        joints, order = controller_order(self._controller.parameters, simulator.robot)
        state = JointTrajectoryControllerState(joint_names=joints, speed_scaling_factor=1.0)
        state.header.stamp = self._node.get_clock().now().to_msg()
        fill_points(sample, simulator.q, order, state.reference, state.feedback, state.error)
        state.output.positions, state.output.velocities = (state.feedback.positions,
                                                           state.feedback.velocities)
        state.output.time_from_start = state.feedback.time_from_start
        return state

    def _query_state(self, request, response):
        """
        Answer query_state (helper thread): the reference at ``request.time``, as JTC does.

        ``success`` is false, with the reason in ``message`` (JTC only logs it), while the
        controller is inactive, when no trajectory is being followed, and for a time before
        its start or after its last point; then the joints' values now are given, at rest.
        """
        if not self._controller.controller_active:
            return self._refuse(response, 'the controller is not active')
        at = stamp_seconds(request.time)
        answer = self._handoff.call(lambda: self._reference(at), QUERY_TIMEOUT,
                                    self._helper.stopping)
        if answer is None:
            return self._refuse(response, f'the simulator did not answer within '
                                f'{QUERY_TIMEOUT:g} s')
        joints, reference = answer
        response.name = joints
        response.position, response.velocity, response.acceleration = (
            values.tolist() for values in reference[:3])
        response.success = reference.problem is None
        if reference.problem is not None:
            return self._refuse(response, reference.problem)
        return response

    def _reference(self, at):
        """Return (the controller's joints, their Reference at ``at``) (node's thread)."""
        simulator = self._node.simulator
        joints, order = controller_order(self._controller.parameters, simulator.robot)
        reference = reference_at(simulator.motion, simulator.q, at)
        return joints, reference._replace(**{field: getattr(reference, field)[order] for field
                                             in ('positions', 'velocities', 'accelerations')})

    def _refuse(self, response, reason):
        self._log('query_state not sampled', reason)
        response.success, response.message = False, reason
        return response


def controller_order(parameters, robot):
    """Return (the controller's ``joints`` the robot has, in its order; their robot indices)."""
    joints = [name for name in parameters.value('joints') if name in robot.joint_index]
    return joints, [robot.joint_index[name] for name in joints]


def fill_points(sample, q, order, desired, actual, error):
    """
    Fill the JointTrajectoryPoints of a Sample taken at ``q``, for the robot joints ``order``.

    ``desired``: the reference, with its accelerations; ``actual``: q and its velocity;
    ``error``: desired less actual; each with the time since the trajectory's start. A
    Sample gives them for the joints its trajectory moves; the others hold at ``q``.
    """
    reference = np.array(q, dtype=float)
    reference[sample.joints] = sample.desired
    velocity, acceleration, measured = (np.zeros(len(q)) for _ in range(3))
    velocity[sample.joints] = sample.desired_velocity
    if sample.desired_acceleration is not None:
        acceleration[sample.joints] = sample.desired_acceleration
    measured[sample.joints] = sample.actual_velocity
    since = duration_message(sample.time_from_start)
    for point, positions, velocities in ((desired, reference, velocity), (actual, q, measured),
                                         (error, reference - q, velocity - measured)):
        point.positions = positions[order].tolist()
        point.velocities = velocities[order].tolist()
        point.time_from_start = since
    desired.accelerations = acceleration[order].tolist()


def duration_message(seconds):
    """Return builtin_interfaces/Duration of ``seconds`` (s >= 0)."""
    seconds = max(float(seconds), 0.0)
    whole = int(seconds)
    return Duration(sec=whole, nanosec=min(int((seconds - whole) * 1e9), 999_999_999))


__all__ = ['controller_order', 'ControllerState', 'duration_message', 'fill_points']

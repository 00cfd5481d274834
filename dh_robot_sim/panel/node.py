"""
The panel's ROS side: a client of a running dh_sim_node, and the page it keeps current.

A viser server (its own threads) serves the page (``page``); rclpy spins this node in the
main thread (``main``). It talks to the simulator only through its public
interface: robot_markers, workspace_markers, robot_description and the state streams in;
joint_commands, target_pose, the services and the parameter services out. What arrives
is checked before the page shows it: a message the panel cannot show is a note on the
page, and the last good state stays. Work from viser's threads is handed to the ROS
thread (``helper.Handoff``).
"""

import math
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
from rcl_interfaces.msg import Parameter as ParameterMessage, ParameterEvent, ParameterType
from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from .controls import joint_controls, PoseSolutions, Table
from .page import Page
from ..kinematics import matrix_to_quaternion
from ..parameters import ROBOT_PARAMETERS, to_radians
from ..presets import preset_parameters
from ..ros.compat import quiet_publisher, quiet_subscription, take_queued
from ..ros.conversions import pose_to_matrix, spec_from_marker
from ..ros.helper import Handoff
from ..ros.lifecycle import shortened
from ..ros.node import NODE_NAME as SIMULATOR
from ..ros.qos import LATCHED, OBSTACLES

PANEL_NAME = 'dh_sim_panel'
FOLLOW_RATE = 30.0  # Hz: controls, readout and gizmo follow the robot at most this often
TABLE_READS = 2.0  # Hz at most of re-reading the table, however many parameter events come
EVENT_DEPTH = 50  # /parameter_events kept between two drains (200 Hz: 7)
SERVICES = ('home', 'random', 'set', 'workspace', 'save')


class PanelNode(Node):
    """The ROS side of the panel: subscriptions, clients, and the page it keeps current."""

    def __init__(self, server, **kwargs):
        # No parameters of its own, and no QoS-event handlers: every entity costs each wake-up.
        super().__init__(PANEL_NAME, start_parameter_services=False, **kwargs)
        self.hand = Handoff(self).hand  # run work on the ROS thread, from viser's
        self._namespace = self.get_namespace()
        self.simulator = self._namespace.rstrip('/') + '/' + SIMULATOR
        self._present = None
        self._description = None
        self._state = self._shown_state = self._pose = self._manipulability = None
        self._pending_target = None
        self._marker_frame = None  # frame_id of the robot's markers
        self._robot = None  # the Robot of the table read last, for its IK solutions
        self._solutions = None  # the PoseSolutions of the pose shown, when it has some
        self._solved_for = None  # (robot, q) they were found for
        self._table_stale = False  # a parameter event named the table since the last read
        self._table_read_at = -math.inf  # monotonic s of the last read
        self._table_epoch = 0  # one more each time a chosen preset replaces the node's table
        self._awaiting_fill = False  # a preset was chosen; no read until its table is heard
        self._table_event_at = -math.inf  # monotonic s of the last event naming the table
        self.scene_updated = None  # called with each robot_markers array once it is drawn

        quiet = quiet_subscription()
        self.commands = self.create_publisher(JointState, 'joint_commands', 10,
                                              **quiet_publisher())
        self.targets = self.create_publisher(PoseStamped, 'target_pose', 10, **quiet_publisher())
        # The state streams (at the command rate) are read by a node that no executor waits
        # on: _follow takes the latest of each FOLLOW_RATE times a second, so 100 Hz of
        # commands do not wake the panel 300 times a second.
        self._reader = Node(f'_{PANEL_NAME}_reader', namespace=self._namespace,
                            context=self.context, use_global_arguments=False,
                            start_parameter_services=False)
        self._streams = [self._reader.create_subscription(message_type, topic, _unused, 1,
                                                          **quiet)
                         for message_type, topic in ((JointState, 'joint_states'),
                                                     (PoseStamped, 'end_effector_pose'),
                                                     (Float64, 'manipulability'))]
        # /parameter_events too: any peer may flood it, and a wake-up for each event cost
        # a panel a third of a core at 200 Hz. They are drained FOLLOW_RATE times a second.
        self._events = self._reader.create_subscription(
            ParameterEvent, '/parameter_events', _unused, EVENT_DEPTH, **quiet)
        self.page = Page(server, self, self.hand, f'waiting for {SIMULATOR} in {self._namespace}')
        for message_type, topic, callback, qos in (
                (MarkerArray, 'robot_markers', self._on_markers, LATCHED),
                (MarkerArray, 'workspace_markers', self._on_workspace, LATCHED),
                (MarkerArray, 'obstacles', self._on_obstacles, OBSTACLES),
                (String, 'robot_description', self._on_description, LATCHED)):
            self.create_subscription(message_type, topic, callback, qos, **quiet)
        self._triggers = {name: self.create_client(Trigger, f'{self.simulator}/{name}')
                          for name in SERVICES}
        self._get_parameters, self._set_parameters, self._set_atomically = (
            self.create_client(kind, f'{self.simulator}/{name}') for kind, name in (
                (GetParameters, 'get_parameters'), (SetParameters, 'set_parameters'),
                (SetParametersAtomically, 'set_parameters_atomically')))
        self.create_timer(1.0 / FOLLOW_RATE, self._follow)
        self.create_timer(0.5, self._watch_simulator)
        self.create_timer(1.0 / TABLE_READS, self._read_stale_table)
        self._watch_simulator()

    def destroy_node(self):
        """Destroy the reader node, then this one."""
        self._reader.destroy_node()
        return super().destroy_node()

    # ------------------------------------------------------------------ what the page asks
    def command(self, name, value):
        """Send one joint's value (rad / m) on joint_commands; callable from any thread."""
        self.hand(lambda: self.commands.publish(JointState(name=[name], position=[value])))

    def target(self, position, rotation):
        """Ask the IK for the tool at ``position`` (m) with ``rotation`` (3x3), at most 30 Hz."""
        message = PoseStamped()
        message.header.frame_id = self._marker_frame or 'world'
        p, o = message.pose.position, message.pose.orientation
        p.x, p.y, p.z = (float(v) for v in position)
        o.x, o.y, o.z, o.w = matrix_to_quaternion(rotation).tolist()
        self._pending_target = message

    def call(self, service):
        """Call ~/<service> and show the answer; Set first sets the table (ROS thread)."""
        if not self._triggers[service].service_is_ready():
            self.page.show_answer(f'{service}: {SIMULATOR} is not answering')
        elif service == 'set':
            self.set_table(self.page.table.table)
        else:
            self._call_trigger(service)

    def _call_trigger(self, service, then=None):
        def answered(done):
            self.page.show_answer(_answer_text(service, done))
            if then is not None and done.result() is not None and done.result().success:
                then()
        self._triggers[service].call_async(Trigger.Request()).add_done_callback(answered)

    def choose_preset(self, name):
        """Set the simulator's preset parameter, which fills its table (ROS thread)."""
        request = SetParameters.Request(parameters=[
            Parameter('preset', value=name).to_parameter_msg()])
        asked_at = time.monotonic()

        def answered(done):
            result = done.result()
            if result is not None and result.results and all(
                    r.successful for r in result.results):
                # The node fills its table after answering: a read now could give the old
                # one, so reads wait for the fill's parameter event, and older ones are void.
                # Meanwhile the page shows the preset's table as the node will fill it.
                self.page.table.forget()
                self._show_preset_table(name)
                self._table_epoch += 1
                filled = self._table_event_at > asked_at  # its event came before the answer
                self._table_stale = True
                self._awaiting_fill = not filled
                self._read_stale_table()
            self.page.show_answer(_parameters_text(
                done, f'preset {name}: the table is filled; Set builds it'))
        self._set_parameters.call_async(request).add_done_callback(answered)

    def _show_preset_table(self, name):
        """Show built-in preset ``name``'s table, as the node fills it from the same file."""
        try:
            self.page.table.show(Table.from_parameters(to_radians(preset_parameters(name))),
                                 name)
        except (OSError, KeyError, TypeError, ValueError) as error:  # until the node's is read
            self._refused(f'preset {name}: {error}')

    def set_table(self, table):
        """Set: the cells as parameters, atomically; then ~/set. Show the refusal if any."""
        if table is None:
            return self._call_trigger('set', self.page.table.set_done)
        parameters = [Parameter(name, value=value).to_parameter_msg()
                      for name, value in table.to_parameters().items()]
        for message in parameters:  # typed as the node declares them, even when empty
            if message.name in ('joint_names', 'joint_types'):
                message.value.type = ParameterType.PARAMETER_STRING_ARRAY
            elif message.name != 'convention':
                message.value.type = ParameterType.PARAMETER_DOUBLE_ARRAY

        def answered(done):
            result = done.result()
            if result is None:
                self.page.show_answer(f'set: {SIMULATOR} did not answer')
            elif not result.result.successful:
                self.page.show_answer(f'set refused, the running robot is unchanged: '
                                      f'{result.result.reason}')
            else:
                self._call_trigger('set', self.page.table.set_done)
        self._set_atomically.call_async(SetParametersAtomically.Request(
            parameters=parameters)).add_done_callback(answered)

    # ------------------------------------------------------------------ the simulator
    def _watch_simulator(self):
        """Show whether the simulator is on the graph; on its return, read its table."""
        present = (SIMULATOR, self._namespace) in self.get_node_names_and_namespaces()
        if present != self._present:
            self._present = present
            self.page.status.content = (f'connected to {self.simulator}' if present else
                                        f'waiting for {SIMULATOR} in {self._namespace}')
            self._table_stale, self._awaiting_fill = present, False

    def _take_streams(self):
        """Take the latest joint_states, end_effector_pose and manipulability; the events."""
        latest = []
        for stream in self._streams:
            message = taken = take_queued(stream)
            while taken is not None:
                message, taken = taken, take_queued(stream)
            latest.append(message)
        state, pose, manipulability = latest
        if state is not None and len(state.name) == len(state.position):
            self._state = state
        self._pose = pose if pose is not None else self._pose
        if manipulability is not None:
            self._manipulability = manipulability.data
        for _ in range(EVENT_DEPTH):
            event = take_queued(self._events)
            if event is None:
                break
            self._on_parameter_event(event)
        else:  # as many as are kept: older ones may have been dropped, one naming the table
            self._table_heard()

    def _follow(self):
        """Move the controls, readout and gizmo to the latest state: FOLLOW_RATE at most."""
        self._take_streams()
        state = self._state
        if state is not None and (state is not self._shown_state or self.page.joints.holding):
            self._shown_state = state
            self.page.joints.show(zip(state.name, state.position))
        if self._pose is not None:
            transform = pose_to_matrix(self._pose.pose)
            if np.all(np.isfinite(transform)):  # a spoofed pose may hold NaN
                self.page.show_pose(transform, self._manipulability)
                self._show_solutions(state, transform)
            self._pose = None
        if self._pending_target is not None:
            self.targets.publish(self._pending_target)
            self._pending_target = None

    def _show_solutions(self, state, transform):
        """Show the IK solutions of the pose ``transform`` the robot shows at ``state``."""
        key = None if state is None else (self._robot, tuple(state.name), tuple(state.position))
        if key is not None and key == self._solved_for:
            return  # at rest the state comes again: the same solutions
        self._solutions = None if key is None else PoseSolutions.of(*key, transform)
        self._solved_for = key if self._solutions else None
        self.page.show_solutions(self._solutions.markdown() if self._solutions else '')

    def step_solution(self, by):
        """Command the robot to the solution ``by`` on from the one shown (ROS thread)."""
        if self._solutions is None:
            return self.page.show_answer('no solutions of this pose to step through')
        self.commands.publish(JointState(name=list(self._robot.joint_names),
                                         position=self._solutions.step(by).tolist()))

    # ------------------------------------------------------------------ what arrives
    def _on_markers(self, array):
        for marker in array.markers:
            if marker.header.frame_id:
                self._marker_frame = marker.header.frame_id[:256]
        self._apply(self.page.robot, array)
        if self.scene_updated is not None:
            self.scene_updated(array)

    def _on_workspace(self, array):
        self._apply(self.page.workspace, array)

    def _on_obstacles(self, array):
        self._apply(self.page.obstacles, array)

    def _apply(self, viewer, array):
        changes = [('DELETEALL', None) if m.action == Marker.DELETEALL else
                   ('DELETE', (m.ns, m.id)) if m.action == Marker.DELETE else
                   ('ADD', spec_from_marker(m)) for m in array.markers]
        problems = self.page.apply_markers(viewer, changes)
        if problems:
            self._refused(f'{len(problems)} marker(s): {problems[0]}')

    def _refused(self, text):
        """Say on the page and in the log what was not shown; the last good state stays."""
        self.page.show_note(shortened(text))
        self.get_logger().warning(shortened(text), throttle_duration_sec=1.0)

    def _on_description(self, message):
        """Rebuild one control per moving joint when the robot changes."""
        if message.data == self._description:
            return
        try:
            controls = joint_controls(message.data)
        except ValueError as error:
            return self._refused(str(error))
        self._description = message.data
        self.page.show_note('')
        self.page.joints.rebuild(controls)
        self._shown_state = None
        self._table_stale = True

    def _on_parameter_event(self, event):
        if event.node != self.simulator:
            return
        changed = list(event.new_parameters) + list(event.changed_parameters)
        if any(p.name in ROBOT_PARAMETERS for p in changed):
            self._table_heard()

    def _table_heard(self):
        """Note that the simulator's table may have changed: it is read again soon."""
        if self._table_stale and not self._awaiting_fill:
            return
        self._table_stale, self._awaiting_fill = True, False
        self._table_event_at = time.monotonic()
        self._read_stale_table()  # at once after a quiet spell; else from the timer

    def _read_stale_table(self):
        """Read the simulator's table if a change was heard: TABLE_READS a second at most."""
        now = time.monotonic()
        if (not self._table_stale or now - self._table_read_at < 1.0 / TABLE_READS
                or self._awaiting_fill
                or not self._get_parameters.service_is_ready()):
            return
        self._table_stale, self._table_read_at = False, now
        names, epoch = list(ROBOT_PARAMETERS) + ['preset'], self._table_epoch
        future = self._get_parameters.call_async(GetParameters.Request(names=names))

        def answered(done):
            result = done.result()
            if result is None or len(result.values) != len(names) or epoch != self._table_epoch:
                return
            values = {name: Parameter.from_parameter_msg(ParameterMessage(
                name=name, value=value)).value for name, value in zip(names, result.values)}
            preset = values.pop('preset')
            try:
                table = Table.from_parameters(values)
            except (KeyError, TypeError, ValueError) as error:
                return self._refused(f'the D-H table: {error}')
            self.page.table.show(table, preset)
            self._robot = PoseSolutions.robot_of(values)
        future.add_done_callback(answered)


def _unused(message):
    """Stand in for the callback of a subscription that no executor waits on."""


def _answer_text(service, done):
    """Return a Trigger answer as the page shows it."""
    result = done.result()
    if result is None:
        return f'{service}: no answer'
    return result.message if result.success else f'**refused**: {result.message}'


def _parameters_text(done, success_text):
    """Return a SetParameters answer as the page shows it."""
    result = done.result()
    if result is None or not result.results:
        return 'no answer'
    refused = [r.reason for r in result.results if not r.successful]
    return f'**refused**: {"; ".join(refused)}' if refused else success_text

"""
dh_sim_panel: the seed's control panel in a browser, as a client of a running dh_sim_node.

    dh_sim_panel [--host 127.0.0.1] [--port 8080] [--ros-args -r __ns:=/arm1]

A viser server (its own threads) serves the page; rclpy spins this node in the main
thread. The page shows what the node publishes (robot_markers applied as RViz applies
them, workspace_markers behind a toggle, the n/o/a/P readout) and talks to it only through
its public interface: a joint control sends joint_commands when a person edits it, the
buttons call the services, the D-H table sets the parameters atomically and calls ~/set,
and the gizmo at the tool publishes target_pose. Work from viser's threads is handed to
the ROS thread through a queue and a guard condition.
"""

import argparse
from dataclasses import replace
import math
import queue
import sys
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
from rcl_interfaces.msg import Parameter as ParameterMessage, ParameterEvent, ParameterType
from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
import rclpy
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from .compat import quiet_publisher, quiet_subscription, take_queued
from .conversions import pose_to_matrix, spec_from_marker
from .lifecycle import init_or_report, shortened, spin_until_shutdown
from .node import NODE_NAME as SIMULATOR
from .qos import LATCHED
from ..controls import joint_controls, readout_markdown, Table
from ..markers import room_of
from ..parameters import PRESET_NAMES, ROBOT_PARAMETERS
from ..robot import JOINT_TYPES
from ..viewer import MarkerViewer

PANEL_NAME = 'dh_sim_panel'
FOLLOW_RATE = 30.0  # Hz: controls, readout and gizmo follow the robot at most this often
DRAG_PAUSE = 0.5  # s without a drag update after which the gizmo follows the tool again
EDIT_PAUSE = 1.0  # s after a person's last edit of a joint before its control follows again
LOOPBACK = ('127.0.0.1', 'localhost', '::1')
SERVICES = ('home', 'random', 'set', 'workspace', 'save')
_CONVENTIONS = ('standard', 'modified')


class PanelNode(Node):
    """The ROS side of the panel: subscriptions, clients, and the page it keeps current."""

    def __init__(self, server, **kwargs):
        # No parameters of its own, and no QoS-event handlers: every entity costs each wake-up.
        super().__init__(PANEL_NAME, start_parameter_services=False, **kwargs)
        self.server = server
        self._work = queue.SimpleQueue()
        self._wake = self.create_guard_condition(self._do_handed_work)
        namespace = self.get_namespace()
        self.simulator = (namespace.rstrip('/') + '/' + SIMULATOR)
        self._namespace = namespace
        self._present = None
        self._description = None
        self._controls = []
        self._state = None
        self._shown_state = None
        self._loop = server.get_event_loop()
        self._edited_at = {}  # joint name: monotonic s of a person's last edit; viser's loop only
        self._pose = None
        self._manipulability = None
        self._pending_target = None
        self._tool_orientation = None  # of the latest end_effector_pose
        self._drag_orientation = None  # held while the person drags the gizmo
        self._dragged_at = -math.inf  # monotonic s of the last drag update
        self._marker_frame = None  # frame_id of the robot's markers
        self._framed_room = None  # the room the camera was last framed on
        self.scene_updated = None  # called with each robot_markers array once it is drawn
        self._table = None
        self._table_dirty = False
        self._cells = []

        quiet = quiet_subscription()
        self.commands = self.create_publisher(JointState, 'joint_commands', 10,
                                              **quiet_publisher())
        self.targets = self.create_publisher(PoseStamped, 'target_pose', 10, **quiet_publisher())
        # The state streams (at the command rate) are read by a node that no executor waits
        # on: _follow takes the latest of each FOLLOW_RATE times a second, so 100 Hz of
        # commands do not wake the panel 300 times a second.
        self._reader = Node(f'_{PANEL_NAME}_reader', namespace=self.get_namespace(),
                            context=self.context, use_global_arguments=False,
                            start_parameter_services=False)
        self._streams = [self._reader.create_subscription(message_type, topic, _unused, 1,
                                                          **quiet)
                         for message_type, topic in ((JointState, 'joint_states'),
                                                     (PoseStamped, 'end_effector_pose'),
                                                     (Float64, 'manipulability'))]
        for message_type, topic, callback, qos in (
                (MarkerArray, 'robot_markers', self._on_markers, LATCHED),
                (MarkerArray, 'workspace_markers', self._on_workspace, LATCHED),
                (String, 'robot_description', self._on_description, LATCHED),
                (ParameterEvent, '/parameter_events', self._on_parameter_event, 10)):
            self.create_subscription(message_type, topic, callback, qos, **quiet)
        self._triggers = {name: self.create_client(Trigger, f'{self.simulator}/{name}')
                          for name in SERVICES}
        self._get_parameters = self.create_client(GetParameters,
                                                  f'{self.simulator}/get_parameters')
        self._set_parameters = self.create_client(SetParameters,
                                                  f'{self.simulator}/set_parameters')
        self._set_atomically = self.create_client(
            SetParametersAtomically, f'{self.simulator}/set_parameters_atomically')
        self._build_page()
        self.create_timer(1.0 / FOLLOW_RATE, self._follow)
        self.create_timer(0.5, self._watch_simulator)
        self._watch_simulator()

    # ------------------------------------------------------------------ threads
    def hand(self, work):
        """Run ``work()`` on the ROS thread soon; callable from any thread (viser's)."""
        self._work.put(work)
        self._wake.trigger()

    def _do_handed_work(self):
        while True:
            try:
                work = self._work.get_nowait()
            except queue.Empty:
                return
            work()

    # ------------------------------------------------------------------ the page
    def _build_page(self):
        gui = self.server.gui
        self.status = gui.add_markdown(f'waiting for {SIMULATOR} in {self._namespace}')
        self.joints_folder = gui.add_folder('Joints')
        self._sliders = []
        with gui.add_folder('Commands'):
            for name in ('Home', 'Random', 'Set', 'Workspace', 'Save'):
                button = gui.add_button(name)
                button.on_click(self._button(name))
            self.show_workspace = gui.add_checkbox('Show workspace', True)
            self.show_workspace.on_update(
                lambda _: self.workspace.set_visible(self.show_workspace.value))
            self.answer = gui.add_markdown('')
        with gui.add_folder('Readout'):
            self.readout = gui.add_markdown('')
        self.table_folder = gui.add_folder('D-H table', expand_by_default=False)
        with self.table_folder:
            self.preset = gui.add_dropdown('Preset', PRESET_NAMES, initial_value=PRESET_NAMES[0])
            self.preset.on_update(self._on_preset_chosen)
            add_row, remove_row = gui.add_button('Add row'), gui.add_button('Remove row')
            add_row.on_click(lambda event: self.hand(lambda: self._edit_table(
                self._table.with_row_added())) if event.client else None)
            remove_row.on_click(lambda event: self.hand(lambda: self._edit_table(
                self._table.with_row_removed())) if event.client else None)
        self.robot = MarkerViewer(self.server.scene, '/robot')
        self.workspace = MarkerViewer(self.server.scene, '/workspace')
        # Translation only: the tool keeps the orientation it had when the drag began.
        self.gizmo = self.server.scene.add_transform_controls(
            '/target', scale=0.2, disable_rotations=True, visible=False)
        self.gizmo.on_update(self._on_gizmo)

    def _button(self, name):
        def clicked(event):
            if event.client is not None:
                self.hand(lambda: self._call(name.lower()))
        return clicked

    def _show_answer(self, text):
        self.answer.content = text

    # ------------------------------------------------------------------ the simulator
    def _watch_simulator(self):
        """Show whether the simulator is on the graph; on its return, read its table."""
        present = (SIMULATOR, self._namespace) in self.get_node_names_and_namespaces()
        if present == self._present:
            return
        self._present = present
        if present:
            self.status.content = f'connected to {self.simulator}'
            self._read_table()
        else:
            self.status.content = f'waiting for {SIMULATOR} in {self._namespace}'

    def _call(self, service):
        """Call ~/<service> and show the answer."""
        client = self._triggers[service]
        if not client.service_is_ready():
            self._show_answer(f'{service}: {SIMULATOR} is not answering')
            return
        if service == 'set':
            return self._set_table()
        future = client.call_async(Trigger.Request())
        future.add_done_callback(lambda done: self._show_answer(_answer_text(service, done)))

    # ------------------------------------------------------------------ state
    def destroy_node(self):
        """Destroy the reader node, then this one."""
        self._reader.destroy_node()
        return super().destroy_node()

    def _take_streams(self):
        """Take the latest joint_states, end_effector_pose and manipulability, if any came."""
        latest = []
        for stream in self._streams:
            message = taken = take_queued(stream)
            while taken is not None:
                message, taken = taken, take_queued(stream)
            latest.append(message)
        state, pose, manipulability = latest
        if state is not None:
            self._state = state
        if pose is not None:
            self._pose = pose
        if manipulability is not None:
            self._manipulability = manipulability.data

    def _follow(self):
        """Move the controls, readout and gizmo to the latest state: FOLLOW_RATE at most."""
        self._take_streams()
        state = self._state
        if state is not None and (state is not self._shown_state or self._edited_at):
            self._shown_state = state
            self._loop.call_soon_threadsafe(self._show_joints,
                                            list(zip(self._controls, self._sliders)),
                                            dict(zip(state.name, state.position)))
        pose = self._pose
        if pose is not None:
            transform = pose_to_matrix(pose.pose)
            self.readout.content = readout_markdown(transform, self._manipulability)
            self._tool_orientation = pose.pose.orientation
            if time.monotonic() - self._dragged_at > DRAG_PAUSE:
                self.gizmo.position = tuple(transform[:3, 3])
                self.gizmo.visible = True
            self._pose = None
        if self._pending_target is not None:
            self.targets.publish(self._pending_target)
            self._pending_target = None

    def _show_joints(self, controls, values):
        """
        Move each control to its joint's value, except those a person edited just now.

        Runs on viser's loop, where a person's edit is taken (see _joint_edited), so the two
        never interleave; a joint stays as the person left it for EDIT_PAUSE, so that the
        robot moving toward their first keystroke never rewrites the box they are typing in.
        """
        now = time.monotonic()
        for name, edited_at in list(self._edited_at.items()):
            if now - edited_at >= EDIT_PAUSE:
                del self._edited_at[name]
        for control, slider in controls:
            if control.name in values and control.name not in self._edited_at:
                shown = round(control.shown(values[control.name]), 6)
                if slider.value != shown:
                    try:
                        slider.value = shown
                    except RuntimeError:  # removed since: another robot's controls follow
                        return

    def _on_gizmo(self, event):
        """Ask the IK for the tool position the person dragged the gizmo to (the latest wins)."""
        if event.client is None:
            return
        now = time.monotonic()
        if now - self._dragged_at > DRAG_PAUSE:  # a new drag: hold the tool's orientation
            self._drag_orientation = self._tool_orientation
        self._dragged_at = now
        if self._drag_orientation is None:
            return
        message = PoseStamped()
        message.header.frame_id = self._frame_id()
        message.pose.orientation = self._drag_orientation
        p = message.pose.position
        p.x, p.y, p.z = (float(v) for v in self.gizmo.position)
        self._pending_target = message

    def _frame_id(self):
        """Return the frame the robot's markers are in: the simulator's frame_id."""
        return self._marker_frame or 'world'

    # ------------------------------------------------------------------ markers
    def _on_markers(self, array):
        self._apply(self.robot, array, frame=True)
        if self.scene_updated is not None:
            self.scene_updated(array)
        room = self.robot.specs.get(('room', 0))
        if room is not None and room.points is not None:
            key = room.points.tobytes()
            if key != self._framed_room:
                self._framed_room = key
                self._frame_camera()

    def _on_workspace(self, array):
        self._apply(self.workspace, array)
        self.workspace.set_visible(self.show_workspace.value)

    def _apply(self, viewer, array, frame=False):
        """Apply a MarkerArray to ``viewer`` in order: ADD, DELETE and DELETEALL by ns/id."""
        for marker in array.markers:
            if frame and marker.header.frame_id:
                self._marker_frame = marker.header.frame_id
            if marker.action == Marker.DELETEALL:
                viewer.delete_all()
            elif marker.action == Marker.DELETE:
                viewer.delete(marker.ns, marker.id)
            else:
                viewer.add(spec_from_marker(marker))

    def _frame_camera(self):
        """Point the initial camera (and every open page's) at the robot's room."""
        specs = list(self.robot.specs.values())
        if not specs:
            return
        low, high = room_of(specs)
        centre, size = (low + high) / 2.0, float(np.max(high - low))
        eye = centre + size * np.array([0.75, -0.9, 0.45])
        camera = self.server.initial_camera
        camera.position, camera.look_at = tuple(eye), tuple(centre)
        for client in self.server.get_clients().values():
            client.camera.position, client.camera.look_at = tuple(eye), tuple(centre)

    # ------------------------------------------------------------------ joints
    def _on_description(self, message):
        """Rebuild one control per moving joint when the robot changes."""
        if message.data == self._description:
            return
        try:
            controls = joint_controls(message.data)
        except ValueError as error:
            self.get_logger().warning(shortened(str(error)), throttle_duration_sec=1.0)
            return
        self._description = message.data
        for slider in self._sliders:
            slider.remove()
        self._sliders = []
        self._controls = controls
        with self.joints_folder:
            for control in controls:
                low, high = control.shown(control.lower), control.shown(control.upper)
                step = 0.1 if control.unit == '°' else 0.001
                slider = self.server.gui.add_slider(
                    control.name, min=low, max=high, step=step,
                    initial_value=min(max(0.0, low), high),
                    marks=((low, f'{low:g} {control.unit}'), (high, f'{high:g} {control.unit}')),
                    hint=f'{control.joint_type} joint, in {control.unit}')
                slider.on_update(self._joint_edited(control, slider))
                self._sliders.append(slider)
        self._shown_state = None
        self._read_table()

    def _joint_edited(self, control, slider):
        # A coroutine: viser awaits it on its loop right after taking the person's number,
        # before _show_joints can run there and write the robot's value over it.
        async def edited(event):
            if event.client is None:  # the panel following joint_states: never echoed
                return
            self._edited_at[control.name] = time.monotonic()
            value = control.taken(slider.value)
            self.hand(lambda: self.commands.publish(
                JointState(name=[control.name], position=[value])))
        return edited

    # ------------------------------------------------------------------ the D-H table
    def _on_parameter_event(self, event):
        if event.node != self.simulator:
            return
        changed = {p.name for p in list(event.new_parameters) + list(event.changed_parameters)}
        if changed & set(ROBOT_PARAMETERS) and not self._table_dirty:
            self._read_table()

    def _read_table(self):
        """Ask the simulator for its table parameters; fill the cells from the answer."""
        if not self._get_parameters.service_is_ready():
            return
        names = list(ROBOT_PARAMETERS) + ['preset']
        future = self._get_parameters.call_async(GetParameters.Request(names=names))

        def answered(done):
            result = done.result()
            if result is None or len(result.values) != len(names):
                return
            values = {name: Parameter.from_parameter_msg(ParameterMessage(
                name=name, value=value)).value for name, value in zip(names, result.values)}
            preset = values.pop('preset')
            try:
                table = Table.from_parameters(values)
            except (KeyError, TypeError, ValueError):
                return
            if preset in PRESET_NAMES and self.preset.value != preset:
                self.preset.value = preset
            self._table_dirty = False
            self._show_table(table)
        future.add_done_callback(answered)

    def _on_preset_chosen(self, event):
        if event.client is None:
            return
        name = self.preset.value

        def choose():
            self._table_dirty = False
            request = SetParameters.Request(parameters=[
                Parameter('preset', value=name).to_parameter_msg()])
            future = self._set_parameters.call_async(request)
            future.add_done_callback(lambda done: self._show_answer(
                _parameters_text(done, f'preset {name}: the table is filled; Set builds it')))
        self.hand(choose)

    def _edit_table(self, table):
        self._table_dirty = True
        self._show_table(table)

    def _show_table(self, table):
        """Rebuild the table's cells for ``table``."""
        self._table = table
        for handle in self._cells:
            handle.remove()
        self._cells = []
        gui = self.server.gui

        def cell(handle, field, row=None, convert=float):
            def edited(event):
                if event.client is None:
                    return
                value = handle.value

                def take():
                    if row is None:
                        self._edit_table_field(field, convert(value))
                    else:
                        self._table_dirty = True
                        self._table = self._table.with_cell(row, field, convert(value))
                self.hand(take)
            handle.on_update(edited)
            return handle

        with self.table_folder:
            self._cells.append(cell(gui.add_dropdown(
                'convention', _CONVENTIONS, initial_value=table.convention), 'convention',
                convert=str))
            for field, label in (('base_xyz', 'base xyz (m)'), ('base_rpy', 'base rpy (°)'),
                                 ('tool_xyz', 'tool xyz (m)'), ('tool_rpy', 'tool rpy (°)')):
                self._cells.append(cell(gui.add_vector3(label, tuple(getattr(table, field))),
                                        field, convert=tuple))
            for index, row in enumerate(table.rows):
                folder = gui.add_folder(f'Row {index + 1}: {row.name}', expand_by_default=False)
                self._cells.append(folder)
                with folder:
                    cell(gui.add_text('name', row.name), 'name', index, str)
                    cell(gui.add_dropdown('type', JOINT_TYPES, initial_value=row.joint_type),
                         'joint_type', index, str)
                    for field in ('theta', 'd', 'a', 'alpha', 'joint_min', 'joint_max',
                                  'joint_offset'):
                        label = {'theta': 'θ', 'alpha': 'α', 'joint_min': 'min',
                                 'joint_max': 'max', 'joint_offset': 'offset'}.get(field, field)
                        cell(gui.add_number(f'{label} ({row.unit(field)})',
                                            float(getattr(row, field)), step=0.001),
                             field, index)

    def _edit_table_field(self, field, value):
        self._table_dirty = True
        self._table = replace(self._table, **{field: value})

    def _set_table(self):
        """Set: the cells as parameters, atomically; then ~/set. Show the refusal if any."""
        if self._table is None:
            self._call_set()
            return
        parameters = [Parameter(name, value=value).to_parameter_msg()
                      for name, value in self._table.to_parameters().items()]
        for message in parameters:  # typed as the node declares them, even when empty
            if message.name in ('joint_names', 'joint_types'):
                message.value.type = ParameterType.PARAMETER_STRING_ARRAY
            elif message.name != 'convention':
                message.value.type = ParameterType.PARAMETER_DOUBLE_ARRAY
        future = self._set_atomically.call_async(
            SetParametersAtomically.Request(parameters=parameters))

        def answered(done):
            result = done.result()
            if result is None:
                self._show_answer(f'set: {SIMULATOR} did not answer')
            elif not result.result.successful:
                self._show_answer(f'set refused, the running robot is unchanged: '
                                  f'{result.result.reason}')
            else:
                self._call_set()
        future.add_done_callback(answered)

    def _call_set(self):
        future = self._triggers['set'].call_async(Trigger.Request())

        def answered(done):
            self._show_answer(_answer_text('set', done))
            result = done.result()
            if result is not None and result.success:
                self._table_dirty = False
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


def parse_arguments(argv):
    """Return the panel's own options (--host, --port) from ``argv`` without the ROS ones."""
    parser = argparse.ArgumentParser(prog=PANEL_NAME, description=__doc__.split('\n')[1])
    parser.add_argument('--host', default='127.0.0.1',
                        help='address to serve the page on (default 127.0.0.1: this machine)')
    parser.add_argument('--port', type=int, default=8080, help='port (default 8080)')
    return parser.parse_args(remove_ros_args(argv)[1:])


def main(args=None):
    """Serve the panel until Ctrl-C or SIGTERM; return 0, or 1 when it cannot start."""
    argv = sys.argv if args is None else args
    options = parse_arguments(argv)
    if not init_or_report(PANEL_NAME, argv):
        return 1
    logger = get_logger(PANEL_NAME)
    try:
        import viser
        server = viser.ViserServer(host=options.host, port=options.port, verbose=False)
    except (OSError, RuntimeError) as error:
        logger.error(f'cannot serve on {options.host}:{options.port}: {error}')
        rclpy.try_shutdown()
        return 1
    server.gui.configure_theme(control_width='large')
    node = None
    try:
        node = PanelNode(server)
        if server.get_port() != options.port:
            logger.warning(f'port {options.port} is in use; serving on {server.get_port()}')
        if options.host not in LOOPBACK:
            logger.warning(f'serving on {options.host}: anyone who can reach port '
                           f'{server.get_port()} can move the robot')
        host = options.host if ':' not in options.host else f'[{options.host}]'
        print(f'{PANEL_NAME}: open http://{host}:{server.get_port()} for {node.simulator}',
              flush=True)
        spin_until_shutdown(node)
    except KeyboardInterrupt:  # Ctrl-C while the page was still being built
        pass
    finally:
        if node is not None:
            node.destroy_node()
        server.stop()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())

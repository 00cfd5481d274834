"""
dh_sim_panel's page on a viser server: the layout, the joints, the D-H table and the gizmo.

Plain parts, without rclpy: ``Page`` takes ``hand(work)``, which runs ``work()`` on the ROS
thread, and ``simulator``, what the page asks of the simulator (``command``, ``call``,
``choose_preset``, ``target``, ``step_solution``), and is told what the simulator publishes
and answers (``joints.rebuild`` and ``joints.show``, ``show_pose``, ``table.show``,
``apply_markers``, ``show_answer``, ``show_note``, ``show_solutions``). Every value a page sends
is checked before it is used, as if it came from a hostile peer: a browser, or a
hand-made websocket client, may send anything.
"""

from dataclasses import replace
import math
import time

import numpy as np

from .controls import checked_cell, checked_joint_value, DEGREE, readout_markdown
from .viewer import MarkerViewer
from ..kinematics import CONVENTIONS
from ..markers import robot_view
from ..parameters import PRESET_NAMES
from ..robot import JOINT_TYPES, TABLE_FIELDS

DRAG_PAUSE = 0.5  # s without a drag update after which the gizmo follows the tool again
EDIT_PAUSE = 1.0  # s after a person's last edit of a joint before its control follows again
BUTTONS = ('Home', 'Random', 'Set', 'Workspace', 'Save')
NO_SOLUTIONS = ('no solutions shown: the robot has no closed-form inverse kinematics, or '
                'the table read is not the running robot')
_LABELS = {'theta': 'θ', 'alpha': 'α', 'joint_min': 'min', 'joint_max': 'max',
           'joint_offset': 'offset'}


def _options(known, value):
    """Return a dropdown's options: ``known``, and ``value`` after them if it is not one."""
    return tuple(known) if value in known else tuple(known) + (str(value),)


class Page:
    """The whole page: status, joints, commands, readout, D-H table, scene and gizmo."""

    def __init__(self, server, simulator, hand, waiting_text):
        self.server = server
        self._simulator = simulator
        self._hand = hand
        gui = server.gui
        self.status = gui.add_markdown(waiting_text)
        self.note = gui.add_markdown('')  # what the panel refused of what arrived
        self.joints = JointControls(server, simulator)
        with gui.add_folder('Commands'):
            for name in BUTTONS:
                gui.add_button(name).on_click(self._clicked(name.lower()))
            self.show_workspace = gui.add_checkbox('Show workspace', True)
            self.show_workspace.on_update(lambda _: self.workspace.set_visible(
                self.show_workspace.value is True))
            self.answer = gui.add_markdown('')
        with gui.add_folder('Readout'):
            self.readout = gui.add_markdown('')
        with gui.add_folder('Solutions'):
            self.solutions = gui.add_markdown(NO_SOLUTIONS)
            for label, by in (('Previous solution', -1), ('Next solution', 1)):
                gui.add_button(label).on_click(self._stepped(by))
        self.table = TableEditor(server, simulator, hand, self.show_answer)
        self.robot = MarkerViewer(server.scene, '/robot')
        self.workspace = MarkerViewer(server.scene, '/workspace')
        self.obstacles = MarkerViewer(server.scene, '/obstacles')
        self.gizmo = Gizmo(server, simulator)
        self._framed = None  # the room the camera was last framed on

    def _clicked(self, service):
        """Return a button's click handler: a person's click calls ``service`` (ROS thread)."""
        return self._persons_click(lambda: self._simulator.call(service))

    def _stepped(self, by):
        """Return a solution button's handler: the arm moves ``by`` solutions on (ROS thread)."""
        return self._persons_click(lambda: self._simulator.step_solution(by))

    def _persons_click(self, work):
        """Return a click handler that runs ``work()`` on the ROS thread, for a person's click."""
        def clicked(event):
            if event.client is not None:
                self._hand(work)
        return clicked

    def show_solutions(self, text):
        """Show how many inverse-kinematics solutions the shown pose has, and which it is."""
        self.solutions.content = text or NO_SOLUTIONS

    def show_answer(self, text):
        """Show a service's or the parameters' answer under the buttons."""
        self.answer.content = text

    def show_note(self, text):
        """Show what the panel refused of what arrived, and that it kept the last good state."""
        self.note.content = f'**ignored**: {text}' if text else ''

    def show_pose(self, transform, manipulability):
        """Show the tool's 4x4 pose (m) in the readout and move the gizmo there."""
        self.readout.content = readout_markdown(transform, manipulability)
        self.gizmo.follow(transform)

    def apply_markers(self, viewer, changes):
        """
        Apply ``changes`` to ``viewer`` in order, as RViz applies a MarkerArray.

        Each change is ('DELETEALL', None), ('DELETE', (ns, id)) or ('ADD', MarkerSpec).
        Returns the problems of the markers left out, one text each.
        """
        problems = []
        for action, detail in changes:
            if action == 'DELETEALL':
                viewer.delete_all()
            elif action == 'DELETE':
                viewer.delete(*detail)
            else:
                problem = viewer.add(detail)
                if problem:
                    problems.append(problem)
        if viewer is self.workspace:
            viewer.set_visible(self.show_workspace.value is True)
        elif viewer is self.robot:
            self._frame_camera()
        return problems

    def _frame_camera(self):
        """
        Point the initial camera, and every open page's, at the robot, once for each robot.

        A robot is known by its room, which moves only with another robot; so a person's own
        view is never taken from them while the arm moves.
        """
        room = self.robot.specs.get(('room', 0))
        key = None if room is None or room.points is None else room.points.tobytes()
        if key is None or key == self._framed:
            return
        view = robot_view(list(self.robot.specs.values()))
        if view is None:
            return
        self._framed = key
        centre, distance = view
        eye = centre + distance * np.array([0.62, -0.74, 0.37])
        cameras = [self.server.initial_camera] + [
            client.camera for client in self.server.get_clients().values()]
        for camera in cameras:
            camera.position, camera.look_at = tuple(eye), tuple(centre)


class JointControls:
    """One slider and box per moving joint: they follow the robot, and send a person's edits."""

    def __init__(self, server, simulator):
        self._server = server
        self._simulator = simulator
        self._folder = server.gui.add_folder('Joints')
        self._controls = []  # (JointControl, slider)
        self._edited_at = {}  # joint name: monotonic s of a person's last edit; viser's loop

    def rebuild(self, controls):
        """Replace the sliders with one per JointControl (limits checked by joint_controls)."""
        for _, slider in self._controls:
            slider.remove()
        self._controls = []
        with self._folder:
            for control in controls:
                low, high = control.shown(control.lower), control.shown(control.upper)
                step = 0.1 if control.unit == DEGREE else 0.001
                slider = self._server.gui.add_slider(
                    control.name, min=low, max=high, step=step,
                    initial_value=min(max(0.0, low), high),
                    marks=((low, f'{low:g} {control.unit}'), (high, f'{high:g} {control.unit}')),
                    hint=f'{control.joint_type} joint, in {control.unit}')
                slider.on_update(self._edited(control, slider))
                self._controls.append((control, slider))

    def show(self, values):
        """Move the controls to ``values`` {name: rad or m}: callable from any thread."""
        self._server.get_event_loop().call_soon_threadsafe(
            self._show, list(self._controls), dict(values))

    @property
    def holding(self):
        """Return whether some joint is held for a person's edit (so show() is still due)."""
        return bool(self._edited_at)

    def _show(self, controls, values):
        """
        Move each control to its joint's value, except those a person edited just now.

        Runs on viser's loop, where a person's edit is taken (see _edited), so the two never
        interleave; a joint stays as the person left it for EDIT_PAUSE, so that the robot
        moving toward their first keystroke never rewrites the box they are typing in.
        """
        now = time.monotonic()
        for name, edited_at in list(self._edited_at.items()):
            if now - edited_at >= EDIT_PAUSE:
                del self._edited_at[name]
        for control, slider in controls:
            value = values.get(control.name)
            if value is None or not math.isfinite(value) or control.name in self._edited_at:
                continue
            shown = round(control.shown(value), 6)
            if slider.value != shown:
                try:
                    slider.value = shown
                except RuntimeError:  # removed since: another robot's controls follow
                    return

    def _edited(self, control, slider):
        """
        Return the slider's update handler: a person's value, checked, is commanded.

        A coroutine: viser awaits it on its loop right after taking the person's number,
        before _show can run there and write the robot's value over it.
        """
        async def edited(event):
            if event.client is None:  # the panel following joint_states: never echoed
                return
            value = checked_joint_value(control, slider.value)
            if value is None:  # not a number: the robot's own value comes back
                return
            self._edited_at[control.name] = time.monotonic()
            self._simulator.command(control.name, value)
        return edited


class TableEditor:
    """The D-H table: a preset list, one folder of cells per row, and Add / Remove row."""

    def __init__(self, server, simulator, hand, show_answer):
        self._gui = server.gui
        self._simulator = simulator
        self._hand = hand
        self._show_answer = show_answer
        self.table = None
        self.dirty = False  # edited here since the node's table was shown
        self._generation = 0  # one more each time the cells are rebuilt or forgotten
        self._cells = []
        self._folder = self._gui.add_folder('D-H table', expand_by_default=False)
        with self._folder:
            self.preset = self._gui.add_dropdown('Preset', PRESET_NAMES,
                                                 initial_value=PRESET_NAMES[0])
            self.preset.on_update(self._preset_chosen)
            for label, change in (('Add row', 'with_row_added'),
                                  ('Remove row', 'with_row_removed')):
                self._gui.add_button(label).on_click(self._row_button(change))

    def _row_button(self, change):
        """Return a row button's click handler: the table's method ``change`` makes the edit."""
        def edit():
            if self.table is not None:
                self._edit(getattr(self.table, change)())

        def clicked(event):
            if event.client is not None:
                self._hand(edit)
        return clicked

    def _preset_chosen(self, event):
        """Ask the simulator for the preset a person chose (not one the panel showed)."""
        name = self.preset.value
        if event.client is None or name not in PRESET_NAMES:
            return

        def choose():
            self.dirty = False
            self._simulator.choose_preset(name)
        self._hand(choose)

    def show(self, table, preset):
        """Show the node's ``table`` and ``preset`` (ROS thread), unless edits are pending."""
        if self.dirty:
            return
        if preset in PRESET_NAMES and self.preset.value != preset:
            self.preset.value = preset
        if self.table is None or table != self.table:
            self._rebuild(table)

    def _edit(self, table):
        """Show ``table``, an edit of a person's not yet sent with Set."""
        self.dirty = True
        self._rebuild(table)

    def forget(self):
        """Forget the table shown, and its cells: the node's is being replaced (a preset)."""
        self.table, self.dirty = None, False
        self._generation += 1
        self._remove_cells()

    def set_done(self):
        """Follow the node's table again: it took this one (~/set answered success)."""
        self.dirty = False

    def _rebuild(self, table):
        """Rebuild the cells for ``table``."""
        self.table = table
        self._generation += 1
        self._remove_cells()
        gui = self._gui
        with self._folder:
            self._cells.append(self._cell(gui.add_dropdown(
                'convention', _options(CONVENTIONS, table.convention),
                initial_value=table.convention), 'convention'))
            for field, label in (('base_xyz', 'base xyz (m)'), ('base_rpy', 'base rpy (°)'),
                                 ('tool_xyz', 'tool xyz (m)'), ('tool_rpy', 'tool rpy (°)')):
                self._cells.append(self._cell(gui.add_vector3(label, getattr(table, field)),
                                              field))
            for index, row in enumerate(table.rows):
                folder = gui.add_folder(f'Row {index + 1}: {row.name}', expand_by_default=False)
                self._cells.append(folder)
                with folder:
                    self._cell(gui.add_text('name', row.name), 'name', index)
                    self._cell(gui.add_dropdown('type', _options(JOINT_TYPES, row.joint_type),
                                                initial_value=row.joint_type), 'joint_type', index)
                    for field in TABLE_FIELDS:
                        self._cell(gui.add_number(f'{_LABELS.get(field, field)} '
                                                  f'({row.unit(field)})',
                                                  float(getattr(row, field)), step=0.001),
                                   field, index)

    def _remove_cells(self):
        """Remove every cell (and row folder) of the table shown."""
        for handle in self._cells:
            handle.remove()
        self._cells = []

    def _cell(self, handle, field, row=None):
        """
        Take a person's edits of ``handle`` into the table, once checked; return it.

        An edit that reaches the ROS thread after its table was replaced is dropped: it was
        meant for that table, not for the one shown now.
        """
        generation = self._generation

        def edited(event):
            if event.client is None:
                return
            value = checked_cell(field, handle.value)

            def take():
                if self.table is None or generation != self._generation:
                    return
                if value is None:  # refused: the cell shows the table's value again
                    self._show_answer(f'**ignored**: {field} takes no {handle.value!r}')
                    self._rebuild(self.table)
                    return
                self.dirty = True
                self.table = (replace(self.table, **{field: value}) if row is None
                              else self.table.with_cell(row, field, value))
            self._hand(take)
        handle.on_update(edited)
        return handle


class Gizmo:
    """Arrows at the tool; dragging them asks the IK for that position, orientation held."""

    def __init__(self, server, simulator):
        self._simulator = simulator
        self.handle = server.scene.add_transform_controls(
            '/target', scale=0.2, disable_rotations=True, visible=False)
        self.handle.on_update(self._dragged)
        self._tool = None  # the tool's 4x4 pose, last shown
        self._held = None  # its rotation when the drag began
        self._dragged_at = -math.inf

    def follow(self, transform):
        """Move the arrows to the tool at ``transform``, unless a person is dragging them."""
        self._tool = transform
        if time.monotonic() - self._dragged_at > DRAG_PAUSE:
            self.handle.position = tuple(float(v) for v in transform[:3, 3])
            self.handle.visible = True

    def _dragged(self, event):
        """Ask for the IK of the dragged position (m, world), the orientation held."""
        if event.client is None or self._tool is None:
            return
        now = time.monotonic()
        if now - self._dragged_at > DRAG_PAUSE:  # a new drag: hold the tool's orientation
            self._held = self._tool[:3, :3].copy()
        self._dragged_at = now
        position = np.asarray(self.handle.position, dtype=float)
        if position.shape == (3,) and np.all(np.isfinite(position)):
            self._simulator.target(position, self._held)


__all__ = ['BUTTONS', 'DRAG_PAUSE', 'EDIT_PAUSE', 'Gizmo', 'JointControls', 'NO_SOLUTIONS',
           'Page', 'TableEditor']

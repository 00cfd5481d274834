"""
ros2_control's view of the simulator, with no ROS in it: controllers, their lifecycle, claims.

The hardware is one system component, the simulator. Each joint has the command interface
``<joint>/position`` and the state interfaces ``<joint>/position`` and ``<joint>/velocity``.
A controller is loaded (unconfigured), configured (inactive), activated (active: it claims
its command interfaces) and deactivated, cleaned up or unloaded (finalized), as
controller_manager does it; a second claimant of a claimed interface is refused, and the
refusal names the first. Every call returns a ControllerRefused or None: a refused call
changes nothing. Never imports rclpy.
"""

from dataclasses import dataclass, field
import math

UNCONFIGURED, INACTIVE, ACTIVE, FINALIZED = 'unconfigured', 'inactive', 'active', 'finalized'
JOINT_TRAJECTORY = 'joint_trajectory_controller/JointTrajectoryController'
JOINT_STATE_BROADCASTER = 'joint_state_broadcaster/JointStateBroadcaster'
FORWARD_COMMAND = 'forward_command_controller/ForwardCommandController'
JOINT_GROUP_POSITION = 'position_controllers/JointGroupPositionController'
# the types this simulator has, and the base class each one's plugin derives from
CONTROLLER_TYPES = {JOINT_TRAJECTORY: 'controller_interface::ControllerInterface',
                    JOINT_STATE_BROADCASTER: 'controller_interface::ControllerInterface',
                    FORWARD_COMMAND: 'controller_interface::ChainableControllerInterface',
                    JOINT_GROUP_POSITION: 'controller_interface::ChainableControllerInterface'}
COMMAND_INTERFACES = ('position',)
STATE_INTERFACES = ('position', 'velocity')
BEST_EFFORT, STRICT, AUTO, FORCE_AUTO = 1, 2, 3, 4  # SwitchController's strictness
MAX_NAMES = 100  # controllers named in one request
MAX_NAME_LENGTH = 256


class ControllerRefused(ValueError):
    """A controller manager call that changes nothing; the words say which and why."""


@dataclass
class Controller:
    """
    One loaded controller: its ``name``, ``type``, lifecycle ``state``, and interfaces.

    ``command_interfaces`` and ``state_interfaces``: the full names it needs once
    configured (``<joint>/<interface>``); it claims the command ones while active.
    """

    name: str
    type: str  # noqa: A003 - the field's name in controller_manager_msgs/ControllerState
    state: str = UNCONFIGURED
    joints: tuple = ()
    command_interfaces: tuple = ()
    state_interfaces: tuple = ()

    @property
    def claimed(self):
        """Return the command interfaces it holds: all of them while active, else none."""
        return self.command_interfaces if self.state == ACTIVE else ()


@dataclass
class Hardware:
    """The one system component, the simulator: its name, joints and lifecycle state."""

    name: str
    joints: tuple
    state: str = ACTIVE

    @property
    def command_interfaces(self):
        """Return every command interface, ``<joint>/position``."""
        return tuple(f'{joint}/{kind}' for joint in self.joints for kind in COMMAND_INTERFACES)

    @property
    def state_interfaces(self):
        """Return every state interface, ``<joint>/position`` and ``<joint>/velocity``."""
        return tuple(f'{joint}/{kind}' for joint in self.joints for kind in STATE_INTERFACES)


def interfaces_of(controller_type, settings, hardware):
    """
    Return (joints, command interfaces, state interfaces) a controller configured so needs.

    ``settings``: its parameters (joints, command_interfaces, state_interfaces,
    interface_name, interfaces), as its node declares them. ControllerRefused names a
    joint or an interface the hardware does not have.
    """
    joints = tuple(settings.get('joints') or ())
    if controller_type == JOINT_STATE_BROADCASTER:
        wanted = tuple(settings.get('interfaces') or ()) or STATE_INTERFACES
        joints = joints or hardware.joints
        return joints, (), _full_names(joints, wanted, STATE_INTERFACES, 'interfaces', hardware)
    if not joints:
        raise ControllerRefused("'joints' is empty: a controller needs one joint at least")
    if len(set(joints)) != len(joints):
        raise ControllerRefused("'joints' names a joint twice")
    if controller_type == JOINT_TRAJECTORY:
        commands = tuple(settings.get('command_interfaces') or ())
        states = tuple(settings.get('state_interfaces') or ())
        if not commands or not states:
            raise ControllerRefused("'command_interfaces' and 'state_interfaces' must each "
                                    'name one interface at least')
        return (joints, _full_names(joints, commands, COMMAND_INTERFACES,
                                    'command_interfaces', hardware),
                _full_names(joints, states, STATE_INTERFACES, 'state_interfaces', hardware))
    interface = settings.get('interface_name') or 'position'
    commands = _full_names(joints, (interface,), COMMAND_INTERFACES, 'interface_name',
                           hardware)
    return joints, commands, ()


def _full_names(joints, kinds, offered, parameter, hardware):
    """Return ``<joint>/<kind>`` of each pair; ControllerRefused for one not offered."""
    unknown = [joint for joint in joints if joint not in hardware.joints]
    if unknown:
        raise ControllerRefused(f"joint(s) {', '.join(unknown)} are not joints of the "
                                f'hardware {hardware.name}')
    other = [kind for kind in kinds if kind not in offered]
    if other:
        raise ControllerRefused(f"{parameter}: {', '.join(other)} not offered; the hardware "
                                f"has {', '.join(offered)}")
    return tuple(f'{joint}/{kind}' for joint in joints for kind in kinds)


@dataclass
class Switch:
    """What a switch_controller did: ``ok``, and the words of each thing skipped or refused."""

    ok: bool
    messages: list = field(default_factory=list)

    @property
    def message(self):
        """Return the words, one line each."""
        return '\n'.join(self.messages)


class ControllerManager:
    """The controllers of ``hardware`` (a Hardware), in the order they were loaded."""

    def __init__(self, hardware):
        self.hardware = hardware
        self.controllers = {}

    def controller(self, name):
        """Return the loaded controller ``name``; ControllerRefused when there is none."""
        if name not in self.controllers:
            raise ControllerRefused(f"no controller named '{_shown(name)}' is loaded")
        return self.controllers[name]

    def claimant(self, interface):
        """Return the active controller that claims ``interface``, or None."""
        return next((c for c in self.controllers.values() if interface in c.claimed), None)

    def load(self, name, controller_type):
        """Load a controller of ``controller_type`` as ``name``: unconfigured."""
        if not name or len(name) > MAX_NAME_LENGTH:
            raise ControllerRefused(f'a controller name is 1 to {MAX_NAME_LENGTH} characters')
        if name in self.controllers:
            raise ControllerRefused(f"a controller named '{name}' is already loaded")
        if controller_type not in CONTROLLER_TYPES:
            raise ControllerRefused(
                f"controller '{name}': type '{_shown(controller_type)}' is not one this "
                f"simulator has ({', '.join(CONTROLLER_TYPES)})")
        self.controllers[name] = Controller(name, controller_type)

    def configure(self, name, settings):
        """Configure ``name`` from ``settings`` (its parameters): inactive."""
        controller = self.controller(name)
        if controller.state == ACTIVE:
            raise ControllerRefused(f"controller '{name}' is active: deactivate it first")
        try:
            found = interfaces_of(controller.type, settings, self.hardware)
        except ControllerRefused as refusal:
            raise ControllerRefused(f"controller '{name}' cannot be configured: {refusal}")
        controller.joints, controller.command_interfaces, controller.state_interfaces = found
        controller.state = INACTIVE

    def cleanup(self, name):
        """Take an inactive controller back to unconfigured."""
        controller = self.controller(name)
        if controller.state != INACTIVE:
            raise ControllerRefused(f"controller '{name}' is {controller.state}: only an "
                                    'inactive one is cleaned up')
        controller.state = UNCONFIGURED

    def unload(self, name):
        """Unload a controller that is not active: finalized, and gone from the list."""
        controller = self.controller(name)
        if controller.state == ACTIVE:
            raise ControllerRefused(f"controller '{name}' is active: deactivate it before it "
                                    'is unloaded')
        controller.state = FINALIZED
        del self.controllers[name]

    def switch(self, activate, deactivate, strictness):
        """
        Deactivate, then activate controllers, all at once; return the Switch.

        ``strictness``: STRICT (anything wrong and nothing changes), BEST_EFFORT (what is
        wrong is skipped, with its words), or 0 (BEST_EFFORT, as controller_manager's
        default); AUTO and FORCE_AUTO are taken as BEST_EFFORT, as it takes them.
        """
        if strictness not in (0, BEST_EFFORT, STRICT, AUTO, FORCE_AUTO):
            return Switch(False, [f'strictness {strictness} is not BEST_EFFORT (1), STRICT (2), '
                                  'AUTO (3) or FORCE_AUTO (4)'])
        if len(activate) + len(deactivate) > MAX_NAMES:
            return Switch(False, [f'{len(activate) + len(deactivate):,} controllers named, '
                                  f'more than the {MAX_NAMES} a switch may name'])
        both = sorted(set(activate) & set(deactivate))
        if both:
            return Switch(False, [f"controller(s) {', '.join(map(_shown, both))} both to "
                                  'activate and to deactivate'])
        strict = strictness == STRICT
        skipped = []
        stopping = self._take(deactivate, ACTIVE, 'deactivate', skipped)
        starting = self._take(activate, INACTIVE, 'activate', skipped)
        starting = self._free_of_conflicts(starting, stopping, skipped)
        if skipped and (strict or (not starting and not stopping)):
            return Switch(False, skipped)
        for controller in stopping:
            controller.state = INACTIVE
        for controller in starting:
            controller.state = ACTIVE
        return Switch(True, skipped)

    def _take(self, names, state, action, skipped):
        """Return the controllers of ``names`` in ``state``; the words of the others."""
        taken = []
        for name in dict.fromkeys(names):
            controller = self.controllers.get(name)
            if controller is None:
                skipped.append(f"could not {action} controller '{_shown(name)}': no "
                               'controller with this name is loaded')
            elif controller.state != state:
                skipped.append(f"could not {action} controller '{name}': it is "
                               f'{controller.state}')
            else:
                taken.append(controller)
        return taken

    def _free_of_conflicts(self, starting, stopping, skipped):
        """Return those of ``starting`` whose command interfaces no one else will hold."""
        kept, held = [], {}
        for controller in self.controllers.values():
            if controller.state == ACTIVE and controller not in stopping:
                held.update(dict.fromkeys(controller.command_interfaces, controller.name))
        for controller in starting:
            taken = [(i, held[i]) for i in controller.command_interfaces if i in held]
            if taken:
                interface, other = taken[0]
                skipped.append(f"could not activate controller '{controller.name}': "
                               f"{interface} is claimed by '{other}'")
                continue
            held.update(dict.fromkeys(controller.command_interfaces, controller.name))
            kept.append(controller)
        return kept


def node_sections(document, name):
    """
    Return the ``ros__parameters`` of node ``name`` in a params file's ``document`` (dict).

    A section is the node's own name, its fully qualified name, or ``/**`` (any node); a
    namespaced key (``/arm/controller_manager``) counts for the name after its last slash.
    Later sections win, as rcl reads them.
    """
    found = {}
    for key, section in (document or {}).items():
        if not isinstance(section, dict):
            continue
        if str(key) in ('/**', name) or str(key).rsplit('/', 1)[-1] == name:
            found.update(section.get('ros__parameters') or {})
    return found


def controllers_in(document):
    """
    Return [(name, type)] of the controllers a ros2_controllers.yaml ``document`` gives.

    A type is ``<name>: {type: ...}`` under controller_manager's parameters, or ``type`` in
    the controller's own section (Jazzy takes both); in the file's order, the manager's
    first. A controller's own section without a type is no controller.
    """
    listed = {}
    for name, entry in node_sections(document, 'controller_manager').items():
        if isinstance(entry, dict) and isinstance(entry.get('type'), str):
            listed[str(name)] = entry['type']
    for key in (document or {}):
        name = str(key).rsplit('/', 1)[-1]
        own = node_sections(document, name).get('type') if name not in (
            '**', 'controller_manager') else None
        if isinstance(own, str) and name not in listed:
            listed[name] = own
    return list(listed.items())


def params_files(argv):
    """
    Return the paths given as ``--params-file`` among the ROS arguments of ``argv``, in order.

    ROS arguments run from ``--ros-args`` to ``--`` (or the end), as rcl reads them.
    """
    files, in_ros_args = [], False
    for k, token in enumerate(argv):
        if token == '--ros-args':
            in_ros_args = True
        elif token == '--':
            in_ros_args = False
        elif in_ros_args and token == '--params-file' and k + 1 < len(argv):
            files.append(argv[k + 1])
    return files


def forward_command_problem(joints, values):
    """
    Return why ``values`` cannot be a forward controller's command to ``joints``, or None.

    One finite value per joint, as forward_command_controller takes them.
    """
    if len(values) != len(joints):
        return (f'{len(values):,} values for {len(joints)} joints '
                f"({', '.join(joints)})")
    bad = [f'{joint} is {value!r}' for joint, value in zip(joints, values)
           if not math.isfinite(value)]
    return ', '.join(bad) if bad else None


def _shown(name):
    """Return a peer's name as it may go into a log line: at most 64 characters."""
    return name if len(name) <= 64 else f'{name[:64]}...'


__all__ = ['ACTIVE', 'BEST_EFFORT', 'Controller', 'CONTROLLER_TYPES', 'ControllerManager',
           'ControllerRefused', 'FINALIZED', 'FORWARD_COMMAND', 'forward_command_problem',
           'Hardware', 'INACTIVE', 'params_files',
           'interfaces_of', 'JOINT_GROUP_POSITION', 'JOINT_STATE_BROADCASTER',
           'JOINT_TRAJECTORY', 'MAX_NAMES', 'node_sections', 'STRICT', 'Switch',
           'UNCONFIGURED', 'controllers_in']

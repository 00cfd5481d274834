"""
controller_manager beside a dh_sim_node: ros2_control's services over the simulator.

A node named ``controller_manager`` in the robot's namespace, as ros2_control_node is,
serves the controller_manager_msgs services on a helper thread (see ``helper``); every
change is made on the node's thread, through the pure core (dh_robot_sim.controller_manager),
and a request it refuses is answered ``ok: false`` with the reason in the log. The hardware
is one system component, the simulator.
"""

from rcl_interfaces.msg import ParameterDescriptor

from .controller_nodes import ControllerNode
from .helper import Handoff, HelperThread
from .lifecycle import shortened, StartupError
from ..controller_manager import (ACTIVE, CONTROLLER_TYPES, ControllerManager, ControllerRefused,
                                  Hardware, INACTIVE, MAX_NAMES, UNCONFIGURED)
from ..controller_parameters import OWN_PARAMETERS

try:
    from controller_manager_msgs.msg import (ControllerState, HardwareComponentState,
                                             HardwareInterface)
    from controller_manager_msgs.srv import (CleanupController, ConfigureController,
                                             ListControllers, ListControllerTypes,
                                             ListHardwareComponents, ListHardwareInterfaces,
                                             LoadController, ReloadControllerLibraries,
                                             SetHardwareComponentState, SwitchController,
                                             UnloadController)
    from lifecycle_msgs.msg import State
except ImportError:  # a bare PyPI environment: make build was not run (interfaces/README.md)
    ControllerState = None

NODE_NAME = 'controller_manager'
HARDWARE_NAME = 'DhRobotSimSystem'
HARDWARE_PLUGIN = 'dh_robot_sim/Simulator'
CALL_TIMEOUT = 10.0  # s a request waits for the node's thread before it is answered false
MAX_UPDATE_RATE = 1000  # Hz, as sim_rate


def manager_available():
    """Return True if controller_manager_msgs can be imported here."""
    return ControllerState is not None


class ControllerManagerNode:
    """
    The controller_manager of ``node`` (a DhSimNode) over its simulator's joints.

    ``settings_of(name, type)`` returns a controller's parameters (joints, interfaces, ...);
    ``changed()`` is called on the node's thread after any controller changed state.
    """

    def __init__(self, node, settings_of, changed, update_rate):
        self._node = node
        self._settings_of = settings_of
        self._changed = changed
        self.manager = ControllerManager(Hardware(HARDWARE_NAME, tuple(node.robot.joint_names)))
        self._handoff = Handoff(node)
        self._helper = HelperThread(node, 'controller_manager', name=NODE_NAME)
        self.node = self._helper.node
        self._own_nodes = {}  # controller name -> its ControllerNode, while loaded
        # read-only, as ros2_control's; an integer or a real number of Hz from a params file
        self.update_rate = self.node.declare_parameter(
            'update_rate', int(update_rate), ParameterDescriptor(
                description='rate of controller_state and of the controllers (Hz, 1 to 1000)',
                read_only=True, dynamic_typing=True)).value
        if isinstance(self.update_rate, bool) or not isinstance(self.update_rate, (int, float)) \
                or not 1 <= self.update_rate <= MAX_UPDATE_RATE:
            raise StartupError(shortened(f'controller_manager: update_rate must be a number of '
                                         f'Hz from 1 to {MAX_UPDATE_RATE}, got '
                                         f'{self.update_rate!r}'))
        for service_type, name, callback in (
                (ListControllers, 'list_controllers', self._list_controllers),
                (ListControllerTypes, 'list_controller_types', self._list_types),
                (ListHardwareComponents, 'list_hardware_components', self._list_components),
                (ListHardwareInterfaces, 'list_hardware_interfaces', self._list_interfaces),
                (SwitchController, 'switch_controller', self._switch),
                (LoadController, 'load_controller', self._load),
                (ConfigureController, 'configure_controller', self._configure),
                (UnloadController, 'unload_controller', self._unload),
                (CleanupController, 'cleanup_controller', self._cleanup),
                (ReloadControllerLibraries, 'reload_controller_libraries', self._reload),
                (SetHardwareComponentState, 'set_hardware_component_state',
                 self._set_hardware_state)):
            self.node.create_service(service_type, f'~/{name}', callback)

    def start(self):
        """Start serving, once the controllers are loaded."""
        self._helper.start()

    # ------------------------------------------------------------------ node thread
    def spawn(self, name, controller_type, active=True):
        """Load, configure and (unless not ``active``) activate a controller; return why not."""
        manager = self.manager
        try:
            manager.load(name, controller_type)
            self._add_own_node(name, controller_type)
            manager.configure(name, self._settings_of(name, controller_type))
        except ControllerRefused as refusal:
            manager.controllers.pop(name, None)
            self._remove_own_node(name)
            return str(refusal)
        if active:
            switched = manager.switch([name], [], 2)
            if not switched.ok:
                return switched.message
        self._changed()
        return None

    def rebuild(self, joints):
        """
        Take the joints of a robot just installed: each controller configured again.

        One whose parameters no longer fit stays unconfigured; the active ones are activated
        again, as far as their claims allow. Return the words of each that could not be.
        """
        manager = self.manager
        manager.hardware = Hardware(HARDWARE_NAME, tuple(joints))
        was_active = [c.name for c in manager.controllers.values() if c.state == ACTIVE]
        problems = []
        for controller in manager.controllers.values():
            controller.state = UNCONFIGURED
            try:
                settings = self._settings_of(controller.name, controller.type)
                manager.configure(controller.name, settings)
            except ControllerRefused as refusal:
                problems.append(str(refusal))
        switched = manager.switch([n for n in was_active
                                   if manager.controllers[n].state == INACTIVE], [], 1)
        problems += switched.messages
        self._changed()
        return problems

    def _add_own_node(self, name, controller_type):
        """Make a loaded controller's node, with its parameters (not the trajectory one's)."""
        if controller_type in OWN_PARAMETERS and name not in self._own_nodes:
            self._own_nodes[name] = ControllerNode(self._node, self._helper, name,
                                                   controller_type, self._node.log.warn)

    def _remove_own_node(self, name):
        """Destroy an unloaded controller's node, if it has one; return False if it lives on."""
        own = self._own_nodes.pop(name, None)
        return own is None or own.destroy()

    def _on_node(self, work):
        """Run ``work()`` on the node's thread; return its answer, or a refusal if none."""
        answer = self._handoff.call(lambda: (work(),), CALL_TIMEOUT, self._helper.stopping)
        return ControllerRefused('the simulator did not answer') if answer is None else answer[0]

    def _refused(self, service, refusal):
        self._node.log.warn(f'{service} refused', refusal)
        return False

    # ------------------------------------------------------------------ services
    def _list_controllers(self, request, response):
        controllers = self._on_node(lambda: [_snapshot(c) for c in
                                             self.manager.controllers.values()])
        if isinstance(controllers, Exception):
            return response
        for name, kind, state, claimed, commands, states in controllers:
            message = ControllerState(name=name, state=state, type=kind,
                                      claimed_interfaces=list(claimed),
                                      required_command_interfaces=list(commands),
                                      required_state_interfaces=list(states))
            if hasattr(message, 'update_rate'):
                message.update_rate = int(self.update_rate)
            response.controller.append(message)
        return response

    def _list_types(self, request, response):
        response.types = list(CONTROLLER_TYPES)
        response.base_classes = list(CONTROLLER_TYPES.values())
        return response

    def _interfaces(self):
        """Return (command, state) HardwareInterface lists, with what is claimed now."""
        def read():
            hardware = self.manager.hardware
            claimed = {i for c in self.manager.controllers.values() for i in c.claimed}
            return hardware.command_interfaces, hardware.state_interfaces, claimed
        found = self._on_node(read)
        if isinstance(found, Exception):
            return [], []
        commands, states, claimed = found
        return ([HardwareInterface(name=name, data_type='double', is_available=True,
                                   is_claimed=name in claimed) for name in commands],
                [HardwareInterface(name=name, data_type='double', is_available=True,
                                   is_claimed=False) for name in states])

    def _list_interfaces(self, request, response):
        response.command_interfaces, response.state_interfaces = self._interfaces()
        return response

    def _list_components(self, request, response):
        commands, states = self._interfaces()
        component = HardwareComponentState(name=HARDWARE_NAME, type='system',
                                           plugin_name=HARDWARE_PLUGIN,
                                           command_interfaces=commands,
                                           state_interfaces=states)
        component.state = State(id=State.PRIMARY_STATE_ACTIVE, label='active')
        if hasattr(component, 'rw_rate'):
            component.rw_rate = int(self.update_rate)
        response.component = [component]
        return response

    def _switch(self, request, response):
        activate, deactivate = list(request.activate_controllers), list(
            request.deactivate_controllers)
        if len(activate) + len(deactivate) > MAX_NAMES:
            response.ok = self._refused('switch_controller', (
                f'{len(activate) + len(deactivate):,} controllers named, more than the '
                f'{MAX_NAMES} a switch may name'))
            return response

        def switch():
            switched = self.manager.switch(activate, deactivate, request.strictness)
            if switched.ok:
                self._changed()
            return switched
        switched = self._on_node(switch)
        if isinstance(switched, Exception):
            response.ok = self._refused('switch_controller', switched)
            return response
        if switched.messages:
            self._node.log.warn('switch_controller' if switched.ok
                                else 'switch_controller refused', switched.message)
        response.ok = switched.ok
        return response

    def _lifecycle_call(self, service, request, response, change):
        """Answer a request naming one controller, changed by ``change(name)``."""
        name = request.name

        def call():
            try:
                change(name)
            except ControllerRefused as refusal:
                return refusal
            self._changed()
            return None
        refusal = self._on_node(call)
        response.ok = refusal is None or self._refused(service, refusal)
        return response

    def _load(self, request, response):
        loaded = []

        def load(name):
            kind = self._settings_of(name, None).get('type')
            if not kind:
                raise ControllerRefused(f"no type is given for controller '{shortened(name, 64)}'"
                                        f' (controller_manager parameter {name}.type)')
            self.manager.load(name, kind)
            loaded.append(kind)
        self._lifecycle_call('load_controller', request, response, load)
        if loaded:  # its node made here, on the manager's thread, not on the command path
            try:
                self._add_own_node(request.name, loaded[0])
            except ControllerRefused as refusal:
                self._on_node(lambda: request.name in self.manager.controllers
                              and self.manager.unload(request.name))
                response.ok = self._refused('load_controller', refusal)
        return response

    def _configure(self, request, response):
        def configure(name):
            controller = self.manager.controller(name)
            self.manager.configure(name, self._settings_of(name, controller.type))
        return self._lifecycle_call('configure_controller', request, response, configure)

    def _unload(self, request, response):
        self._lifecycle_call('unload_controller', request, response, self.manager.unload)
        if response.ok:
            self._remove_own_node(request.name)
        return response

    def _cleanup(self, request, response):
        return self._lifecycle_call('cleanup_controller', request, response,
                                    self.manager.cleanup)

    def _reload(self, request, response):
        # the libraries are this package's own: nothing to reload, once nothing is loaded
        loaded = self._on_node(lambda: list(self.manager.controllers))
        response.ok = loaded == [] or self._refused('reload_controller_libraries', (
            'controllers are loaded; unload them first' if not isinstance(loaded, Exception)
            else loaded))
        return response

    def _set_hardware_state(self, request, response):
        response.state = State(id=State.PRIMARY_STATE_ACTIVE, label='active')
        if request.name != HARDWARE_NAME:
            response.ok = self._refused('set_hardware_component_state', (
                f"no hardware component named '{shortened(request.name, 64)}'; the one here "
                f'is {HARDWARE_NAME}'))
        elif request.target_state.id != State.PRIMARY_STATE_ACTIVE and \
                request.target_state.label != 'active':
            response.ok = self._refused('set_hardware_component_state', (
                f'{HARDWARE_NAME} is the simulator itself: it stays active'))
        else:
            response.ok = True
        return response

    def destroy(self):
        """Stop the threads and destroy the nodes; return False if a thread lives on."""
        stopped = True
        for name in list(self._own_nodes):  # released while their thread still spins
            stopped = self._remove_own_node(name) and stopped
        return self._helper.stop() and stopped


def _snapshot(controller):
    """Return a controller's fields as plain values, read on the node's thread."""
    return (controller.name, controller.type, controller.state, controller.claimed,
            controller.command_interfaces, controller.state_interfaces)


__all__ = ['ControllerManagerNode', 'HARDWARE_NAME', 'manager_available', 'NODE_NAME']

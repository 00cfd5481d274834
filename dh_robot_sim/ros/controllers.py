"""
A dh_sim_node's controllers, as ros2_control_node with mock hardware would have them.

Without a ros2_controllers.yaml: one joint_trajectory_controller over every joint and a
joint_state_broadcaster, both active, on the topics the node has always had. With one
(``--params-file``, unchanged from a MoveIt config or a ros2_control demo), the controllers
it lists, loaded and activated in its order as spawners would; a later claimant of claimed
interfaces stays inactive, a type this simulator lacks is not loaded, each with one line.

What each controller's state means for the node: an inactive trajectory controller rejects
goals, does not follow its topic, and holds the arm if it was moving; an inactive
broadcaster publishes no joint_states; an inactive forward controller ignores its commands.
"""

import yaml

from .controller_manager_node import ControllerManagerNode, manager_available
from .forward_controller import ForwardCommandController
from .lifecycle import command_line
from ..controller_manager import (ACTIVE, CONTROLLER_TYPES, controllers_in, FORWARD_COMMAND,
                                  JOINT_GROUP_POSITION, JOINT_STATE_BROADCASTER,
                                  JOINT_TRAJECTORY, node_sections, params_files)

BROADCASTER_NAME = 'joint_state_broadcaster'
FORWARD_TYPES = (FORWARD_COMMAND, JOINT_GROUP_POSITION)


class ControllersFile:
    """
    The controllers the params files of the command line give, and their own parameters.

    ``argv``: the command line; by default the one the program started rclpy with.
    ``listed``: [(name, type)] in the files' order (controller_manager's first);
    ``sections``: name -> its ``ros__parameters``, merged over the files.
    """

    def __init__(self, argv=None):
        self.listed, self.sections = [], {}
        for path in params_files(command_line() if argv is None else argv):
            try:
                with open(path, encoding='utf-8') as stream:
                    document = yaml.safe_load(stream)
            except (OSError, UnicodeDecodeError, yaml.YAMLError):
                continue  # rcl read it first, and refused what it could not read
            if not isinstance(document, dict):
                continue
            for name, controller_type in controllers_in(document):
                if name not in dict(self.listed):
                    self.listed.append((name, controller_type))
                self.sections.setdefault(name, {}).update(node_sections(document, name))

    def trajectory_controller(self, default):
        """Return the name of the first trajectory controller listed, or ``default``."""
        return next((name for name, kind in self.listed if kind == JOINT_TRAJECTORY), default)


class Controllers:
    """
    The controller manager of ``node`` (a DhSimNode) and what its controllers switch.

    ``trajectories``: the node's TrajectoryServer; ``state``: its StatePublisher;
    ``controller_name``: the trajectory controller's, '' for none; ``listed``: the
    ControllersFile; ``inactive``: names to load but leave inactive.
    """

    def __init__(self, node, trajectories, state, controller_name, update_rate, listed,
                 inactive=()):
        self._node = node
        self._trajectories = trajectories
        self._state = state
        self._controller_name = controller_name
        self._sections = listed.sections
        self.forward = {}
        self.manager_node = None
        if not manager_available():
            return
        self.manager_node = ControllerManagerNode(node, self._settings_of, self._switched,
                                                  update_rate)
        trajectories.publish_state_at(self.manager_node.update_rate)
        defaults = ([(controller_name, JOINT_TRAJECTORY)] if controller_name else []) + [
            (BROADCASTER_NAME, JOINT_STATE_BROADCASTER)]
        # a controller's type, wherever the files gave it: load_controller looks it up
        self._types = dict(listed.listed or defaults)
        for name, controller_type in listed.listed or defaults:
            self._spawn(name, controller_type, name not in inactive)

    def _spawn(self, name, controller_type, active):
        """Load, configure and activate one controller, or say in one line why not."""
        log = self._node.log
        if controller_type not in CONTROLLER_TYPES:
            log.warn(f'controller {name} not loaded', f'its type {controller_type} is not one '
                     'this simulator has; the others run')
            return
        if controller_type == JOINT_TRAJECTORY and name != self._controller_name:
            log.warn(f'controller {name} not loaded', 'one trajectory controller is '
                     f'simulated, {self._controller_name or "none"}')
            return
        if controller_type in FORWARD_TYPES:
            joints = list(self._sections.get(name, {}).get('joints') or ())
            self.forward[name] = ForwardCommandController(self._node, name, joints)
        problem = self.manager_node.spawn(name, controller_type, active)
        if problem:
            log.warn(f'controller {name} not active', problem)

    def start(self):
        """Start serving the controller manager's services."""
        if self.manager_node is not None:
            self.manager_node.start()

    def install(self, robot):
        """Configure every controller again for ``robot``, just installed (~/set)."""
        parameters = self._trajectories.parameters
        problem = parameters.install(robot.joint_names) if parameters is not None else None
        if problem:
            self._node.log.warn('controller not restarted', f'{self._controller_name}: '
                                f'joints: {problem}')
        if self.manager_node is None:
            return
        for problem in self.manager_node.rebuild(robot.joint_names):
            self._node.log.warn('controller not restarted', problem)

    def _settings_of(self, name, controller_type):
        """
        Return the parameters of controller ``name``: its own, or the defaults.

        ``controller_type``: None for a controller not loaded yet: the type the files give it
        (under controller_manager, or in its own section), if any.
        """
        controller_type = controller_type or self._types.get(name)
        joints = list(self._node.robot.joint_names)
        parameters = self._trajectories.parameters
        if controller_type == JOINT_TRAJECTORY:
            if name == self._controller_name and parameters is not None:
                joints = list(parameters.value('joints'))
            return {'type': JOINT_TRAJECTORY, 'joints': joints,
                    'command_interfaces': ['position'],
                    'state_interfaces': ['position', 'velocity']}
        own = dict(self._sections.get(name, {}))
        if controller_type == JOINT_STATE_BROADCASTER:
            return {'type': JOINT_STATE_BROADCASTER, **own}
        if controller_type == JOINT_GROUP_POSITION:
            own.setdefault('interface_name', 'position')
        return {'type': controller_type, **own}

    def _switched(self):
        """Carry the controllers' states into the node (node's thread)."""
        controllers = self.manager_node.manager.controllers

        def active(name):
            return name in controllers and controllers[name].state == ACTIVE
        # without a trajectory controller (no control_msgs) its topic is the node's own
        trajectory_active = active(self._controller_name) or not self._controller_name
        if self._trajectories.controller_active and not trajectory_active:
            simulator = self._node.simulator
            ended = simulator.end_goal('the trajectory controller was deactivated; the robot '
                                       'holds')
            if ended.ended:
                simulator.hold()
            self._node.apply(ended)
        self._trajectories.controller_active = trajectory_active
        for name, forward in self.forward.items():
            forward.active = active(name)
        self._state.broadcasting = any(
            c.type == JOINT_STATE_BROADCASTER and c.state == ACTIVE
            for c in controllers.values())

    def destroy(self):
        """Stop the controller manager's thread; return False if it lives on."""
        for forward in self.forward.values():
            forward.destroy()
        return self.manager_node is None or self.manager_node.destroy()


__all__ = ['BROADCASTER_NAME', 'Controllers', 'ControllersFile']

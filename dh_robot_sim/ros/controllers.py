"""
A dh_sim_node's controllers, as ros2_control_node with mock hardware would have them.

Without a ros2_controllers.yaml: one joint_trajectory_controller over every joint and a
joint_state_broadcaster, both active, on the topics the node has always had. What each
controller's state means for the node: an inactive trajectory controller rejects goals,
does not follow its topic, and holds the arm if it was moving; an inactive broadcaster
publishes no joint_states.
"""

from .controller_manager_node import ControllerManagerNode, manager_available
from ..controller_manager import ACTIVE, JOINT_STATE_BROADCASTER, JOINT_TRAJECTORY

BROADCASTER_NAME = 'joint_state_broadcaster'


class Controllers:
    """
    The controller manager of ``node`` (a DhSimNode) and what its controllers switch.

    ``trajectories``: the node's TrajectoryServer; ``state``: its StatePublisher;
    ``controller_name``: the trajectory controller's (controller_name), '' for none.
    """

    def __init__(self, node, trajectories, state, controller_name, update_rate):
        self._node = node
        self._trajectories = trajectories
        self._state = state
        self._controller_name = controller_name
        self.manager_node = None
        if not manager_available():
            return
        self.manager_node = ControllerManagerNode(node, self._settings_of, self._switched,
                                                  update_rate)
        defaults = ([(controller_name, JOINT_TRAJECTORY)] if controller_name else []) + [
            (BROADCASTER_NAME, JOINT_STATE_BROADCASTER)]
        for name, controller_type in defaults:
            problem = self.manager_node.spawn(name, controller_type)
            if problem:
                node.log.warn('controller not started', problem)

    def start(self):
        """Start serving the controller manager's services."""
        if self.manager_node is not None:
            self.manager_node.start()

    def install(self, robot):
        """Configure every controller again for ``robot``, just installed (~/set)."""
        if self.manager_node is None:
            return
        for problem in self.manager_node.rebuild(robot.joint_names):
            self._node.log.warn('controller not restarted', problem)

    def _settings_of(self, name, controller_type):
        """Return the parameters of controller ``name``: the defaults over every joint."""
        joints = list(self._node.robot.joint_names)
        if controller_type == JOINT_TRAJECTORY:
            return {'type': JOINT_TRAJECTORY, 'joints': joints,
                    'command_interfaces': ['position'],
                    'state_interfaces': ['position', 'velocity']}
        if controller_type == JOINT_STATE_BROADCASTER or name == BROADCASTER_NAME:
            return {'type': JOINT_STATE_BROADCASTER}
        return {}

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
        self._state.broadcasting = any(
            c.type == JOINT_STATE_BROADCASTER and c.state == ACTIVE
            for c in controllers.values())

    def destroy(self):
        """Stop the controller manager's thread; return False if it lives on."""
        return self.manager_node is None or self.manager_node.destroy()


__all__ = ['BROADCASTER_NAME', 'Controllers']

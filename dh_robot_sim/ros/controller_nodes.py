"""
The nodes of the forward controllers and joint_state_broadcaster, as ros2_control has them.

Each loaded controller is a node of its own name in the robot's namespace, with its
parameters declared read-only as the real controller declares them: ``ros2 param list
/forward_position_controller`` shows them, and a params file gives them under the
controller's name. joint_trajectory_controller has its own (trajectory_action.py).
"""

from rclpy.exceptions import InvalidNamespaceException, InvalidNodeNameException
from rclpy.node import Node

from .compat import declare_read_only
from .lifecycle import shortened
from .parameter_server import ParameterServer
from ..controller_manager import ControllerRefused
from ..controller_parameters import own_parameter_problem, OWN_PARAMETERS


class ControllerNode:
    """
    The node ``/<name>`` of a loaded controller of ``controller_type``, beside ``parent``.

    ``spinner``: the HelperThread that spins it; its parameter services are a
    ParameterServer's. ``warn(kind, detail)``: a value the simulator does not follow is
    named once. Raises ControllerRefused for a name that is no node name.
    """

    def __init__(self, parent, spinner, name, controller_type, warn):
        try:
            self.node = Node(name, namespace=parent.get_namespace(), context=parent.context,
                             use_global_arguments=True, start_parameter_services=False,
                             cli_args=['--ros-args', '-r', f'__node:={name}'])
        except (InvalidNodeNameException, InvalidNamespaceException, ValueError) as error:
            raise ControllerRefused(f"'{shortened(name, 64)}' cannot be a controller's node "
                                    f'name ({type(error).__name__})')
        for parameter in OWN_PARAMETERS[controller_type]:
            # any type, so that a params file's slip is named rather than fatal
            value = declare_read_only(self.node, parameter.name, parameter.default,
                                      parameter.description)
            problem = own_parameter_problem(controller_type, parameter.name, value)
            if problem:
                warn(f'{name}: {parameter.name} not followed', problem)
        self._spinner = spinner
        spinner.adopt(self.node)
        self._parameters = ParameterServer(self.node, lambda text: warn(
            'parameter request refused', text))

    def destroy(self):
        """Stop its parameter services and destroy the node; return False if they live on."""
        stopped = self._parameters.destroy()
        self._spinner.release(self.node)
        self.node.destroy_node()
        return stopped


__all__ = ['ControllerNode']

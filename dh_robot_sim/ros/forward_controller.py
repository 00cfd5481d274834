"""
forward_command_controller and JointGroupPositionController: ``<name>/commands``, while active.

A std_msgs/Float64MultiArray of one position per joint of the controller, in its order,
taken as a joint command of those joints (limits, speed limits and the protective stop
apply, and a running goal is taken over). A wrong length, NaN or inf is refused with a
throttled warning, as the real controller refuses it; an inactive one ignores its topic.
"""

from std_msgs.msg import Float64MultiArray

from .compat import quiet_subscription
from .conversions import unpacked
from .qos import DEFAULT_DEPTH
from ..controller_manager import forward_command_problem


COMMAND_BYTES = 4096  # of a Float64MultiArray besides its values: its layout's labels


class ForwardCommandController:
    """The topic ``<name>/commands`` of ``node`` (a DhSimNode) over ``joints``."""

    def __init__(self, node, name, joints):
        self._node = node
        self.name = name
        self.joints = list(joints)
        self.active = False
        # raw: a message far larger than one value per joint is refused before it is unpacked
        self._subscription = node.create_subscription(
            Float64MultiArray, f'{name}/commands', self._on_commands, DEFAULT_DEPTH, raw=True,
            **quiet_subscription())

    def _on_commands(self, serialized):
        if not self.active:
            self._node.log.info(f'{self.name}/commands ignored', 'the controller is not active')
            return
        largest = COMMAND_BYTES + 8 * (len(self.joints) + 1)
        if len(serialized) > largest:
            self._node.log.warn(f'{self.name}/commands refused', f'{len(serialized):,} bytes, '
                                f'more than {len(self.joints)} values take')
            return
        message = unpacked(serialized, Float64MultiArray)
        if message is None:
            self._node.log.warn(f'{self.name}/commands refused',
                                'not a std_msgs/Float64MultiArray in CDR')
            return
        values = message.data
        problem = forward_command_problem(self.joints, values)
        if problem:
            self._node.log.warn(f'{self.name}/commands refused', problem)
            return
        self._node.command(self.joints, list(values), f'{self.name}/commands')

    def destroy(self):
        """Stop taking commands."""
        self._node.destroy_subscription(self._subscription)


__all__ = ['ForwardCommandController']

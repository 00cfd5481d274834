"""
joint_trajectory_controller's parameters on the controller's own node, as ros2_control has them.

``ros2 param list /joint_trajectory_controller`` shows them; a params file sets them under
the controller's name. The read-only ones are taken at start-up; the tolerances and the
two ``allow_*`` switches may change at run time and count for the next goal. Over every
joint of the robot unless ``joints`` is given; then a ~/set keeps the given joints.
"""

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.parameter import Parameter

from .compat import compat_parameter_overrides
from .lifecycle import shortened, StartupError
from ..controller_parameters import (CONTROLLER_WIDE, ControllerParameter, goal_settings,
                                     joint_constraints, parameter_problem)

# a ros2_controllers.yaml written for real hardware (effort interfaces, say) still runs:
# only a value that leaves no goal to judge stops the start-up; the others are warned of
STOPS_START_UP = frozenset(['joints', 'action_monitor_rate'])
JOINTS = ControllerParameter('joints', [], True, 'the joints the controller moves, in its '
                             'order (read-only)')


class TrajectoryControllerParameters:
    """The parameters of ``controller_node`` (a JointTrajectoryController) over a robot."""

    def __init__(self, controller_node, robot_joints):
        self._node = controller_node
        self._robot_joints = list(robot_joints)
        self._installing = False
        self.joints_given = 'joints' in compat_parameter_overrides(controller_node)
        # joints is not declared read-only, so that a ~/set can give it the new robot's
        joints = self._declare(JOINTS._replace(default=self._robot_joints, read_only=False))
        for parameter in CONTROLLER_WIDE + joint_constraints(joints):
            self._declare(parameter)
        self._node.add_on_set_parameters_callback(self._check)
        self.ignored = []  # words of the start-up values the simulator cannot follow
        for name, parameter in self._node.get_parameters_by_prefix('').items():
            problem = parameter_problem(name, parameter.value, self._robot_joints)
            if problem and (name in STOPS_START_UP or name.startswith('constraints.')):
                raise StartupError(shortened(f'{self._node.get_name()}: {name}: {problem}'))
            if problem:
                self.ignored.append(f'{name}: {problem}')

    def _declare(self, parameter):
        """Declare ``parameter`` (a ControllerParameter); return its value."""
        # a double may be written 20 in a params file, as ros2_controllers.yaml files do
        return self._node.declare_parameter(parameter.name, parameter.default,
                                            ParameterDescriptor(
                                                description=parameter.description,
                                                read_only=parameter.read_only,
                                                dynamic_typing=isinstance(parameter.default,
                                                                          float))).value

    def _check(self, parameters):
        for parameter in parameters:
            if parameter.name == 'joints' and not self._installing:
                return SetParametersResult(successful=False, reason='joints is read-only')
            problem = parameter_problem(parameter.name, parameter.value, self._robot_joints)
            if problem:
                return SetParametersResult(successful=False,
                                           reason=f'{parameter.name}: {problem}')
        return SetParametersResult(successful=True)

    def value(self, name):
        """Return the parameter ``name``'s value."""
        return self._node.get_parameter(name).value

    def goal_settings(self):
        """Return the GoalSettings of the parameters as they are now."""
        return goal_settings(self.value)

    def install(self, robot_joints):
        """
        Take the joints of a robot just installed (~/set); return why the controller cannot.

        Unless ``joints`` was given, the controller now moves every joint of the new robot,
        with each joint's constraints at their defaults.
        """
        self._robot_joints = list(robot_joints)
        if self.joints_given:
            return parameter_problem('joints', self.value('joints'), self._robot_joints)
        for parameter in joint_constraints(self.value('joints')):
            self._node.undeclare_parameter(parameter.name)
        self._installing = True
        try:
            self._node.set_parameters([Parameter('joints', value=self._robot_joints)])
        finally:
            self._installing = False
        for parameter in joint_constraints(self._robot_joints):
            self._declare(parameter)
        return None


__all__ = ['TrajectoryControllerParameters']

"""
dh_sim_node's parameters: declared, checked at start-up and on every set, presets loaded.

The rules are the pure core's (dh_robot_sim.parameters); this is how a node holds them.
"""

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.parameter import Parameter

from .compat import compat_parameter_overrides
from .lifecycle import shortened, StartupError
from ..motion import velocity_limits
from ..parameters import (as_floats, NUMBER_LISTS, parameter_problem, PARAMETERS,
                          robot_from_parameters, ROBOT_PARAMETERS, to_radians)
from ..presets import preset_parameters
from ..urdf import root_link_problem


class NodeParameters:
    """
    The parameters of ``node``: ``value(name)``, the table, and a callback for every set.

    ``later`` (a helper.Later) runs work once a set has returned; ``limits_changed(limits)``
    takes new speed limits, ``collisions_changed()`` is called when collision_check or
    collision_floor was set, ``description_changed()`` when the URDF must go out again.
    """

    def __init__(self, node, later, limits_changed, collisions_changed, description_changed):
        self._node = node
        self._later = later
        self.dof = None  # of the running robot, for max_joint_velocity
        self._limits_changed = limits_changed
        self._collisions_changed = collisions_changed
        self._description_changed = description_changed
        self._pending_preset = None
        # rclpy's own (use_sim_time, start_type_description_service): start-up only.
        self.rclpy_parameters = {name: parameter.value
                                 for name, parameter in node._parameters.items()}

    def value(self, name):
        """Return the value of parameter ``name``."""
        return self._node.get_parameter(name).value

    def start_up(self):
        """
        Return (the start-up Robot, its speed limits), all parameters declared and checked.

        StartupError, in one line, when they give no robot.
        """
        try:
            robot = self.declare()
            return robot, velocity_limits(self.value('max_joint_velocity'), robot.dof)
        except ValueError as error:
            raise StartupError(shortened(str(error)))
        except Exception as error:  # noqa: B902 - rclpy's parameter exceptions vary by distro
            if not self._node.context.ok():  # a signal ended the context: not a bad table
                raise
            raise StartupError(shortened(f'{type(error).__name__}: {error}'.splitlines()[0]))

    def declare(self):
        """Declare and check every parameter; return the Robot they (or ``preset``) give."""
        node = self._node
        for spec in PARAMETERS:
            node.declare_parameter(spec.name, spec.default, ParameterDescriptor(
                name=spec.name, description=spec.description, read_only=spec.read_only,
                dynamic_typing=spec.dynamic_typing))
        for spec in PARAMETERS:
            problem = spec.problem(self.value(spec.name))
            if problem:
                raise ValueError(problem)
        if len(self.value('joint_types')) == 0:
            # What the command line or a params file gives beside the preset wins over it.
            given = set(ROBOT_PARAMETERS) & set(compat_parameter_overrides(node))
            self._fill_table(to_radians(preset_parameters(self.value('preset'))), keep=given)
        else:  # integer lists as float lists, so that param get shows doubles
            node.set_parameters([Parameter(name, value=as_floats(self.value(name)))
                                 for name in NUMBER_LISTS
                                 if any(isinstance(v, int) for v in self.value(name))])
        robot, _ = self.robot()
        self.dof = robot.dof
        node.add_on_set_parameters_callback(self._on_parameters)
        return robot

    def robot(self):
        """
        Return (the Robot the table gives, its parameters); ValueError says why it is none.

        A preset set last is loaded into the table first.
        """
        self.apply_pending_preset()
        parameters = self.robot_parameters()
        robot = robot_from_parameters(parameters)
        problem = root_link_problem(robot, self.value('frame_id'))
        if problem:
            raise ValueError(problem)
        return robot, parameters

    def robot_parameters(self):
        """Return {name: value} of the parameters a robot is built from."""
        return {name: self.value(name) for name in ROBOT_PARAMETERS}

    def _fill_table(self, values, keep=()):
        """Set the robot parameters but ``keep`` to ``values`` (a preset, from to_radians)."""
        values = dict(values)
        if not any(values['joint_offset']):  # empty = zeros, whatever the joint count
            values['joint_offset'] = []
        self._node.set_parameters([Parameter(name, value=values[name])
                                   for name in ROBOT_PARAMETERS if name not in keep])

    def _on_parameters(self, parameters):
        """Refuse what the table refuses; a new preset is loaded into the table after."""
        preset, limits = None, None
        # Of a request naming preset many times only the last counts, so only it is loaded.
        presets = [p for p in parameters if p.name == 'preset']
        try:
            for parameter in parameters:
                problem = (parameter_problem(parameter.name, parameter.value)
                           or self._rclpy_parameter_problem(parameter))
                if problem:
                    raise ValueError(problem)
                if parameter.name == 'max_joint_velocity':
                    limits = velocity_limits(parameter.value, self.dof)
            if presets:
                preset = to_radians(preset_parameters(presets[-1].value))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=shortened(str(error)))
        if preset is not None:
            # The table is filled once this callback has returned.
            self._pending_preset = preset
            self._later.run('preset', self.apply_pending_preset)
        if limits is not None:
            self._limits_changed(limits)
            self._later.run('description', self._description_changed)
        if any(p.name in ('collision_check', 'collision_floor') for p in parameters):
            # the values are the node's once this callback has returned
            self._later.run('collisions', self._collisions_changed)
        return SetParametersResult(successful=True)

    def _rclpy_parameter_problem(self, parameter):
        """Return why one of rclpy's own parameters cannot change now, or None."""
        if parameter.name not in self.rclpy_parameters:
            return None
        held = self.rclpy_parameters[parameter.name]
        if parameter.value == held and type(parameter.value) is type(held):
            return None
        return (f'{parameter.name} is taken at start-up only (--ros-args -p '
                f'{parameter.name}:=...); it stays {str(held).lower()}')

    def apply_pending_preset(self):
        """Fill the table from the preset set last, if one is waiting."""
        values, self._pending_preset = self._pending_preset, None
        if values is not None:
            self._fill_table(values)


__all__ = ['NodeParameters']

"""
dh_sim_node's std_srvs/Trigger services, the seed's buttons: ~/home, ~/random, ~/set, ~/save.

Each is a call of the simulator (dh_robot_sim.simulator), answered with what its Outcome
did: where the robot is, is heading, or stopped, and why.
"""

import numpy as np
from std_srvs.srv import Trigger

from .conversions import answer_trigger
from .lifecycle import shortened
from ..collision_guard import describe_contact
from ..motion import velocity_limits
from ..presets import save_header, save_target, Saves


class TriggerServices:
    """
    The Trigger services of ``node`` (a DhSimNode): private, ``~/<name>``.

    ``node`` provides simulator, apply(outcome), log, settings, value(name),
    bodies_of(robot), install(robot, parameters, outcome) and installed_parameters.
    """

    def __init__(self, node):
        self._node = node
        self._rng = np.random.default_rng()
        self._saves = Saves()
        # Not node._services: rclpy's Node keeps its own list under that name, and the
        # parameter services would drop out of the wait set.
        self.services = [
            node.create_service(Trigger, f'~/{name}', callback) for name, callback in (
                ('home', self._on_home), ('random', self._on_random), ('set', self._on_set),
                ('save', self._on_save))]

    def _on_home(self, request, response):
        """~/home: move to the home configuration."""
        return self._answer_move(response, 'home', self._node.simulator.home())

    def _on_random(self, request, response):
        """~/random: move to a configuration drawn uniformly inside the limits, collision-free."""
        return self._answer_move(response, 'random', self._node.simulator.random(self._rng))

    def _answer_move(self, response, service, outcome):
        """
        Answer ~/``service`` with what its Outcome did.

        Success with q once there; with "heading for" the target while it moves at the
        speed limits; failure, with where the robot stopped and the pair ahead, after a
        protective stop, or with the refusal.
        """
        self._node.apply(outcome)
        if outcome.refusal is not None:
            return answer_trigger(response, False, f'{service}: {outcome.refusal}; the robot '
                                  'stays')
        target = self.describe(outcome.target)
        if outcome.stopped is not None:
            return answer_trigger(response, False, shortened(
                f'{service}: stopped short at {self.describe(self._node.q)} by a protective '
                f'stop, {describe_contact(outcome.stopped)} ahead; the target was {target}'))
        if outcome.moving:
            return answer_trigger(response, True, shortened(
                f'{service}: heading for {target} at the joint speed limits'))
        return answer_trigger(response, True, f'{service}: {target}')

    def _on_set(self, request, response):
        """~/set, the seed's Set button: build the robot from the parameters and go home."""
        node = self._node
        try:
            robot, parameters = node.settings.robot()
            limits = velocity_limits(node.value('max_joint_velocity'), robot.dof)
            bodies = node.bodies_of(robot)
            problem = node.simulator.install_refusal(bodies)
            if problem:
                raise ValueError(problem)
        except ValueError as error:
            kind = 'set refused, the running robot is unchanged'
            node.log.warn(kind, error)
            return answer_trigger(response, False, shortened(f'{kind}: {error}'))
        node.simulator.set_limits(limits)
        node.install(robot, parameters, node.simulator.install(robot, bodies))
        detail = f'{robot!r}, home {self.describe(node.q)}'
        node.log.info('set', detail)
        return answer_trigger(response, True, f'set: {detail}')

    def _on_save(self, request, response):
        """~/save: write the running robot as a params file; answer with its path."""
        node = self._node
        save_path = node.value('save_path')
        name, path = save_target(node.value('robot_name'), node.value('preset'), save_path)
        try:
            written = self._saves.save(node.installed_parameters, path,
                                       save_header(name, node.robot),
                                       create_folder=not save_path)
        except (ValueError, OSError) as error:
            kind = 'save refused' if isinstance(error, ValueError) else 'save failed'
            node.log.warn(kind, error)
            return answer_trigger(response, False, shortened(f'{kind}: {error}'))
        node.log.info('saved', f'{node.robot!r} to {written}')
        return answer_trigger(response, True, written)

    def describe(self, q):
        """Return ``name=value`` pairs of a configuration (rad / m), 6 significant digits."""
        names = self._node.robot.joint_names
        return ', '.join(f'{name}={value:.6g}' for name, value in zip(names, q))


__all__ = ['TriggerServices']

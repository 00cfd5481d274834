"""
rclpy's six parameter services of a node, served on a helper thread and bounded.

rclpy serves them on the node's own executor, so one ``get_parameters`` of 100,000 names
held the command path for a second. Here a helper node (see ``helper``) takes every
request under the node's own service names (<node>/get_parameters, ...), refuses one
naming more than MAX_REQUEST_NAMES at once, answers the reads itself, and hands the sets
to the node's thread, where the node's parameter callback runs as it always has. The
answers are rclpy's, field for field, including an empty list when a name is undeclared.
"""

from rcl_interfaces.msg import ListParametersResult, SetParametersResult
from rcl_interfaces.srv import (DescribeParameters, GetParameters, GetParameterTypes,
                                ListParameters, SetParameters, SetParametersAtomically)
from rclpy.exceptions import ParameterNotDeclaredException, ParameterUninitializedException
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_parameters

from .helper import Handoff, HelperThread

MAX_REQUEST_NAMES = 100  # names, prefixes or parameters in one request: the node has ~40
SET_TIMEOUT = 10.0  # s a set waits for the node's thread before it is answered as failed


class ParameterServer:
    """
    Serve ``node``'s parameter services from a thread of its own; ``refused(text)`` logs.

    ``start``: at once; else once start() is called.
    """

    def __init__(self, node, refused, start=True):
        self._node = node
        self._refused = refused
        self._handoff = Handoff(node)
        self._helper = HelperThread(node, 'parameters')
        prefix = node.get_fully_qualified_name()
        for service_type, name, callback in (
                (DescribeParameters, 'describe_parameters', self._describe),
                (GetParameters, 'get_parameters', self._get),
                (GetParameterTypes, 'get_parameter_types', self._get_types),
                (ListParameters, 'list_parameters', self._list),
                (SetParameters, 'set_parameters', self._set),
                (SetParametersAtomically, 'set_parameters_atomically', self._set_atomically)):
            self._helper.node.create_service(service_type, f'{prefix}/{name}', callback,
                                             qos_profile=qos_profile_parameters)
        if start:
            self._helper.start()

    def start(self):
        """Start serving."""
        self._helper.start()

    def _too_many(self, service, count):
        """Return whether a request of ``count`` entries is refused, saying so if it is."""
        if count <= MAX_REQUEST_NAMES:
            return False
        self._refused(f'{service} refused: {count:,} entries, more than the '
                      f'{MAX_REQUEST_NAMES:,} a request may have')
        return True

    def _each(self, service, names, read):
        """
        Return ``[read(name) for name in names]``, or [] for a request that is refused.

        [] too when a name is undeclared (or uninitialised), as rclpy answers.
        """
        if self._too_many(service, len(names)):
            return []
        try:
            return [read(name) for name in names]
        except (ParameterNotDeclaredException, ParameterUninitializedException):
            return []
        except (KeyError, RuntimeError):  # declared or undeclared on another thread meanwhile
            return []

    def _describe(self, request, response):
        response.descriptors = self._each('describe_parameters', request.names,
                                          self._node.describe_parameter)
        return response

    def _get(self, request, response):
        response.values = self._each('get_parameters', request.names, lambda name: (
            self._node.get_parameter(name).get_parameter_value()))
        return response

    def _get_types(self, request, response):
        response.types = self._each('get_parameter_types', request.names,
                                    self._node.get_parameter_type)
        return response

    def _list(self, request, response):
        if self._too_many('list_parameters', len(request.prefixes)):
            return response
        try:
            response.result = self._node.list_parameters(list(request.prefixes), request.depth)
        except (TypeError, ValueError, KeyError, RuntimeError):
            response.result = ListParametersResult()
        return response

    def _set(self, request, response):
        """Set each parameter on its own, in order, as rclpy does; one result each."""
        if self._too_many('set_parameters', len(request.parameters)):
            response.results = [_failed(f'more than {MAX_REQUEST_NAMES:,} parameters')]
            return response
        # One hand-off each, so that commands are taken between them.
        response.results = [self._on_node_thread(lambda p=p: self._set_on_node(p))
                            or _failed('the node did not answer')
                            for p in map(Parameter.from_parameter_msg, request.parameters)]
        return response

    def _set_atomically(self, request, response):
        if self._too_many('set_parameters_atomically', len(request.parameters)):
            response.result = _failed(f'more than {MAX_REQUEST_NAMES:,} parameters')
            return response
        parameters = [Parameter.from_parameter_msg(p) for p in request.parameters]
        response.result = (self._on_node_thread(lambda: self._set_on_node(*parameters))
                           or _failed('the node did not answer'))
        return response

    def _set_on_node(self, *parameters):
        try:
            return self._node.set_parameters_atomically(list(parameters))
        except ParameterNotDeclaredException as error:
            return _failed(str(error))

    def _on_node_thread(self, work):
        return self._handoff.call(work, SET_TIMEOUT, self._helper.stopping)

    def destroy(self):
        """Stop the thread and destroy the helper node; return False if the thread lives on."""
        return self._helper.stop()


def _failed(reason):
    return SetParametersResult(successful=False, reason=reason)


__all__ = ['MAX_REQUEST_NAMES', 'ParameterServer']

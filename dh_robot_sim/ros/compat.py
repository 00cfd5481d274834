"""
What differs between rclpy releases, or reaches into rclpy's internals: kept in one place.

- The QoS-event callback classes moved from ``rclpy.qos_event`` (Humble) to
  ``rclpy.event_handler`` (Iron and later).
- ``take_queued`` takes a waiting message straight from a subscription's handle, without
  the executor; rclpy has no public call for that.
- ``guard_clock`` wraps the /clock subscription of a node's TimeSource, which rclpy keeps
  private, so that a /clock rclpy cannot take (a negative time) never ends the node.
- ``declare_read_only`` gives an empty list parameter the string-array type through
  rclpy's own table of parameters, which has no public call for it.
"""

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.parameter import Parameter

try:
    from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
except ImportError:  # Humble: the same classes, in rclpy.qos_event
    from rclpy.qos_event import PublisherEventCallbacks, SubscriptionEventCallbacks


def quiet_publisher():
    """
    Return create_publisher keyword arguments without rclpy's default QoS-event handlers.

    Each handler sits in the executor's wait set and costs every wake-up, and the peer
    logs an incompatible QoS anyway.
    """
    return {'event_callbacks': PublisherEventCallbacks(use_default_callbacks=False)}


def quiet_subscription():
    """Return create_subscription keyword arguments without the default QoS-event handlers."""
    return {'event_callbacks': SubscriptionEventCallbacks(use_default_callbacks=False)}


def take_queued(subscription):
    """Return the next message queued on ``subscription`` without the executor, or None."""
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    return None if taken is None else taken[0]


def guard_clock(node, refuse):
    """
    Make ``node``'s /clock refuse a negative time, or one before the last, with ``refuse(text)``.

    rclpy's own callback raises ValueError for a negative time, in the executor: the node
    would end. Call once the node is built with use_sim_time true; a node without a /clock
    subscription (wall time) is left as it is.
    """
    subscription = getattr(getattr(node, '_time_source', None), '_clock_sub', None)
    if subscription is None:
        return
    take = subscription.callback
    latest = [None]  # ns of the last /clock taken

    def guarded(message):
        sec, nanosec = message.clock.sec, message.clock.nanosec
        if sec < 0 or not 0 <= nanosec < 1_000_000_000:
            refuse(f'{sec} s {nanosec} ns is not a time (negative, or nanoseconds past a second)')
            return
        now = sec * 1_000_000_000 + nanosec
        if latest[0] is not None and now < latest[0]:
            refuse(f'{sec}.{nanosec:09d} s is {(latest[0] - now) * 1e-9:.9g} s before the last '
                   '/clock; sim time never goes back')
            return
        latest[0] = now
        take(message)
    subscription.callback = guarded


def compat_parameter_overrides(node):
    """
    Return the names of the parameters given to ``node`` at start-up.

    They come from the command line, a params file or ``parameter_overrides``; rclpy keeps
    them in Node._parameter_overrides (Humble to Kilted) and has no public call for them.
    """
    return tuple(getattr(node, '_parameter_overrides', {}))


def declare_read_only(node, name, default, description):
    """
    Declare ``name`` on ``node``, read-only and of any type; return its value at start-up.

    An empty list is declared a string array, as the real controllers' are: rclpy would
    take it for a byte array, so it is declared with a placeholder that rclpy's own table
    of parameters (Node._parameters, Humble to Kilted) then holds as the empty list.
    """
    descriptor = ParameterDescriptor(description=description, read_only=True,
                                     dynamic_typing=True)
    empty = isinstance(default, list) and not default
    value = node.declare_parameter(name, [''] if empty else default, descriptor).value
    if empty and name not in compat_parameter_overrides(node):
        node._parameters[name] = Parameter(name, Parameter.Type.STRING_ARRAY, [])
        return []
    return value


__all__ = ['compat_parameter_overrides', 'declare_read_only', 'guard_clock',
           'PublisherEventCallbacks', 'quiet_publisher', 'quiet_subscription',
           'SubscriptionEventCallbacks', 'take_queued']

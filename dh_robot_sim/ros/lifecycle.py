"""
How a dh_robot_sim program starts, logs and ends: bounded lines, and no traceback at Ctrl-C.

rcl refuses bad command-line arguments with an error of its own, and a signal that ends
the context while the executor builds its wait set raises one too; both are an ending,
not a crash.
"""

import gc
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.logging import get_logger

LOG_LENGTH = 300  # characters of a logged line: a peer's long list or string is cut
ENDING = threading.Event()  # set once a signal, or the end of the context, ends the program


class StartupError(Exception):
    """The program cannot start with these parameters; the message says why, in one line."""


def shortened(text, limit=LOG_LENGTH):
    """Return ``text`` cut to ``limit`` characters, saying how much was left out."""
    return text if len(text) <= limit else f'{text[:limit]}... ({len(text) - limit:,} more)'


def init_or_report(program, args):
    """Start rclpy with ``args``; return False, after one error line, if rcl refuses them."""
    try:
        rclpy.init(args=args)
    except Exception as error:  # noqa: B902 - rcl's parse errors come as its own RCLError
        detail = str(error).splitlines()[0] if str(error) else type(error).__name__
        print(f'[ERROR] [{program}]: bad command-line arguments: {shortened(detail)}',
              file=sys.stderr)
        return False
    return True


def spin_until_shutdown(node):
    """Spin ``node`` until Ctrl-C, SIGTERM or another end of the context; return quietly."""
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        ENDING.set()
    except Exception:  # noqa: B902 - rcl's own error, when a signal ends the context mid-wait
        if rclpy.ok():
            raise
        ENDING.set()


def run_node(program, make_node, started=None, stopped=None):
    """
    Spin the node ``make_node()`` builds until Ctrl-C or SIGTERM; return the exit code.

    ``started(node)`` runs once it is built. A StartupError from either is one error line
    and code 1; Ctrl-C or SIGTERM while it is built ends it quietly. Then the node is
    destroyed, ``stopped()`` runs, and rclpy is shut down.
    """
    sys.unraisablehook = _quiet_once_ended
    node = None
    try:
        node = make_node()
        if started is not None:
            started(node)
        # What start-up made lives as long as the program: the collector's full passes,
        # which a burst of message objects sets off, need not look at it again.
        gc.freeze()
        spin_until_shutdown(node)
    except StartupError as error:
        get_logger(program).error(str(error))
        return 1
    except KeyboardInterrupt:
        ENDING.set()
    except Exception:  # noqa: B902 - rcl's error when a signal ends the context mid-build
        if rclpy.ok():
            raise
        ENDING.set()
    finally:
        ENDING.set()
        if node is not None:
            node.destroy_node()
        if stopped is not None:
            stopped()
        rclpy.try_shutdown()
    return 0


def _quiet_once_ended(unraisable):
    """
    Report an error raised in a finalizer, unless it is rclpy's as the program ends.

    A Ctrl-C lands anywhere: an rclpy object it left half-built (a Task whose __init__ it
    cut short, say) raises in its __del__ when it is collected.
    """
    rclpys = getattr(unraisable.object, '__module__', '') or ''
    if not (rclpys.startswith('rclpy') and (ENDING.is_set() or not rclpy.ok())):
        sys.__unraisablehook__(unraisable)


__all__ = ['init_or_report', 'LOG_LENGTH', 'run_node', 'shortened', 'spin_until_shutdown',
           'StartupError']

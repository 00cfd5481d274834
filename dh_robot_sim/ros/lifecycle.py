"""
How a dh_robot_sim program starts, logs and ends: bounded lines, and no traceback at Ctrl-C.

rcl refuses bad command-line arguments with an error of its own, and a signal that ends
the context while the executor builds its wait set raises one too; both are an ending,
not a crash.
"""

import gc
import sys
import threading
import time
import traceback

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.logging import get_logger

LOG_LENGTH = 300  # characters of a logged line: a peer's long list or string is cut
ENDING = threading.Event()  # set once a signal, or the end of the context, ends the program
_COMMAND_LINE = []  # the arguments rclpy was started with by init_or_report


class StartupError(Exception):
    """The program cannot start with these parameters; the message says why, in one line."""


def shortened(text, limit=LOG_LENGTH):
    """Return ``text`` cut to ``limit`` characters, saying how much was left out."""
    return text if len(text) <= limit else f'{text[:limit]}... ({len(text) - limit:,} more)'


def init_or_report(program, args):
    """Start rclpy with ``args``; return False, after one error line, if rcl refuses them."""
    _COMMAND_LINE[:] = list(sys.argv if args is None else args)
    try:
        rclpy.init(args=args)
    except Exception as error:  # noqa: B902 - rcl's parse errors come as its own RCLError
        detail = str(error).splitlines()[0] if str(error) else type(error).__name__
        print(f'[ERROR] [{program}]: bad command-line arguments: {shortened(detail)}',
              file=sys.stderr)
        return False
    return True


def command_line():
    """Return the arguments the program started rclpy with (``sys.argv`` unless given)."""
    return list(_COMMAND_LINE) or list(sys.argv)


def failure_line(error):
    """
    Return an exception raised in a callback as one line: its type, message and where.

    ``where`` is the innermost function the traceback passes through outside rclpy.
    """
    frames = traceback.extract_tb(error.__traceback__)
    ours = [frame for frame in frames if '/rclpy/' not in frame.filename] or frames
    where = f' (in {ours[-1].name})' if ours else ''
    message = f': {str(error).splitlines()[0]}' if str(error).strip() else ''
    return shortened(f'{type(error).__name__}{message}{where}')


class ThrottledLog:
    """
    Lines of ``logger``, each kind at most once a ``period`` s: a peer's flood logs one.

    A detail may be a function giving it, so that a line throttled away costs the caller
    nothing to write.
    """

    def __init__(self, logger, period=1.0):
        self._logger = logger
        self._period = period
        self._logged = {}  # the last time (monotonic s) a line of each kind went out

    def due(self, kind):
        """Return whether a line of ``kind`` may go out now; if so, it counts as gone."""
        now = time.monotonic()
        if now - self._logged.get(kind, -float('inf')) < self._period:
            return False
        self._logged[kind] = now
        return True

    def warn(self, kind, detail):
        """Log ``kind: detail`` as a warning, unless one of ``kind`` just went out."""
        if self.due(kind):
            detail = detail() if callable(detail) else detail
            self._logger.warning(shortened(f'{kind}: {detail}'))

    def info(self, kind, detail):
        """Log ``kind: detail`` as an INFO line, unless one of ``kind`` just went out."""
        if self.due(kind):
            detail = detail() if callable(detail) else detail
            self._logger.info(shortened(f'{kind}: {detail}'))


class FailureReport:
    """
    One warning line for a failed callback, at most once a ``period`` s for each kind.

    The callback's work is lost; the executor, and every other callback, goes on.
    """

    def __init__(self, logger, period=1.0):
        self._logger = logger
        self._throttle = ThrottledLog(logger, period)

    def __call__(self, error):
        """Log ``error`` (an Exception a callback raised), unless one like it just was."""
        line = failure_line(error)
        if self._throttle.due((type(error).__name__, line[line.rfind(' (in '):])):
            self._logger.warning('a callback failed and was skipped; the node goes on: '
                                 f'{line}')


def spin_resiliently(executor, keep_going, report):
    """
    Spin ``executor`` while ``keep_going()``; a callback's exception is ``report``-ed.

    KeyboardInterrupt and ExternalShutdownException end it, as does any exception once
    ``keep_going()`` is False (a handle destroyed while it stops).
    """
    while keep_going():
        try:
            executor.spin_once()
        except (KeyboardInterrupt, ExternalShutdownException):
            raise
        except Exception as error:  # noqa: B902 - whatever a peer's message set off
            if not keep_going():
                raise
            report(error)


def spin_until_shutdown(node):
    """
    Spin ``node`` until Ctrl-C, SIGTERM or another end of the context; return quietly.

    A callback that raises is reported in one line (FailureReport), and the node goes on.
    """
    executor = rclpy.get_global_executor()  # as rclpy.spin has it
    executor.add_node(node)
    try:
        spin_resiliently(executor, node.context.ok, FailureReport(node.get_logger()))
    except (KeyboardInterrupt, ExternalShutdownException):
        ENDING.set()
    except Exception:  # noqa: B902 - rcl's own error, when a signal ends the context mid-wait
        if rclpy.ok():
            raise
        ENDING.set()
    finally:
        executor.remove_node(node)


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
    cut short, say) raises in its __del__ when it is collected, and one that lands in the
    callback by which importlib frees a module's lock is reported from there.
    """
    module = getattr(unraisable.object, '__module__', '') or ''
    ours_to_quiet = module.startswith('rclpy') or (
        module == 'importlib._bootstrap' and unraisable.exc_type is KeyboardInterrupt)
    if not (ours_to_quiet and (ENDING.is_set() or not rclpy.ok())):
        sys.__unraisablehook__(unraisable)


__all__ = ['command_line', 'failure_line', 'FailureReport', 'init_or_report', 'LOG_LENGTH',
           'run_node', 'shortened', 'spin_resiliently', 'spin_until_shutdown', 'StartupError',
           'ThrottledLog']

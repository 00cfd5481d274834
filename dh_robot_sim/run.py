"""
dh_sim_run: dh_sim_node and dh_sim_panel together, ended by one Ctrl-C; what `make run` runs.

    dh_sim_run [--preset puma560] [--port 8080] [--host 127.0.0.1] [--ros-args ...]

Both programs are started from the folder this one is installed in, with the same ROS
arguments (a namespace, say). On a terminal, the three take the terminal's foreground
process group for themselves, so that Ctrl-C reaches them and not the `make` that
started them: each ends cleanly, and the exit code is 0. SIGTERM ends both as well.
Never imports rclpy.
"""

import argparse
import os
import signal
import subprocess
import sys

STOP_WAIT = 10.0  # s for a program to end after the signal, before SIGKILL


def _arguments(argv):
    """Return (options, ROS arguments) of ``argv``."""
    ros_args = []
    if '--ros-args' in argv:
        index = argv.index('--ros-args')
        argv, ros_args = argv[:index], argv[index + 1:]
    parser = argparse.ArgumentParser(prog='dh_sim_run', description=__doc__.split('\n')[1])
    parser.add_argument('--preset', default='default', help='the robot (default: default)')
    parser.add_argument('--port', type=int, default=8080, help="the panel's port")
    parser.add_argument('--host', default='127.0.0.1', help="the panel's address")
    return parser.parse_args(argv), ros_args


class _Foreground:
    """The terminal's foreground process group, taken for this one and given back after."""

    def __init__(self):
        self._terminal = None
        try:
            terminal = os.open('/dev/tty', os.O_RDWR)
        except OSError:
            return
        try:
            self._previous = os.tcgetpgrp(terminal)
            os.setpgid(0, 0)
            previous_handler = signal.signal(signal.SIGTTOU, signal.SIG_IGN)
            try:
                os.tcsetpgrp(terminal, os.getpgrp())
            finally:
                signal.signal(signal.SIGTTOU, previous_handler)
            self._terminal = terminal
        except OSError:
            os.close(terminal)

    @property
    def taken(self):
        """Return whether this process group has the terminal."""
        return self._terminal is not None

    def give_back(self):
        """Hand the terminal back to the process group that had it."""
        if self._terminal is None:
            return
        previous_handler = signal.signal(signal.SIGTTOU, signal.SIG_IGN)
        try:
            os.tcsetpgrp(self._terminal, self._previous)
        except OSError:
            pass
        finally:
            signal.signal(signal.SIGTTOU, previous_handler)
            os.close(self._terminal)


def _stop(process, sig):
    """Send ``sig`` (unless None) to a running program; return its exit code once it ends."""
    if sig is not None and process.poll() is None:
        process.send_signal(sig)
    try:
        return process.wait(STOP_WAIT)
    except subprocess.TimeoutExpired:
        process.kill()
        return process.wait()


def main(argv=None):
    """Run the simulator and the panel until Ctrl-C, SIGTERM, or one of them ends."""
    options, ros_args = _arguments(sys.argv[1:] if argv is None else argv)
    folder = os.path.dirname(os.path.abspath(sys.argv[0]))
    foreground = _Foreground()
    terminated = []
    signal.signal(signal.SIGTERM, lambda *_: terminated.append(True))
    programs, stop_with = [], signal.SIGINT
    try:
        programs.append(subprocess.Popen(
            [os.path.join(folder, 'dh_sim_node'), '--ros-args', '-p',
             f'preset:={options.preset}', *ros_args]))
        programs.append(subprocess.Popen(
            [os.path.join(folder, 'dh_sim_panel'), '--host', options.host, '--port',
             str(options.port), '--ros-args', *ros_args]))
        while not terminated and all(p.poll() is None for p in programs):
            try:
                programs[1].wait(0.2)
            except subprocess.TimeoutExpired:
                pass
        if terminated:
            stop_with = signal.SIGTERM
    except KeyboardInterrupt:
        # From the terminal, Ctrl-C reached both programs too: let them end by themselves.
        stop_with = None if foreground.taken else signal.SIGINT
    except OSError as error:
        print(f'dh_sim_run: cannot start: {error}', file=sys.stderr)
        stop_with = signal.SIGTERM
        return 1
    finally:
        codes = [_stop(p, stop_with) for p in programs]
        foreground.give_back()
    return next((code for code in codes if code), 0)


if __name__ == '__main__':
    sys.exit(main())

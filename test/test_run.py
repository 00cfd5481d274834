"""make run (dh_sim_run) on a terminal: the simulator and the panel, one Ctrl-C ends both."""

import fcntl
import os
import pty
import re
import select
import subprocess
import termios
import time
import urllib.request

import pytest
from ros_harness import free_port, Probe

pytestmark = pytest.mark.ros

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read_until(master, pattern, timeout):
    """Read the terminal until ``pattern`` shows; return all that was read."""
    seen, deadline = b'', time.monotonic() + timeout
    while time.monotonic() < deadline and not re.search(pattern, seen):
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                seen += os.read(master, 65536)
            except OSError:
                break
    return seen.decode(errors='replace')


def controlling_terminal():
    """In the child, after setsid: make its standard input the controlling terminal."""
    fcntl.ioctl(0, termios.TIOCSCTTY, 0)


def test_make_run_serves_the_panel_and_one_ctrl_c_ends_both_with_exit_0(context):
    port = free_port()
    master, slave = pty.openpty()
    make = subprocess.Popen(['make', '--no-print-directory', 'run', 'ROBOT=puma560',
                             f'PORT={port}'], cwd=ROOT, stdin=slave, stdout=slave,
                            stderr=slave, start_new_session=True,
                            preexec_fn=controlling_terminal)
    os.close(slave)
    probe = Probe(context)
    try:
        shown = read_until(master, rb'open http://127\.0\.0\.1:\d+', 120.0)
        assert f'open http://127.0.0.1:{port}' in shown, shown[-2000:]
        with urllib.request.urlopen(f'http://127.0.0.1:{port}/', timeout=10) as page:
            assert b'<html' in page.read().lower()
        probe.wait_for_subscriber(timeout=30.0)
        assert probe.call('home').success
        os.write(master, b'\x03')  # Ctrl-C, as the person types it
        assert make.wait(timeout=30.0) == 0, read_until(master, rb'$^', 1.0)[-3000:]
        after = read_until(master, rb'$^', 1.0)
        assert 'Traceback' not in after and 'Error' not in after, after
        with pytest.raises(OSError):
            urllib.request.urlopen(f'http://127.0.0.1:{port}/', timeout=2)
        assert probe.spin_until(lambda: probe.commands.get_subscription_count() == 0, 10.0)
    finally:
        probe.close()
        if make.poll() is None:  # end exactly what this test started: its two process groups
            for group in {os.tcgetpgrp(master), make.pid}:
                os.killpg(group, 9)
            make.wait()
        os.close(master)

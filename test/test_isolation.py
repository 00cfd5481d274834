"""The test run's own isolation: a private ROS domain, and no node outliving a killed run."""

import os
import signal
import subprocess
import sys
import time

from conftest import private_domain, run_domain
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


def test_the_run_has_a_private_domain_never_the_exported_one():
    assert os.environ['ROS_DOMAIN_ID'] == run_domain(None)
    for pid in range(300):
        for exported in (None, '0', '42', str(1 + pid % 100)):
            domain = private_domain(exported, pid)
            assert domain != exported and 1 <= int(domain) <= 100
    for run in range(300):  # three jobs of make test: three domains, none exported
        for exported in (None, '0', str(1 + run % 100), str(3 + run % 100)):
            domains = {private_domain(exported, run, job, 3) for job in range(3)}
            assert len(domains) == 3 and exported not in domains
            assert all(1 <= int(domain) <= 100 for domain in domains)


def alive(pid):
    try:
        with open(f'/proc/{pid}/stat') as stream:
            return stream.read().split()[2] != 'Z'
    except FileNotFoundError:
        return False


@pytest.mark.ros
def test_a_node_ends_when_the_test_process_that_started_it_is_killed():
    script = ('import sys, time\nsys.path.insert(0, %r)\nfrom ros_harness import Simulator\n'
              'simulator = Simulator("-p", "preset:=planar_3r")\n'
              'print(simulator.process.pid, flush=True)\ntime.sleep(60)\n' % HERE)
    parent = subprocess.Popen([sys.executable, '-P', '-c', script], stdout=subprocess.PIPE,
                              text=True)
    node_pid = int(parent.stdout.readline())
    try:
        assert alive(node_pid)
        parent.send_signal(signal.SIGKILL)  # as when pytest itself is killed
        parent.wait()
        deadline = time.monotonic() + 15.0
        while alive(node_pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not alive(node_pid)
    finally:
        if alive(node_pid):
            os.kill(node_pid, signal.SIGKILL)

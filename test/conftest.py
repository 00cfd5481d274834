"""Test-run isolation: a private ROS domain on localhost, before anything imports rclpy."""

import os

import pytest


def private_domain(exported, pid):
    """
    Return this run's ROS_DOMAIN_ID: 1..100 by pid, never the one exported in the shell.

    Always set, so that a test run never meets a user's live robot; domains above 101
    clash with Linux's ephemeral ports.
    """
    domain = 1 + pid % 100
    if exported == str(domain):
        domain = 1 + domain % 100
    return str(domain)


os.environ['ROS_DOMAIN_ID'] = private_domain(os.environ.get('ROS_DOMAIN_ID'), os.getpid())
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('RCUTILS_COLORIZED_OUTPUT', '0')


@pytest.fixture
def context():
    """Yield an initialised rclpy Context of the test's own, shut down after it."""
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.try_shutdown(context=ctx)


@pytest.fixture
def sim(context):
    """Return a factory of (in-process DhSimNode, Probe spinning it) for given parameters."""
    from dh_robot_sim.ros.node import DhSimNode
    from rclpy.parameter import Parameter
    from ros_harness import Probe
    made = []

    def make(namespace='', **parameters):
        node = DhSimNode(context=context, namespace=namespace or '/', parameter_overrides=[
            Parameter(name, value=value) for name, value in parameters.items()])
        probe = Probe(context, namespace, extra_nodes=[node])
        made.append((node, probe))
        probe.wait_for_subscriber()
        return node, probe

    yield make
    for node, probe in made:
        probe.close()
        node.destroy_node()


@pytest.fixture
def simulators():
    """Yield a starter of dh_sim_node subprocesses; any still running are killed after."""
    from ros_harness import Simulator
    started = []

    def start(*ros_args):
        simulator = Simulator(*ros_args)
        started.append(simulator)
        return simulator

    yield start
    for simulator in started:
        simulator.kill()


def pytest_report_header(config):
    """Show where dh_robot_sim is imported from and which ROS domain the run uses."""
    import dh_robot_sim
    return [f'dh_robot_sim from {os.path.dirname(dh_robot_sim.__file__)}',
            f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} "
            f"ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']}"]

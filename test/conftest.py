"""
The tests' shared fixtures, and the run's isolation: a private ROS domain on localhost.

The domain is set before anything imports rclpy. The fixtures: ``context`` (an rclpy
Context of the test's own) and ``module_context`` (one of a module's), ``sim`` (DhSimNode
in process, with a Probe), ``simulators`` (dh_sim_node processes of a test), ``puma`` (one
dh_sim_node process of the Puma 560 for a module), ``follower`` (a FollowClient of it for a
module) and ``fuzz_node`` (one in-process Puma
560 for a module's hypothesis examples).
"""

import os

from processes import NOT_INSTALLED
import pytest


def private_domain(exported, pid, job=0, jobs=1):
    """
    Return this run's ROS_DOMAIN_ID: 1..100 by pid, never the one exported in the shell.

    Always set, so that a test run never meets a user's live robot; domains above 101
    clash with Linux's ephemeral ports. ``jobs`` pytest processes started together (make
    test) pass one ``pid``, the Makefile shell's, and each its own ``job``: consecutive
    domains, none of them the exported one.
    """
    start = pid % 100
    if exported in [str(1 + (start + k) % 100) for k in range(jobs)]:
        start += jobs
    return str(1 + (start + job) % 100)


def run_domain(exported):
    """Return private_domain() for this process: of its job, when make test started it."""
    job = os.environ.get('DH_ROBOT_SIM_TEST_JOB')
    if job is None:
        return private_domain(exported, os.getpid())
    run, jobs = (int(part) for part in os.environ['DH_ROBOT_SIM_TEST_RUN'].split('/'))
    return private_domain(exported, run, int(job), jobs)


os.environ['ROS_DOMAIN_ID'] = run_domain(os.environ.get('ROS_DOMAIN_ID'))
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


@pytest.fixture(scope='module')
def module_context():
    """Yield an initialised rclpy Context for a module's tests, shut down after them."""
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


@pytest.fixture(scope='module')
def puma(request):
    """
    Yield a dh_sim_node process of the Puma 560, for the module's tests; it must end cleanly.

    A module may give its Puma more ROS arguments in ``PUMA_ROS_ARGS``.
    """
    from ros_harness import Simulator
    simulator = Simulator('-p', 'preset:=puma560', *getattr(request.module, 'PUMA_ROS_ARGS', ()))
    yield simulator
    code, err = simulator.stop()
    assert code == 0 and 'Traceback' not in err, err[-3000:]


@pytest.fixture(scope='module')
def follower(puma, module_context, request):
    """
    Yield the module's FollowClient, of its class ``FOLLOWER``, once it has found ``puma``.

    One a module, not one a test: discovering a new node takes seconds.
    """
    client = request.module.FOLLOWER(module_context)
    assert client.wait_for_server(timeout=20.0)
    client.probe.wait_for_subscriber(timeout=20.0)
    yield client
    client.close()


@pytest.fixture(scope='module')
def fuzz_node():
    """Yield one puma560 node in a Context of its own, for many hypothesis examples."""
    from dh_robot_sim.ros.node import DhSimNode
    import rclpy
    from rclpy.parameter import Parameter
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = DhSimNode(context=ctx, parameter_overrides=[Parameter('preset', value='puma560')])
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """
    Skip, saying why, a test module that asks for the installed package where none is sourced.

    make test-fast runs the tests without the ``ros`` mark from the source tree, with no
    colcon build: a module that looks up an installed program at import is skipped there,
    and only there (with an install sourced it is collected, and fails, as any other).
    """
    outcome = yield
    report = outcome.get_result()
    if (report.failed and isinstance(collector, pytest.Module)
            and not os.environ.get('AMENT_PREFIX_PATH')
            and "'AMENT_PREFIX_PATH' is not set" in str(report.longrepr)):
        report.outcome = 'skipped'
        report.longrepr = (str(collector.path), None, f'Skipped: {NOT_INSTALLED}')


def pytest_report_header(config):
    """Show where dh_robot_sim is imported from and which ROS domain the run uses."""
    import dh_robot_sim
    return [f'dh_robot_sim from {os.path.dirname(dh_robot_sim.__file__)}',
            f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} "
            f"ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']}"]

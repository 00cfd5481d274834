"""The panel's ROS side in process against a real node: the parameter events it coalesces."""

import time

from dh_robot_sim.panel.compat import viser_server
from dh_robot_sim.panel.node import EVENT_DEPTH, PanelNode, TABLE_READS
import numpy as np
import pytest
from rcl_interfaces.msg import ParameterEvent
from rclpy.parameter import Parameter
from ros_harness import free_port

pytestmark = pytest.mark.ros


@pytest.fixture
def panel(sim, context):
    """Yield (panel node, its reads of the table, the node, the probe spinning both)."""
    node, probe = sim(preset='puma560')
    server = viser_server('127.0.0.1', free_port())
    made = PanelNode(server, context=context)
    reads = []
    client = made._get_parameters
    ask = client.call_async
    client.call_async = lambda request: reads.append(time.monotonic()) or ask(request)
    probe.executor.add_node(made)
    try:
        assert probe.spin_until(lambda: made.page.table.table is not None, 20.0)
        yield made, reads, node, probe
    finally:
        probe.executor.remove_node(made)
        made.destroy_node()
        server.stop()


def shown_theta(panel_node):
    """Return the theta column the panel's table shows, in rad (it shows degrees)."""
    return np.radians([row.theta for row in panel_node.page.table.table.rows])


def test_a_flood_of_parameter_events_is_read_a_few_times_a_second_and_the_real_change_shown(
        panel):
    made, reads, node, probe = panel
    events = probe.node.create_publisher(ParameterEvent, '/parameter_events', 100)
    fake = ParameterEvent(node='/dh_sim_node', changed_parameters=[
        Parameter('theta', value=[0.0] * 6).to_parameter_msg()])
    before = len(reads)
    start = time.monotonic()
    sent = 0
    while time.monotonic() - start < 3.0:  # 200 a second, for 3 s
        if sent < 200 * (time.monotonic() - start):
            events.publish(fake)
            sent += 1
            if sent == 300:  # halfway, a real change of the table
                theta = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
                assert node.set_parameters([Parameter('theta', value=theta)])[0].successful
        probe.executor.spin_once(timeout_sec=0.001)
    flood = len(reads) - before
    assert sent >= 500
    assert 1 <= flood <= 3.0 * TABLE_READS + 2, flood
    assert probe.spin_until(lambda: np.allclose(shown_theta(made), theta), 5.0), \
        shown_theta(made)


def test_a_real_change_buried_under_more_events_than_are_kept_is_still_read(panel):
    made, reads, node, probe = panel
    probe.spin_for(1.0)  # a quiet spell: the panel has read the table
    events = probe.node.create_publisher(ParameterEvent, '/parameter_events', 1000)
    other = ParameterEvent(node='/dh_sim_node', changed_parameters=[
        Parameter('marker_rate', value=30.0).to_parameter_msg()])  # not the table
    theta = [0.6, 0.5, 0.4, 0.3, 0.2, 0.1]
    assert node.set_parameters([Parameter('theta', value=theta)])[0].successful
    for _ in range(2 * EVENT_DEPTH):  # the panel does not spin meanwhile: its queue drops
        events.publish(other)
    time.sleep(0.5)
    assert probe.spin_until(lambda: np.allclose(shown_theta(made), theta), 5.0), \
        shown_theta(made)

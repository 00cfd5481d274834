"""
A hostile peer against a real dh_sim_panel process: its websocket and the topics it reads.

hypothesis drives a hand-made websocket client, which sets any control to any value (a
vector of two, a dropdown outside its options, text for a number) and clicks any button,
and publishes spoofed robot_description and robot_markers. After each case the panel is
alive, and it still shows the node's real state: a command from the probe moves the
joint the page shows.
"""

import math

from dh_robot_sim import load_preset
from dh_robot_sim.parameters import robot_to_parameters
from geometry_msgs.msg import Point
from hypothesis import given, HealthCheck, settings, strategies as st
import pytest
import rclpy
from ros_harness import free_port, LATCHED, PanelProcess, Probe, Simulator
from std_msgs.msg import ColorRGBA, String
from viser_client import ViserClient
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros

PUMA = load_preset('puma560')
# an empty list (joint_offset: zeros) has no parameter type, so it is written out
PUMA_TABLE = {name: value if value != [] else [0.0] * PUMA.dof
              for name, value in robot_to_parameters(PUMA).items()}

values = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 15, 10 ** 15), st.floats(),
                   st.text(max_size=80), st.lists(st.floats(), max_size=4),
                   st.lists(st.text(max_size=4), max_size=3),
                   st.sampled_from(['Standard', 'Revolute', 'puma560', 'scara', '']))
descriptions = st.one_of(
    st.text(max_size=50),
    st.tuples(st.sampled_from(['nan', 'inf', '2', '-1', '1e400', 'x']),
              st.sampled_from(['nan', '1', '-2', '0'])).map(lambda limits: (
                  '<robot name="r"><link name="a"/><link name="b"/><joint name="joint1" '
                  'type="revolute"><parent link="a"/><child link="b"/><limit lower="%s" '
                  'upper="%s" effort="1" velocity="1"/></joint></robot>' % limits)))
markers = st.tuples(st.sampled_from([Marker.POINTS, Marker.SPHERE_LIST, Marker.LINE_STRIP,
                                     Marker.CUBE, Marker.TEXT_VIEW_FACING, 99]),
                    st.integers(0, 30), st.integers(0, 30),
                    st.sampled_from([1.0, float('nan'), 1e300, 0.0]))
actions = st.lists(st.one_of(
    st.tuples(st.just('update'), st.integers(0, 10 ** 6), values),
    st.tuples(st.just('click'), st.integers(0, 10 ** 6), st.just(None)),
    st.tuples(st.just('description'), descriptions, st.just(None)),
    st.tuples(st.just('markers'), markers, st.just(None))), min_size=1, max_size=6)


class Hostile(ViserClient):
    """A websocket client of the panel that knows its controls, and spoofing publishers."""

    def __init__(self, url, probe):
        super().__init__(url)
        self.description = probe.node.create_publisher(String, 'robot_description', LATCHED)
        self.markers = probe.node.create_publisher(MarkerArray, 'robot_markers', LATCHED)

    def act(self, kind, detail, value):
        if kind == 'update' and self.controls:
            self.set_value(self.controls[detail % len(self.controls)], value)
        elif kind == 'click' and self.buttons:
            self.send({'type': 'GuiUpdateMessage', 'uuid': self.buttons[
                detail % len(self.buttons)], 'updates': {'value': True}})
        elif kind == 'description':
            self.description.publish(String(data=detail))
        elif kind == 'markers':
            marker_type, points, colors, number = detail
            marker = Marker(type=marker_type, ns='spoof', id=points)
            marker.header.frame_id = 'world'
            marker.scale.x = marker.scale.y = marker.scale.z = number
            marker.points = [Point(x=number, y=0.1 * k) for k in range(points)]
            marker.colors = [ColorRGBA(r=1.0, a=number) for _ in range(colors)]
            marker.text = 'x' * points
            self.markers.publish(MarkerArray(markers=[marker]))


@pytest.fixture(scope='module')
def attacked(tmp_path_factory):
    """Yield (hostile client, probe, panel) of one node and one panel, stopped after."""
    context = rclpy.Context()
    rclpy.init(context=context)
    # the page's Save button writes there, never into the home folder of whoever runs this
    saves = tmp_path_factory.mktemp('saves') / 'saved.yaml'
    simulator = Simulator('-p', 'preset:=puma560', '-p', f'save_path:={saves}')
    panel = PanelProcess(free_port())
    probe = Probe(context)
    hostile = None
    try:
        probe.wait_for_subscriber(timeout=30.0)
        assert probe.spin_until(lambda: 'open http' in panel.stdout(), 30.0), panel.stderr()
        hostile = Hostile(panel.url, probe)
        for _ in range(60):  # the joints' sliders come once the panel has heard the robot
            hostile.read(0.5)
            if 'joint1' in hostile.sliders:
                break
        assert hostile.controls and hostile.buttons and 'joint1' in hostile.sliders
        # The panel hears this client as it hears a browser: a slider moved moves the joint.
        hostile.set_value(hostile.sliders['joint1'], 10.0)
        assert probe.spin_until(lambda: probe.states and abs(
            probe.states[-1].position[0] - math.radians(10.0)) < 1e-9, 15.0), \
            panel.stderr()[-2000:]
        yield hostile, probe, panel
    finally:
        if hostile is not None:
            hostile.close()
        probe.close()
        code, err = panel.stop()
        simulator.stop()
        rclpy.try_shutdown(context=context)
    assert code == 0 and 'Traceback' not in err, err[-3000:]


@settings(max_examples=60, deadline=None, suppress_health_check=[
    HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(actions, st.floats(0.1, 1.0))
def test_no_page_message_or_spoofed_topic_ends_the_panel(attacked, actions, joint1):
    hostile, probe, panel = attacked
    for kind, detail, value in actions:
        hostile.act(kind, detail, value)
    hostile.read(0.1)  # what the panel answers; it is checked alive again after the probe's
    assert panel.process.poll() is None, panel.stderr()[-3000:]
    # The page's Set may have taken any table into the node's parameters, as any peer may
    # (only ~/set checks it): the probe sets the Puma 560's again, and the node publishes it
    # (~/set). Then a probe moves joint1: the page shows joint1's slider at the node's
    # value, in degrees.
    assert all(result.successful for result in probe.set_parameters(**PUMA_TABLE))
    assert probe.call('set').success
    # No wait for the page to rebuild: shows_the_node reads until joint1's slider, the
    # newest of that label, shows the node's value.
    probe.send(['joint1'], [joint1])
    assert probe.spin_until(lambda: probe.states and probe.states[-1].position[0] == joint1)

    def shows_the_node():
        hostile.read(0.1)
        uuid = hostile.sliders.get('joint1')
        shown = hostile.values.get(uuid)
        return isinstance(shown, (int, float)) and abs(shown - math.degrees(joint1)) < 0.06
    assert probe.spin_until(shows_the_node, 15.0), (hostile.sliders, panel.stderr()[-2000:])
    assert panel.process.poll() is None, panel.stderr()[-3000:]

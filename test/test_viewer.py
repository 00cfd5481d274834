"""MarkerSpecs in a real viser scene: drawn once, then moved in place; rebuilt on DELETEALL."""

from dh_robot_sim import load_preset
from dh_robot_sim.markers import RobotScene
from dh_robot_sim.panel.compat import viser_server
from dh_robot_sim.panel.viewer import MarkerViewer, opacity, rgb, wxyz_position
from dh_robot_sim.workspace import sample_workspace, workspace_spec
import numpy as np
import pytest
from ros_harness import free_port


@pytest.fixture(scope='module')
def scene():
    """Yield the scene of a viser server on a free loopback port."""
    server = viser_server('127.0.0.1', free_port())
    yield server.scene
    server.stop()


def test_every_marker_kind_the_node_publishes_is_drawn(scene):
    puma = load_preset('puma560')
    robot = RobotScene(puma, show_frames=True, show_readout=True)
    specs = robot.markers(puma.home)
    specs.append(workspace_spec(sample_workspace(puma, 500), robot.size))
    viewer = MarkerViewer(scene, '/every')
    for spec in specs:
        viewer.add(spec)
    assert {spec.kind for spec in specs} == {
        'CYLINDER', 'CUBE', 'LINE_LIST', 'TRIANGLE_LIST', 'SPHERE', 'SPHERE_LIST',
        'TEXT_VIEW_FACING', 'POINTS'}
    assert len(viewer) == len(specs)
    viewer.delete_all()
    assert len(viewer) == 0 and viewer.specs == {}


def test_a_move_updates_the_drawn_nodes_in_place_and_deleteall_rebuilds(scene):
    puma = load_preset('puma560')
    robot = RobotScene(puma)
    viewer = MarkerViewer(scene, '/moving')
    for spec in robot.markers(puma.home):
        viewer.add(spec)
    handles = {key: drawn[0] for key, drawn in viewer._drawn.items()}
    q = np.radians([30.0, -20.0, 10.0, 45.0, 60.0, -90.0])
    for spec in robot.markers(q):
        viewer.add(spec)
    moved = {key: drawn[0] for key, drawn in viewer._drawn.items()}
    assert moved.keys() == handles.keys()
    assert all(moved[key] is handles[key] for key in handles), 'a move redrew a marker'
    joint = viewer.specs[('joints', 1)]
    wxyz, position = wxyz_position(joint.pose)
    np.testing.assert_allclose(moved[('joints', 1)].position, position)
    np.testing.assert_allclose(moved[('joints', 1)].wxyz, wxyz)
    viewer.delete('joints', 1)
    assert ('joints', 1) not in viewer.specs and len(viewer) == len(handles) - 1
    viewer.delete_all()
    for spec in robot.markers(q):
        viewer.add(spec)
    assert all(viewer._drawn[key][0] is not handles[key] for key in handles)


def test_colours_and_opacity_as_viser_takes_them():
    assert rgb((1.0, 0.5, 0.0, 1.0)) == (255, 128, 0)
    assert rgb((2.0, -1.0, 0.25, 0.3)) == (255, 0, 64)
    assert opacity((0, 0, 0, 1.0)) is None and opacity((0, 0, 0, 0.4)) == 0.4
    wxyz, position = wxyz_position(np.eye(4))
    assert tuple(wxyz) == (1.0, 0.0, 0.0, 0.0) and position == (0.0, 0.0, 0.0)


def test_a_spoofed_marker_is_left_out_with_the_reason_and_what_stood_stays(scene):
    from dataclasses import replace
    viewer = MarkerViewer(scene, '/spoofed')
    good = workspace_spec(sample_workspace(load_preset('scara'), 50,
                                           np.random.default_rng(5)), 0.01)
    assert viewer.add(good) is None and len(viewer) == 1
    nan_points = good.points.copy()
    nan_points[3, 1] = np.nan
    assert viewer.add(replace(good, points=nan_points)) == (
        f'marker {good.ns}/{good.id}: NaN or inf in its pose, scale, colour or points')
    assert viewer.specs[(good.ns, good.id)] is good and len(viewer) == 1
    assert 'beyond 1e9' in viewer.add(replace(good, scale=(1e12, 1e12, 1e12)))
    # more points than colours (the panel exited here): drawn in the one colour, as RViz does
    fewer = replace(good, colors=np.ones((10, 4)), id=99)
    assert viewer.add(fewer) is None and viewer.specs[(good.ns, 99)].colors is None
    assert len(viewer) == 2

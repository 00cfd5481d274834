"""MarkerSpecs in a real viser scene: drawn once, then moved in place; rebuilt on DELETEALL."""

from dh_robot_sim import load_preset
from dh_robot_sim.markers import RobotScene
from dh_robot_sim.viewer import MarkerViewer, opacity, rgb, wxyz_position
from dh_robot_sim.workspace import sample_workspace, workspace_spec
import numpy as np
import pytest
from ros_harness import free_port

viser = pytest.importorskip('viser')


@pytest.fixture(scope='module')
def scene():
    """Yield the scene of a viser server on a free loopback port."""
    server = viser.ViserServer(host='127.0.0.1', port=free_port(), verbose=False)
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

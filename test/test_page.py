"""The panel's page in a real viser server, edited by a websocket client as a browser edits it."""

import time

from dh_robot_sim import load_preset
from dh_robot_sim.panel.compat import viser_server
from dh_robot_sim.panel.controls import Table
from dh_robot_sim.panel.page import TableEditor
from dh_robot_sim.parameters import robot_to_parameters
import pytest
from ros_harness import free_port
from viser_client import ViserClient


def preset_table(name):
    return Table.from_parameters(robot_to_parameters(load_preset(name)))


@pytest.fixture
def editing():
    """Yield (table editor, client, work handed to the ROS thread) on a free loopback port."""
    port = free_port()
    server = viser_server('127.0.0.1', port)
    handed, answers = [], []
    editor = TableEditor(server, None, handed.append, answers.append)
    client = ViserClient(f'http://127.0.0.1:{port}')
    try:
        yield editor, client, handed
    finally:
        client.close()
        server.stop()


def edit_min_of_row_2(editor, client, handed, degrees):
    """Show puma560, set row 2's min (°) from the client; return once its take is handed."""
    editor.show(preset_table('puma560'), 'puma560')
    client.read(1.0)
    client.set_value(client.labelled['min (°)'][1], degrees)
    deadline = time.monotonic() + 10.0
    while not handed and time.monotonic() < deadline:
        time.sleep(0.02)
    assert handed, 'the edit never reached the editor'


def run(handed):
    while handed:
        handed.pop(0)()


def test_an_edit_of_the_shown_table_is_taken_and_holds_it(editing):
    editor, client, handed = editing
    edit_min_of_row_2(editor, client, handed, 5.0)
    run(handed)
    assert editor.dirty and editor.table.rows[1].joint_min == 5.0
    editor.show(preset_table('scara'), 'scara')  # the node's table waits for Set
    assert len(editor.table.rows) == 6


def test_an_edit_that_arrives_after_its_table_was_replaced_is_dropped(editing):
    editor, client, handed = editing
    edit_min_of_row_2(editor, client, handed, 500.0)
    editor.forget()  # a preset was chosen: its table replaces the one edited
    client.read(0.5)
    assert client.labelled['min (°)'] == []  # no cells of a table that is gone
    scara = preset_table('scara')
    editor.show(scara, 'scara')
    run(handed)  # the edit meant for puma560's row 2 reaches the editor only now
    assert editor.table == scara and not editor.dirty

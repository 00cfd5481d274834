"""
dh_sim_panel in a real browser (Debian's Chromium, WebGL by SwiftShader) against a real node.

The page is driven as a person would: typing into boxes, clicking buttons, choosing from a
list. What the node does is read off its own topics by a probe, never off the panel.
"""

import io
import math
import os
import re
import time

from dh_robot_sim import load_preset
from dh_robot_sim.ros.conversions import pose_to_matrix
from dh_robot_sim.ros.qos import OBSTACLES
from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
import rclpy
from ros_harness import free_port, PanelProcess, Probe, Simulator
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros

CHROMIUM = '/usr/bin/chromium'
FIRST_FRAME = 60000  # ms: SwiftShader on a busy 2-core machine
STEP = 30000  # ms for anything the page shows after an action


def number_box(page, label, folder=None):
    """Return the number box of the control labelled exactly ``label`` (in ``folder``)."""
    scope = '' if folder is None else (
        f'//div[contains(@class, "mantine-Paper-root")][./div[normalize-space(text())='
        f'"{folder}"]]')
    return page.locator(f'xpath={scope}//label[normalize-space(text())="{label}"]'
                        '/ancestor::div[contains(@class, "mantine-Flex-root")][1]'
                        '//input[contains(@class, "NumberInput-input")]').first


def shown_value(page, label):
    """Return the number in the box of the control labelled ``label``."""
    return float(number_box(page, label).input_value())


def type_into(page, label, value, folder=None, delay=0):
    """Type ``value`` (``delay`` ms a key) into control ``label``'s box and press Enter."""
    box = number_box(page, label, folder)
    box.click()
    box.press('Control+A')
    box.type(str(value), delay=delay)
    box.press('Enter')


def wait_until(condition, timeout=STEP / 1000, probe=None):
    """Wait (spinning ``probe``) until ``condition()``; return whether it became true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        if probe is not None:
            probe.executor.spin_once(timeout_sec=0.05)
        else:
            time.sleep(0.05)
    return condition()


def wait_for_text(page, text, timeout=STEP):
    """Wait until ``text`` is shown; if it is not, fail showing the paragraphs that are."""
    try:
        page.get_by_text(text).first.wait_for(timeout=timeout)
    except Exception:  # playwright's TimeoutError: say what the page showed instead
        shown = [p for p in page.locator('p').all_inner_texts() if p.strip()]
        raise AssertionError(f'{text!r} not shown; the page shows {shown}') from None


def close_notices(page):
    """Close viser's notifications (the software-WebGL notice) so screenshots show the view."""
    for button in page.locator('.mantine-Notification-closeButton').all():
        button.click()


def screenshot(page):
    """Return the page as an RGB array."""
    from matplotlib import image
    return image.imread(io.BytesIO(page.screenshot()), format='png')[:, :, :3]


def picture_when(page, condition, timeout=STEP / 1000):
    """
    Return the first screenshot for which ``condition(picture)`` holds, or the last one.

    SwiftShader draws in its own time on a busy machine: a picture is waited for, not slept
    for.
    """
    latest = []

    def holds():
        latest[:] = [screenshot(page)]  # only the last is kept: each is megabytes
        return condition(latest[0])

    wait_until(holds, timeout)
    return latest[0]


def cone_and_tool_pixels(picture):
    """Return how many pixels left of the controls are the cone's green and the tool's red."""
    view = picture[:, :950]
    cone_green = np.all(np.abs(view - np.array([0.3, 0.75, 0.3])) < 0.2, axis=2)
    red = (view[:, :, 0] > 0.45) & (view[:, :, 1] < 0.2) & (view[:, :, 2] < 0.2)
    return int(cone_green.sum()), int(red.sum())


def gizmo_pixels(picture):
    """Return the rows and columns (in the view) of the gizmo's x arrow, its own pink #ff2060."""
    view = picture[:800, 100:950]
    pink = (view[:, :, 0] > 0.85) & (view[:, :, 1] < 0.35) & (view[:, :, 2] > 0.25) & (
        view[:, :, 2] < 0.7)
    return np.nonzero(pink)


class Session:
    """A node, a panel, a probe on the node's topics, and a browser page on the panel."""

    def __init__(self, browser, context, folder):
        self.save_path = os.path.join(folder, 'saved.yaml')
        self.simulator = Simulator('-p', 'preset:=puma560', '-p', 'workspace_samples:=3000',
                                   '-p', f'save_path:={self.save_path}')
        self.panel = PanelProcess(free_port())
        self.probe = Probe(context)
        self.panel_commands = []
        self.probe.node.create_subscription(
            JointState, self.probe.prefix + 'joint_commands', self.panel_commands.append, 100)
        self.requests = []
        self.page = browser.new_page(viewport={'width': 1400, 'height': 900})
        self.page.on('request', lambda request: self.requests.append(request.url))
        self.probe.wait_for_subscriber(timeout=30.0)
        assert wait_until(lambda: 'open http://' in self.panel.stdout(), 30.0), \
            self.panel.stderr()
        self.page.goto(self.panel.url)
        self.page.get_by_text('connected to').wait_for(timeout=FIRST_FRAME)

    def state(self):
        """Return the node's latest joint_states as {name: value}."""
        assert self.probe.spin_until(lambda: self.probe.states)
        return dict(zip(self.probe.states[-1].name, self.probe.states[-1].position))

    def close(self):
        self.page.close()
        self.probe.close()
        results = [process.stop() for process in (self.panel, self.simulator)]
        for code, err in results:
            assert code == 0 and 'Traceback' not in err, err[-3000:]


@pytest.fixture(scope='module')
def browser():
    """Yield Debian's Chromium, headless, with WebGL from SwiftShader; skip without it."""
    if not os.path.exists(CHROMIUM):
        pytest.skip(f'the browser tests need {CHROMIUM}; install it with: '
                    'sudo apt-get install chromium')
    playwright_api = pytest.importorskip('playwright.sync_api')
    with playwright_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=CHROMIUM,
            args=['--use-angle=swiftshader', '--enable-unsafe-swiftshader'])
        yield chromium
        chromium.close()


@pytest.fixture(scope='module')
def session(browser, tmp_path_factory):
    """Yield one Session for the module's tests, in a Context of its own."""
    context = rclpy.Context()
    rclpy.init(context=context)
    live = Session(browser, context, str(tmp_path_factory.mktemp('panel')))
    try:
        yield live
    finally:
        live.close()
        rclpy.try_shutdown(context=context)


PUMA = load_preset('puma560')


def test_the_page_shows_every_joint_the_buttons_and_the_robot(session):
    page = session.page
    for name in PUMA.joint_names:
        page.locator(f'xpath=//label[normalize-space(text())="{name}"]').wait_for(timeout=STEP)
    for button in ('Home', 'Random', 'Set', 'Workspace', 'Save'):
        assert page.get_by_role('button', name=button, exact=True).is_visible()
    close_notices(page)
    green, red = cone_and_tool_pixels(picture_when(
        page, lambda picture: min(np.subtract(cone_and_tool_pixels(picture), (50, 10))) > 0))
    assert green > 50, f'no green cone drawn ({green} pixels)'
    assert red > 10, f'no red end effector drawn ({red} pixels)'


def test_typing_into_a_box_moves_that_joint_and_past_a_limit_ends_at_it(session):
    page, before = session.page, session.state()
    type_into(page, 'joint2', 30)
    assert wait_until(lambda: abs(session.state()['joint2'] - math.radians(30)) < 1e-6,
                      probe=session.probe)
    moved = session.state()
    assert all(moved[n] == before[n] for n in PUMA.joint_names if n != 'joint2')
    type_into(page, 'joint1', 999)
    upper = float(PUMA.upper[0])
    assert wait_until(lambda: abs(session.state()['joint1'] - upper) < 1e-9,
                      probe=session.probe)
    assert wait_until(lambda: abs(shown_value(page, 'joint1') - math.degrees(upper)) < 0.01)


def test_typing_at_a_persons_pace_into_the_box_of_a_moving_joint_keeps_what_is_typed(session):
    # With a speed limit the joint moves toward each keystroke's number for seconds (-4, then
    # -45); the box must keep what the person types, not take the moving joint's values.
    page, probe = session.page, session.probe
    probe.command_and_wait(['joint3'], [math.radians(40)])  # far from -4: still moving
    assert all(result.successful for result in probe.set_parameters(max_joint_velocity=0.2))
    try:
        # as a person does, start typing once the box shows where the joint is
        assert wait_until(lambda: shown_value(page, 'joint3') == 40.0)
        type_into(page, 'joint3', -45, delay=400)
        assert wait_until(lambda: abs(session.state()['joint3'] - math.radians(-45)) < 1e-6,
                          probe=probe), (math.degrees(session.state()['joint3']),
                                         shown_value(page, 'joint3'))
        assert wait_until(lambda: shown_value(page, 'joint3') == -45.0), \
            shown_value(page, 'joint3')
    finally:
        assert all(result.successful for result in probe.set_parameters(max_joint_velocity=0.0))


def test_random_and_home_move_the_robot_and_the_controls_and_readout_follow(session):
    page = session.page
    for button, check in (('Random', lambda q, before: not np.array_equal(q, before)),
                          ('Home', lambda q, before: np.all(q == PUMA.home))):
        # the node is shared: the state before the click is whatever the last test left
        before = np.array(list(session.state().values()))
        page.get_by_role('button', name=button, exact=True).click()
        assert wait_until(lambda: check(np.array(list(session.state().values())), before),
                          probe=session.probe), button
        q = session.state()
        # a slider shows its value to its step, 0.1 degree: within half a step
        assert wait_until(lambda: all(abs(shown_value(page, n) - math.degrees(q[n])) <= 0.05001
                                      for n in PUMA.joint_names)), (
            button, [shown_value(page, n) for n in PUMA.joint_names],
            [math.degrees(q[n]) for n in PUMA.joint_names])
        x = PUMA.fk(np.array([q[n] for n in PUMA.joint_names]))[0, 3]
        assert wait_until(lambda: f'{x:.3f}' in page.locator('table').last.inner_text()
                          .replace('\u2212', '-')), button
        page.get_by_text(f'{button.lower()}: joint1=').wait_for(timeout=STEP)


def test_a_command_from_another_node_moves_the_controls(session):
    q = np.radians([10.0, 20.0, -30.0, 40.0, -50.0, 60.0])
    session.probe.command_and_wait(PUMA.joint_names, q)
    assert wait_until(lambda: all(abs(shown_value(session.page, n) - math.degrees(v)) < 0.01
                                  for n, v in zip(PUMA.joint_names, q)))


def test_the_solutions_of_the_pose_are_counted_and_a_person_steps_the_arm_through_them(
        session):
    page, probe = session.page, session.probe
    q = np.radians([20.0, 30.0, -60.0, 10.0, 40.0, 30.0])
    probe.command_and_wait(PUMA.joint_names, q)
    solutions = PUMA.ik_all(PUMA.fk(q))
    words = f'{len(solutions)} solutions of this pose; the robot is at '
    page.get_by_text(words).wait_for(timeout=STEP)
    shown = page.get_by_text(words).inner_text()
    page.get_by_role('button', name='Next solution', exact=True).click()

    def at_another_solution():
        now = np.array([session.state()[n] for n in PUMA.joint_names])
        return (not np.allclose(now, q, atol=1e-6)
                and np.allclose(PUMA.fk(now), PUMA.fk(q), rtol=0.0, atol=1e-9))
    assert wait_until(at_another_solution, probe=session.probe)
    assert wait_until(lambda: page.get_by_text(words).inner_text() != shown), shown
    page.get_by_role('button', name='Previous solution', exact=True).click()
    assert wait_until(lambda: np.allclose([session.state()[n] for n in PUMA.joint_names], q,
                                          rtol=0.0, atol=1e-9), probe=session.probe)


def test_an_idle_panel_sends_no_command(session):
    session.probe.spin_for(0.5)
    session.panel_commands.clear()
    assert session.probe.call('random').success  # the robot moves; the panel follows
    session.probe.spin_for(2.0)
    assert session.panel_commands == []


def test_the_screenshot_differs_where_the_robot_moved(session):
    page = session.page
    close_notices(page)
    session.probe.command_and_wait(PUMA.joint_names, np.zeros(6))
    time.sleep(1.5)
    before = screenshot(page)
    session.probe.command_and_wait(['joint1', 'joint2'], [math.radians(120), math.radians(60)])

    def changed_from_before(picture):
        return np.any(np.abs(picture - before) > 0.1, axis=2)

    changed = changed_from_before(picture_when(
        page, lambda picture: changed_from_before(picture)[:, :950].sum() > 500))
    assert changed[:, :950].sum() > 500, 'the view did not change'
    # the change is where the arm is, not the whole view (as a camera that moved would be)
    assert changed[:, :950].mean() < 0.3


def test_workspace_and_save_answer_and_the_cloud_shows_behind_its_toggle(session):
    page = session.page
    page.get_by_role('button', name='Workspace', exact=True).click()
    page.get_by_text('workspace: 3000 samples; bounding box (m):').wait_for(timeout=STEP)
    assert session.probe.spin_until(lambda: session.probe.workspaces)
    close_notices(page)
    time.sleep(1.5)
    shown = screenshot(page)
    page.get_by_label('Show workspace').uncheck()

    def hidden_pixels(picture):
        return int(np.any(np.abs(shown - picture) > 0.1, axis=2)[:, :950].sum())

    hidden = hidden_pixels(picture_when(page, lambda picture: hidden_pixels(picture) > 200))
    assert hidden > 200, f'{hidden} pixels changed when the cloud was hidden'
    page.get_by_label('Show workspace').check()
    page.get_by_role('button', name='Save', exact=True).click()
    page.get_by_text(session.save_path).wait_for(timeout=STEP)
    assert load_preset(session.save_path) == PUMA


def test_dragging_the_gizmo_at_the_tool_publishes_target_pose_and_the_arm_follows(session):
    page, probe = session.page, session.probe
    targets = []
    probe.node.create_subscription(PoseStamped, 'target_pose', targets.append, 100)
    q = [0.0, 0.5, -1.0, 0.0, 0.5, 0.0]
    probe.command_and_wait(PUMA.joint_names, q)
    close_notices(page)
    # the readout and the gizmo move together: once the readout shows the tool, the gizmo is
    # there in the first two pictures alike
    x_tool = PUMA.fk(np.array(q))[0, 3]
    assert wait_until(lambda: f'{x_tool:.3f}' in page.locator('table').last.inner_text()
                      .replace('\u2212', '-'))
    pictures = []

    def gizmo_still(picture):
        pictures.append(gizmo_pixels(picture))
        return len(pictures) > 1 and len(pictures[-1][0]) > 20 and all(
            np.array_equal(a, b) for a, b in zip(pictures[-1], pictures[-2]))

    picture_when(page, gizmo_still)
    rows, columns = pictures[-1]
    assert len(rows) > 20, 'no gizmo drawn at the tool'
    tip = np.argmax(columns)  # the arrow head, away from the wrist
    x, y = float(columns[tip] + 100 - 4), float(rows[tip])
    before = session.state()
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 9):  # along the arrow, at a person's pace
        page.mouse.move(x + 2 * step, y + step)
        probe.spin_for(0.05)
    page.mouse.up()
    assert probe.spin_until(lambda: targets and session.state() != before)
    count = None
    while count != len(targets):  # until the drag's last target has come
        count = len(targets)
        probe.spin_for(0.5)
    assert {message.header.frame_id for message in targets} == {'world'}
    start = PUMA.fk(np.array([before[n] for n in PUMA.joint_names]))
    last = pose_to_matrix(targets[-1].pose)
    np.testing.assert_allclose(last[:3, :3], start[:3, :3], atol=1e-9)  # the tool's own
    assert np.linalg.norm(last[:3, 3] - start[:3, 3]) > 0.005  # moved along the arrow
    # the arm followed: it stands at one of the targets (the last it could reach) exactly
    assert probe.spin_until(lambda: probe.poses and any(
        np.allclose(pose_to_matrix(probe.poses[-1].pose), pose_to_matrix(t.pose), atol=1e-6)
        for t in targets[1:])), session.simulator.stderr()[-600:]


def test_a_bad_table_edit_is_refused_with_the_reason_and_the_robot_stays(session):
    page = session.page
    description = session.probe.descriptions[-1].data if session.probe.descriptions else None
    page.get_by_text('D-H table').click()
    page.get_by_text('Row 2: joint2').click()
    type_into(page, 'min (°)', 500, folder='Row 2: joint2')
    page.get_by_role('button', name='Set', exact=True).click()
    answer = page.locator('p', has_text='refused').first
    answer.wait_for(timeout=STEP)
    assert re.search(r'refused.*joint2', answer.inner_text()), answer.inner_text()
    session.probe.spin_for(0.5)
    if description is not None:
        assert session.probe.descriptions[-1].data == description


def test_preset_then_set_draws_the_new_robot_with_its_own_joints(session):
    page = session.page
    scara = load_preset('scara')
    page.get_by_role('combobox', name='Preset').click()
    page.get_by_role('option', name='scara', exact=True).click()
    page.get_by_text('preset scara: the table is filled').wait_for(timeout=STEP)
    page.get_by_role('button', name='Set', exact=True).click()
    wait_for_text(page, 'set: Robot(4 joints')
    for name in scara.joint_names:
        page.locator(f'xpath=//label[normalize-space(text())="{name}"]').wait_for(timeout=STEP)
    assert session.probe.spin_until(lambda: len(session.state()) == scara.dof)
    assert list(session.state()) == list(scara.joint_names)


def test_a_row_added_and_set_makes_a_robot_with_one_more_joint(session):
    page = session.page
    joints = list(session.state())
    page.get_by_role('button', name='Add row', exact=True).click()
    row = f'Row {len(joints) + 1}: joint{len(joints) + 1}'
    page.get_by_text(row).wait_for(timeout=STEP)
    rows = page.get_by_text(re.compile(r'^Row \d+: '))
    assert wait_until(lambda: rows.count() == len(joints) + 1), rows.all_inner_texts()
    page.get_by_role('button', name='Set', exact=True).click()
    wait_for_text(page, f'set: Robot({len(joints) + 1} joints')
    assert session.probe.spin_until(lambda: len(session.state()) == len(joints) + 1)
    page.get_by_role('button', name='Remove row', exact=True).click()
    page.get_by_text(row).wait_for(state='detached', timeout=STEP)
    page.get_by_role('button', name='Set', exact=True).click()
    assert session.probe.spin_until(lambda: list(session.state()) == joints, 20.0)


def test_the_page_requests_nothing_from_outside_127_0_0_1(session):
    hosts = {re.match(r'\w+://([^/]+)', url)[1] for url in session.requests
             if re.match(r'\w+://', url)}
    assert hosts and all(host.startswith('127.0.0.1:') for host in hosts), hosts


def test_the_page_waits_for_the_node_and_recovers_when_it_restarts(browser):
    context = rclpy.Context()
    rclpy.init(context=context)
    panel = PanelProcess(free_port(), '-r', '__ns:=/lonely')
    page = browser.new_page()
    simulator = None
    try:
        assert wait_until(lambda: 'open http://' in panel.stdout(), 30.0), panel.stderr()
        page.goto(panel.url)
        page.get_by_text('waiting for dh_sim_node in /lonely').wait_for(timeout=FIRST_FRAME)
        second = browser.new_page()  # several browsers at once
        second.goto(panel.url)
        second.get_by_text('waiting for dh_sim_node in /lonely').wait_for(timeout=FIRST_FRAME)
        simulator = Simulator('-p', 'preset:=scara', '-r', '__ns:=/lonely')
        for view in (page, second):
            view.get_by_text('connected to /lonely/dh_sim_node').wait_for(timeout=FIRST_FRAME)
            view.locator('xpath=//label[normalize-space(text())="joint1"]').wait_for(
                timeout=STEP)
        second.close()
        assert simulator.stop()[0] == 0
        page.get_by_text('waiting for dh_sim_node in /lonely').wait_for(timeout=STEP)
        simulator = Simulator('-p', 'preset:=puma560', '-r', '__ns:=/lonely')
        page.get_by_text('connected to /lonely/dh_sim_node').wait_for(timeout=FIRST_FRAME)
        page.locator('xpath=//label[normalize-space(text())="joint6"]').wait_for(timeout=STEP)
    finally:
        page.close()
        if simulator is not None:
            simulator.stop()
        code, err = panel.stop()
        rclpy.try_shutdown(context=context)
    assert code == 0 and 'Traceback' not in err, err[-3000:]


def test_serving_beyond_loopback_warns_that_anyone_can_move_the_robot():
    panel = PanelProcess.on_host('0.0.0.0', free_port())
    assert wait_until(lambda: 'open http://0.0.0.0:' in panel.stdout(), 30.0), panel.stderr()
    code, err = panel.stop()
    assert code == 0 and 'Traceback' not in err, err
    assert re.search(r'serving on 0\.0\.0\.0: anyone who can reach port \d+ can move the '
                     'robot', err), err


def test_a_port_in_use_is_said_and_the_next_free_one_is_served():
    import socket
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        panel = PanelProcess(port)
        assert wait_until(lambda: 'open http://' in panel.stdout(), 30.0), panel.stderr()
        served = int(re.search(r'open http://127\.0\.0\.1:(\d+)', panel.stdout())[1])
        code, err = panel.stop()
    assert served != port and code == 0, err
    assert f'port {port} is in use; serving on {served}' in err, err


def test_obstacles_are_drawn_and_the_links_in_one_turn_red(session):
    page, probe = session.page, session.probe
    obstacles = probe.node.create_publisher(MarkerArray, 'obstacles', OBSTACLES)
    cube = Marker(type=Marker.CUBE, action=Marker.ADD, ns='cell', id=1)
    cube.header.frame_id = 'world'
    cube.pose.position.x, cube.pose.position.z = 0.4, 0.2  # above the upper arm at home
    cube.pose.orientation.w = 1.0
    cube.scale.x = cube.scale.y = cube.scale.z = 0.12
    cube.color.r, cube.color.g, cube.color.a = 1.0, 0.85, 1.0  # a yellow nothing else is

    def go(q):
        probe.send(PUMA.joint_names, q)
        assert probe.spin_until(lambda: probe.states and len(probe.states[-1].position) == 6
                                and np.allclose(probe.states[-1].position, q, rtol=0.0,
                                                atol=1e-12))
    # the Puma again, whatever the tests before made of the table
    assert probe.set_parameters(preset='puma560')[0].successful
    assert probe.spin_until(lambda: False, 0.5) or probe.call('set').success
    go(PUMA.home)
    close_notices(page)

    def yellow(picture):  # the cube's three shaded faces, and nothing grey or white
        r, g, b = np.moveaxis(picture[:, :950], 2, 0)
        return int(((r > 0.6) & (g > 0.55) & (b < 0.7 * g) & (r - b > 0.3)).sum())

    def red(picture):  # COLLIDING_RED as viser's lines show it: a light red, (0.95, 0.45, 0.42)
        r, g, b = np.moveaxis(picture[:, :950], 2, 0)
        return int(((r > 0.88) & (g > 0.3) & (g < 0.6) & (np.abs(g - b) < 0.08)).sum())
    before = screenshot(page)
    obstacles.publish(MarkerArray(markers=[cube]))
    drawn = picture_when(page, lambda picture: yellow(picture) > yellow(before) + 1000)
    assert yellow(drawn) > yellow(before) + 1000, 'the obstacle was not drawn'
    go([0.0, 0.42, 0.0, 0.0, 0.0, 0.0])  # into it
    reddened = picture_when(page, lambda picture: red(picture) > red(drawn) + 100)
    assert red(reddened) > red(drawn) + 100, 'the colliding links did not turn red'
    obstacles.publish(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))
    go(PUMA.home)
    cleared = picture_when(page, lambda picture: yellow(picture) <= yellow(before) + 100)
    assert yellow(cleared) <= yellow(before) + 100, 'the deleted obstacle stayed'
    probe.node.destroy_publisher(obstacles)

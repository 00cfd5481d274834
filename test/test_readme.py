"""
The README's shell blocks, run as written in a clean environment, as a newcomer pastes them.

Each ```sh block carries a ``<!-- test_readme: KIND -->`` line saying how it is checked:

- ``output``: each ``$ `` line is run, and what it prints is the text shown under it;
- ``runs beside a dh_sim_node``: each line is run, beside a node this test starts, and exits 0;
- ``serves``: each line is a program that runs until Ctrl-C: it is started, says it is up,
  and ends on Ctrl-C (SIGINT) with exit code 0; a page's port is replaced by a free one;
- ``desktop``: a desktop ROS install's ``ros2`` lines, which cannot run on the PyPI route;
- ``not run: REASON``.

The environment is ``env -i`` with HOME (a fresh one) and PATH only, plus this run's own
ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, which keep tests apart; the
working folder holds nothing but ``install``, the tree ``make build`` made.
"""

import os
import re
import signal
import subprocess
import sys
import time

from ament_index_python.packages import get_package_prefix
import pytest
from ros_harness import end_with_parent, free_port, Simulator

pytestmark = pytest.mark.ros

README = os.path.join(os.path.dirname(__file__), '..', 'README.md')
INSTALL = os.path.dirname(get_package_prefix('dh_robot_sim'))
BLOCK = re.compile(r'<!-- test_readme: (?P<kind>[^>]*?) -->\n```sh\n(?P<body>.*?)```', re.S)
UP = {'dh_sim_node': 'commands on', 'dh_sim_panel': 'open http://', 'dh_sim_run': 'open http://'}
RUN_TIMEOUT = 120.0  # s for a line that runs to its end
UP_TIMEOUT = 60.0  # s for a program to say it is up


def readme_blocks():
    """Return [(kind, body)] of the README's sh blocks; fail on a block without its kind."""
    with open(README, encoding='utf-8') as stream:
        text = stream.read()
    blocks = [(match['kind'], match['body']) for match in BLOCK.finditer(text)]
    assert len(blocks) == text.count('```sh\n'), 'a ```sh block has no <!-- test_readme: -->'
    return blocks


def blocks_of(kind):
    return [body for block_kind, body in readme_blocks() if block_kind == kind]


def command_lines(body):
    return [line for line in body.splitlines() if line.strip()]


@pytest.fixture
def terminal(tmp_path):
    """Return (working folder, environment) of a fresh terminal at a repository's root."""
    home = tmp_path / 'home'
    home.mkdir()
    root = tmp_path / 'root'
    root.mkdir()
    (root / 'install').symlink_to(INSTALL)
    environment = {'HOME': str(home), 'PATH': '/usr/local/bin:/usr/bin:/bin',
                   'ROS_DOMAIN_ID': os.environ['ROS_DOMAIN_ID'],
                   'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    return root, environment


def run_line(line, terminal):
    folder, environment = terminal
    return subprocess.run(['bash', '-c', line], cwd=folder, env=environment, text=True,
                          capture_output=True, timeout=RUN_TIMEOUT)


def test_every_sh_block_says_how_it_is_checked_and_the_routes_are_marked():
    kinds = [kind for kind, _ in readme_blocks()]
    assert set(kinds) <= {'output', 'runs beside a dh_sim_node', 'serves', 'desktop'} | {
        kind for kind in kinds if re.fullmatch(r'not run: \S.*', kind)}, kinds
    assert 'output' in kinds and 'serves' in kinds and 'desktop' in kinds
    for body in blocks_of('desktop'):  # only what needs the ros2 CLI or a ROS workspace
        assert any(line.startswith('ros2 ') for line in command_lines(body)), body
    for kind in ('output', 'runs beside a dh_sim_node', 'serves'):
        for body in blocks_of(kind):
            assert 'ros2 ' not in body, body


def test_output_blocks_print_what_they_show(terminal):
    for body in blocks_of('output'):
        commands = re.split(r'^\$ ', body, flags=re.M)[1:]
        assert commands, body
        for command in commands:
            line, _, shown = command.partition('\n')
            result = run_line(line, terminal)
            assert result.returncode == 0, (line, result.stderr)
            assert result.stdout.rstrip('\n') == shown.rstrip('\n'), (line, result.stdout)


def test_blocks_that_run_beside_a_node_exit_0_and_write_what_they_name(terminal):
    simulator = Simulator('-p', 'preset:=puma560')
    try:
        for body in blocks_of('runs beside a dh_sim_node'):
            for line in command_lines(body):
                result = run_line(line, terminal)
                assert result.returncode == 0, (line, result.stderr[-2000:])
                assert 'Traceback' not in result.stderr, result.stderr
                for output in re.findall(r'--output (\S+)', line):
                    assert (terminal[0] / output).stat().st_size > 0, line
    finally:
        code, err = simulator.stop()
    assert code == 0, err[-2000:]


def with_free_port(line):
    """Return ``line`` with the page it serves on a free port, not the one written."""
    port = str(free_port())
    if '--port ' in line:
        return re.sub(r'--port \d+', f'--port {port}', line)
    if re.search(r'/(dh_sim_panel|dh_sim_run)\b', line):
        return re.sub(r'^(\S+)', rf'\1 --port {port}', line)
    return line


def test_serving_blocks_start_say_they_are_up_and_end_on_ctrl_c(terminal):
    folder, environment = terminal
    for body in blocks_of('serves'):
        for line in command_lines(body):
            program = os.path.basename(line.split()[0])
            log = folder / f'{program}.log'
            with open(log, 'w') as output:
                process = subprocess.Popen(
                    ['bash', '-c', f'exec {with_free_port(line)}'], cwd=folder,
                    env=environment, stdout=output, stderr=subprocess.STDOUT,
                    preexec_fn=end_with_parent)
            try:
                deadline = time.monotonic() + UP_TIMEOUT
                while UP[program] not in log.read_text() and time.monotonic() < deadline:
                    assert process.poll() is None, (line, log.read_text()[-2000:])
                    time.sleep(0.2)
                assert UP[program] in log.read_text(), (line, log.read_text()[-2000:])
            finally:
                if process.poll() is None:
                    process.send_signal(signal.SIGINT)
                try:
                    process.wait(timeout=15.0)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
            assert process.returncode == 0, (line, log.read_text()[-2000:])
            assert 'Traceback' not in log.read_text(), log.read_text()


def test_a_program_without_its_environment_says_what_to_do_in_one_line(terminal):
    # python -S: no site-packages, so neither numpy nor ROS 2: what a wrong Python gives
    fk = os.path.join('install', 'dh_robot_sim', 'lib', 'dh_robot_sim', 'dh_sim_fk')
    result = run_line(f'{sys.executable} -S {fk} --list', terminal)
    assert result.returncode == 1 and 'Traceback' not in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert 'dh_sim_fk: cannot start' in result.stderr and 'make build' in result.stderr


def test_each_program_runs_with_the_python_of_the_distro_built_last():
    # install/ is shared by the distros: a program naming the other venv's Python fails
    for program in UP:
        with open(os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim',
                               program)) as stream:
            assert stream.readline().strip() == f'#!{sys.executable}', program


def test_the_moveit_controllers_file_names_the_nodes_action_and_the_pumas_joints():
    import yaml
    from dh_robot_sim import load_preset
    from dh_robot_sim.parameters import PARAMETER_SPECS
    with open(README, encoding='utf-8') as stream:
        text = stream.read()
    section = text[text.index('### Driving it with MoveIt'):]
    block = section[section.index('```yaml\n') + 8:section.index('```\n', 1)]
    manager = yaml.safe_load(block)['moveit_simple_controller_manager']
    name = PARAMETER_SPECS['controller_name'].default
    assert manager['controller_names'] == [name]
    controller = manager[name]
    assert (controller['type'], controller['action_ns'], controller['default']) == (
        'FollowJointTrajectory', 'follow_joint_trajectory', True)
    assert controller['joints'] == list(load_preset('puma560').joint_names)

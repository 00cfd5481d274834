"""
The pages' shell blocks run as written, the tour's programs, the links and the words.

The ```sh blocks of README.md and of every doc/*.md page run as written in a clean
environment, as a newcomer pastes them.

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

The tour's python blocks run beside a node and print what the text after them says; every
relative link resolves to a file, and every #anchor to a heading of it; and no page speaks of
the history of the work (issue numbers, sessions, rounds), only of the product as it is.
"""

import glob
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

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), '..'))
README = os.path.join(ROOT, 'README.md')
PAGES = [README] + sorted(glob.glob(os.path.join(ROOT, 'doc', '*.md')))
FRONT_PAGE_LINES = 250
INSTALL = os.path.dirname(get_package_prefix('dh_robot_sim'))
BLOCK = re.compile(r'<!-- test_readme: (?P<kind>[^>]*?) -->\n```sh\n(?P<body>.*?)```', re.S)
UP = {'dh_sim_node': 'commands on', 'dh_sim_panel': 'open http://', 'dh_sim_run': 'open http://'}
RUN_TIMEOUT = 120.0  # s for a line that runs to its end
UP_TIMEOUT = 60.0  # s for a program to say it is up


def read(path):
    with open(path, encoding='utf-8') as stream:
        return stream.read()


def blocks_in(path):
    """Return [(kind, body)] of one page's sh blocks; fail on a block without its kind."""
    text = read(path)
    blocks = [(match['kind'], match['body']) for match in BLOCK.finditer(text)]
    assert len(blocks) == text.count('```sh\n'), \
        f'{os.path.relpath(path, ROOT)}: a ```sh block has no <!-- test_readme: -->'
    return blocks


def readme_blocks():
    """Return [(kind, body)] of the sh blocks of README.md and of every doc/*.md page."""
    return [block for path in PAGES for block in blocks_in(path)]


FENCE = re.compile(r'^```.*?^```[^\n]*$', re.S | re.M)
HEADING = re.compile(r'^(#{1,6}) +(.+?) *#* *$', re.M)


def blank(match):
    return re.sub(r'[^\n]', ' ', match[0])


def without_code(text):
    """Return ``text`` with its fenced blocks and inline code spans blanked, offsets kept."""
    return re.sub(r'`[^`\n]*`', blank, FENCE.sub(blank, text))


def headings(path):
    """Return [(level, title)] of a page's headings, outside code."""
    return [(len(match[1]), match[2]) for match in HEADING.finditer(FENCE.sub(blank, read(path)))]


def section_of(title):
    """Return the one section titled ``title`` in the pages: its heading to the next one."""
    found = []
    for path in PAGES:
        text = read(path)
        for match in re.finditer(rf'^(#+) {re.escape(title)}\n', text, flags=re.M):
            rest = text[match.end():]
            end = re.search(rf'^#{{1,{len(match[1])}}} ', without_code(rest), flags=re.M)
            found.append(text[match.start():match.end() + (end.start() if end else len(rest))])
    assert len(found) == 1, (title, len(found))
    return found[0]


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


def test_a_program_without_its_environment_says_what_to_do_in_one_line(terminal, tmp_path):
    # an empty venv's Python: neither numpy nor ROS 2, what a wrong Python gives
    bare = tmp_path / 'bare'
    subprocess.run([sys.executable, '-m', 'venv', '--without-pip', str(bare)], check=True,
                   timeout=RUN_TIMEOUT)
    fk = os.path.join('install', 'dh_robot_sim', 'lib', 'dh_robot_sim', 'dh_sim_fk')
    result = run_line(f'{bare}/bin/python {fk} --list', terminal)
    assert result.returncode == 1 and 'Traceback' not in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert 'dh_sim_fk: cannot start' in result.stderr and 'make build' in result.stderr


def test_each_program_runs_with_the_python_of_the_distro_built_last():
    # install/ is shared by the distros: a program naming the other venv's Python fails
    for program in UP:
        with open(os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim',
                               program)) as stream:
            # -S: the program takes in the site folder itself, once its signal handlers are set
            assert stream.readline().strip() == f'#!{sys.executable} -S', program


def test_the_moveit_controllers_file_names_the_nodes_action_and_the_pumas_joints():
    import yaml
    from dh_robot_sim import load_preset
    from dh_robot_sim.parameters import PARAMETER_SPECS
    section = section_of('Driving it with MoveIt')
    block = section[section.index('```yaml\n') + 8:section.index('```\n', 1)]
    manager = yaml.safe_load(block)['moveit_simple_controller_manager']
    name = PARAMETER_SPECS['controller_name'].default
    assert manager['controller_names'] == [name]
    controller = manager[name]
    assert (controller['type'], controller['action_ns'], controller['default']) == (
        'FollowJointTrajectory', 'follow_joint_trajectory', True)
    assert controller['joints'] == list(load_preset('puma560').joint_names)


def test_the_front_page_is_short_and_links_to_every_doc_page():
    text = read(README)
    assert len(text.splitlines()) <= FRONT_PAGE_LINES
    assert '![' in text and 'doc/images/panel.png' in text
    linked = {os.path.normpath(os.path.join(ROOT, target)) for target in links(text)}
    assert set(PAGES[1:]) <= linked, sorted(set(PAGES[1:]) - linked)


def slug(title):
    """Return GitHub's anchor of a heading: lower case, no punctuation, '-' for spaces."""
    return re.sub(r'[^\w\- ]', '', title.strip().lower().replace('`', '')).replace(' ', '-')


def anchors(path):
    made = {}
    for _, title in headings(path):
        base = slug(title)
        made[base] = made.get(base, -1) + 1
    return {base if n == 0 else f'{base}-{k}' for base, n in made.items()
            for k in range(n + 1)}


def links(text):
    """Return the relative targets of the Markdown links and images of ``text``."""
    targets = re.findall(r'!?\[[^\]]*\]\(([^)\s]+)(?: "[^"]*")?\)', without_code(text))
    return [target for target in targets if not re.match(r'[a-z][a-z0-9+.-]*:', target)]


def test_every_relative_link_names_a_file_and_every_anchor_a_heading():
    checked = 0
    for page in PAGES:
        for target in links(read(page)):
            path, _, anchor = target.partition('#')
            resolved = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path \
                else page
            assert os.path.exists(resolved), (os.path.relpath(page, ROOT), target)
            if anchor:
                assert resolved.endswith('.md'), (os.path.relpath(page, ROOT), target)
                assert anchor in anchors(resolved), (os.path.relpath(page, ROOT), target,
                                                     sorted(anchors(resolved)))
            checked += 1
    assert checked > 20


def test_the_slugs_are_githubs():
    assert slug('Services (std_srvs/Trigger, private)') == 'services-std_srvstrigger-private'
    assert slug('The controller interface (FollowJointTrajectory)') == \
        'the-controller-interface-followjointtrajectory'
    assert slug('`collision_check` and `stop`') == 'collision_check-and-stop'


# Words about the history of the work, not the product: issue numbers, sessions, rounds,
# runs of the work and "before" figures. Precise, so that the product's own words (a process
# "session of its own", "before the node sees it") never match.
HISTORY = [re.compile(pattern, re.I | re.M) for pattern in (
    r'(?<![\w&/])#\d+\b',                                  # an issue: #12, (#24)
    r"\b(this|that|last|previous|next|the|an earlier|earlier) sessions?('s)?\b",
    r'\bsessions? \d+\b',                                   # session 3
    r'\bbefore (this |the |that |a )?((first|second|third|last|previous) )?'
    r'(session|round|hardening|rework|change|fix)',
    r'\b(first|second|third|last|next|previous|earlier|hardening) rounds?\b',
    r'\bround (one|two|three|four|five|\d+)\b',
    r'\b(this|that|earlier|previous|the last|last) runs? of the work\b',
    r'\b(in|over|from) (this|that|earlier|previous|the last) runs?\b',
    r'\bearlier runs\b',
    r'\bused to (be|take|make|lose|give|cost)\b',
    r'^\|.*\|\s*before\s*\|',                               # a "before" column
    r'\bno longer\b',
)]


def history_in(text):
    """Return the words of ``text`` (outside code) that speak of the history of the work."""
    prose = without_code(text)
    return [match[0] for pattern in HISTORY for match in pattern.finditer(prose)]


def test_no_page_speaks_of_the_history_of_the_work():
    for page in PAGES:
        assert history_in(read(page)) == [], os.path.relpath(page, ROOT)


def test_the_history_check_catches_history_and_leaves_the_products_words():
    for history in ('the figures (#24) are', 'see #12', "over this session's runs",
                    'once, the session before', 'in session 3', 'before the second hardening',
                    'round two', 'the second hardening round', 'where earlier runs lost',
                    '| while | longest gap | before |', 'this run of the work'):
        assert history_in(history), history
    for product in ('the worker runs in a session of its own (setsid)', 'before the node sees '
                    'it', 'a second run reuses the venv', 'over three runs 1.20–1.24×',
                    '`#include <x>`', 'see [it](#what-is-left)', 'refused before it is opened',
                    'every run takes a private ROS_DOMAIN_ID', '```\n# 12 #3\n```'):
        assert not history_in(product), product


def tour_programs():
    """Return [(source, what the text after it says it prints)] of the tour's python blocks."""
    section = section_of('A short tour')
    programs = []
    for match in re.finditer(r'```python\n(.*?)```\n', section, flags=re.S):
        after = section[match.end():]
        said = re.search(r'prints `([^`]+)`', after[:after.find('```')], flags=re.S)
        assert said, match[1][:200]
        programs.append((match[1], ' '.join(said[1].split())))
    return programs


def test_the_tours_programs_run_beside_a_node_and_print_what_it_says(tmp_path):
    programs = tour_programs()
    assert len(programs) == 2 and 'FollowJointTrajectory' in programs[1][0]
    simulator = Simulator('-p', 'preset:=puma560')
    try:
        for k, (source, said) in enumerate(programs):
            script = tmp_path / f'tour{k}.py'
            script.write_text(source)
            result = subprocess.run([sys.executable, str(script)], cwd=tmp_path, text=True,
                                    capture_output=True, timeout=RUN_TIMEOUT)
            assert result.returncode == 0, (source, result.stderr[-2000:])
            assert ' '.join(result.stdout.split()) == said, (result.stdout, said)
    finally:
        code, err = simulator.stop()
    assert code == 0, err[-2000:]

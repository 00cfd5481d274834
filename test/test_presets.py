"""Presets, params files and the parameter round trip."""

import os
import re

from dh_robot_sim import load_preset, PRESETS, Robot
from dh_robot_sim.kinematics import xyz_rpy_to_transform
from dh_robot_sim.parameters import robot_from_parameters, robot_to_parameters
from dh_robot_sim.presets import (_write_atomically, explicit_params_text, EXPLICIT_PRESETS,
                                  is_saved_robot, MAX_FILE_BYTES, MAX_SAVED_FILES,
                                  parameters_yaml,
                                  preset_directory, preset_parameters, preset_source,
                                  read_parameter_file, save_header, save_parameters_file,
                                  save_target, Saves, source_line,
                                  write_explicit_params_files, write_parameters_file)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
import yaml

SEED_PRESETS = ('default', 'puma560', 'example1', 'example2', 'example3')
CONFIG = os.path.join(os.path.dirname(__file__), '..', 'config')


def test_every_preset_file_is_listed_and_names_its_source():
    files = sorted(f[:-5] for f in os.listdir(preset_directory()) if f.endswith('.yaml'))
    assert files == sorted(PRESETS)
    for name in PRESETS:
        source = preset_source(name)
        # a document (an author or a maker, and a title) and where in it
        assert len(source) > 30, (name, source)
    assert preset_source('ur5e').startswith('Universal Robots, "DH Parameters for calculations')
    assert 'UR5e table' in preset_source('ur5e')
    assert 'derived here' in preset_source('iiwa14')


@pytest.mark.parametrize('name, kinds', [
    ('example1', 'RPR'), ('example2', 'RPPR'), ('example3', 'RRRRRR'), ('stanford', 'RRPRRR'),
    ('scara', 'RRPR'), ('cylindrical', 'RPP'), ('planar_3r', 'RRR'), ('puma560', 'RRRRRR')])
def test_preset_joint_types(name, kinds):
    robot = load_preset(name)
    assert ''.join('R' if r else 'P' for r in robot.is_revolute) == kinds


def test_one_preset_is_modified_dh():
    assert any(load_preset(name).convention == 'modified' for name in PRESETS)


def test_puma560_limits_in_degrees():
    robot = load_preset('puma560')
    np.testing.assert_allclose(np.degrees(robot.lower), [-160, -45, -225, -110, -100, -266])
    np.testing.assert_allclose(np.degrees(robot.upper), [160, 225, 45, 170, 100, 266])


@pytest.mark.parametrize('name', SEED_PRESETS)
def test_config_params_file_is_exactly_the_preset(name):
    path = os.path.join(CONFIG, f'{name}.yaml')
    assert robot_from_parameters(read_parameter_file(path)) == load_preset(name)
    assert load_preset(path) == load_preset(name)


@pytest.mark.parametrize('name', SEED_PRESETS)
def test_config_params_files_hold_no_integers(name):
    # rcl's params-file parser rejects a list that mixes 0 and 0.4318.
    with open(os.path.join(CONFIG, f'{name}.yaml')) as stream:
        params = yaml.safe_load(stream)['dh_sim_node']['ros__parameters']
    for key, value in params.items():
        if isinstance(value, list) and value and not isinstance(value[0], str):
            assert all(isinstance(v, float) for v in value), key


def test_bad_files_and_names(tmp_path):
    with pytest.raises(ValueError, match='unknown preset'):
        load_preset('nonsense')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('joint_types: [revolute\n')
    with pytest.raises(ValueError, match='not valid YAML'):
        load_preset(str(broken))
    with pytest.raises(ValueError, match='cannot read'):
        load_preset(str(tmp_path / 'missing.yaml'))


angles = st.floats(-3.0, 3.0, allow_subnormal=False)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(PRESETS), st.lists(angles, min_size=6, max_size=6))
def test_parameters_round_trip_through_a_params_file(tmp_path_factory, name, pose):
    preset = load_preset(name)
    robot = Robot(preset.joint_types, preset.theta, preset.d, preset.a, preset.alpha,
                  preset.lower, preset.upper, preset.joint_names, preset.convention,
                  base=xyz_rpy_to_transform(pose[:3], pose[3:]),
                  tool=xyz_rpy_to_transform(pose[3:], pose[:3]),
                  joint_offset=preset.joint_offset)
    path = write_parameters_file(robot, tmp_path_factory.mktemp('p') / 'robot.yaml')
    again = robot_from_parameters(read_parameter_file(path))
    assert again.joint_names == robot.joint_names and again.convention == robot.convention
    assert again.joint_types == robot.joint_types
    for field in ('theta', 'd', 'a', 'alpha', 'lower', 'upper', 'joint_offset', 'home'):
        np.testing.assert_array_equal(getattr(again, field), getattr(robot, field), field)
    np.testing.assert_allclose(again.base, robot.base, atol=1e-12)
    np.testing.assert_allclose(again.tool, robot.tool, atol=1e-12)
    assert robot_to_parameters(again)['joint_types'] == list(robot.joint_types)
    assert 'ros__parameters' in parameters_yaml(robot)


@pytest.mark.parametrize('name', EXPLICIT_PRESETS)
def test_config_params_files_are_generated_from_the_presets(name):
    # one source: config/robots/<name>.yaml; `make params` writes config/<name>.yaml
    with open(os.path.join(CONFIG, f'{name}.yaml'), encoding='utf-8') as stream:
        assert stream.read() == explicit_params_text(name), 'run make params'


def test_save_target_names_the_file_after_the_robot():
    assert save_target('', 'puma560', '') == (
        'puma560', os.path.join('~', '.ros', 'dh_robot_sim', 'puma560.yaml'))
    assert save_target('', '/tmp/x/my_arm.yaml', '')[0] == 'my_arm'
    assert save_target('bench', 'puma560', '/tmp/a.yaml') == ('bench', '/tmp/a.yaml')
    assert save_target('', '', '')[0] == 'robot'


def test_a_failed_write_leaves_no_temporary_and_no_file(tmp_path):
    target = tmp_path / 'robot.yaml'
    with pytest.raises(ValueError, match='joint_types'):
        write_parameters_file({'joint_types': 'not a list'}, target)
    assert os.listdir(tmp_path) == []


def test_a_written_file_is_utf8_with_the_node_key_and_header(tmp_path):
    robot = load_preset('gen3')
    path = write_parameters_file(robot, tmp_path / 'g.yaml', node_name='/**',
                                 header='# gen3 \u00e9\n')
    text = open(path, encoding='utf-8').read()
    assert text.startswith('# gen3 \u00e9\n/**:\n  ros__parameters:\n    joint_names:')
    assert os.path.basename(path) == 'g.yaml' and os.listdir(tmp_path) == ['g.yaml']


def test_save_writes_new_files_and_its_own_saves_keeping_a_backup(tmp_path):
    puma, scara = load_preset('puma560'), load_preset('scara')
    path = tmp_path / 'new' / 'arm.yaml'
    assert save_parameters_file(puma, path, save_header('arm', puma)) == str(path)
    first = path.read_text()
    assert is_saved_robot(first) and load_preset(str(path)) == puma
    assert re.match(r'# arm: Robot\(6 joints RRRRRR, standard D-H\), saved by dh_sim_node '
                    r'~/save at \d{4}-\d\d-\d\dT\d\d:\d\d:\d\d[+-]\d\d:\d\d\.\n'
                    r'# Load it with --params-file or -p preset:=<this file>\.\n/\*\*:\n', first)
    save_parameters_file(scara, path, save_header('arm', scara))
    assert load_preset(str(path)) == scara
    assert (tmp_path / 'new' / 'arm.yaml.bak').read_text() == first  # nothing is lost
    save_parameters_file(puma, path, save_header('arm', puma))
    assert robot_from_parameters(read_parameter_file(str(path) + '.bak')) == scara
    assert sorted(os.listdir(tmp_path / 'new')) == ['arm.yaml', 'arm.yaml.bak']


@pytest.mark.parametrize('content', ['my notes\n', '', '# puma560: saved by hand\n',
                                     '# notes\n# x: Robot(1 joints R, standard D-H), saved by '
                                     'dh_sim_node ~/save at 2026-12-14.\n',
                                     'x' * (2 << 20), b'\xff\xfe'])
def test_save_refuses_a_file_it_did_not_write_naming_it(tmp_path, content):
    notes = tmp_path / 'notes.txt'
    if isinstance(content, bytes):
        notes.write_bytes(content)
    else:
        notes.write_text(content)
    before = notes.read_bytes()
    puma = load_preset('puma560')
    with pytest.raises(ValueError, match=f'{notes} exists and is not a robot saved by'):
        save_parameters_file(puma, notes, save_header('arm', puma))
    assert notes.read_bytes() == before and os.listdir(tmp_path) == ['notes.txt']


def test_save_refuses_folders_links_fifos_and_a_foreign_backup(tmp_path):
    puma = load_preset('puma560')
    header = save_header('arm', puma)
    (tmp_path / 'folder').mkdir()
    target = tmp_path / 'target.txt'
    target.write_text('precious')
    (tmp_path / 'link.yaml').symlink_to(target)
    os.mkfifo(tmp_path / 'fifo.yaml')
    for name in ('folder', 'link.yaml', 'fifo.yaml'):
        with pytest.raises(ValueError, match=f'{tmp_path / name} exists and is not'):
            save_parameters_file(puma, tmp_path / name, header)
    assert target.read_text() == 'precious'
    ours = tmp_path / 'ours.yaml'
    save_parameters_file(puma, ours, header)
    (tmp_path / 'ours.yaml.bak').write_text("someone else's file")
    with pytest.raises(ValueError, match=f'{ours}.bak exists and is not'):
        save_parameters_file(puma, ours, header)
    assert (tmp_path / 'ours.yaml.bak').read_text() == "someone else's file"
    assert load_preset(str(ours)) == puma


def test_a_preset_file_may_name_another_preset_but_not_itself(tmp_path, monkeypatch):
    alias = tmp_path / 'my_arm.yaml'
    alias.write_text('preset: puma560\n')
    assert load_preset(str(alias)) == load_preset('puma560')
    loop = tmp_path / 'loop.yaml'
    loop.write_text(f'preset: {loop}\n')
    with pytest.raises(ValueError, match='preset refers to itself'):
        load_preset(str(loop))
    monkeypatch.chdir(tmp_path)  # a bare file name is a path when it ends in .yaml or .yml
    (tmp_path / 'short.yml').write_text('preset: scara\n')
    assert load_preset('short.yml') == load_preset('scara')
    with pytest.raises(ValueError, match="unknown preset 'short', expected a .yaml or .yml "
                                         'file or one of default, puma560, example1'):
        load_preset('short')
    with pytest.raises(ValueError, match=f"^preset: unknown preset '{'x' * 100}', expected"):
        load_preset('x' * 150)  # quoted to its first 100 characters


def test_a_saved_mapping_writes_every_offset_even_an_empty_list(tmp_path):
    params = robot_to_parameters(load_preset('planar_3r'))
    params['joint_offset'] = []  # the node's parameter when the preset has no offsets
    text = parameters_yaml(params)
    assert 'joint_offset: [0.0, 0.0, 0.0]' in text  # rcl cannot type an empty list
    assert yaml.safe_load(text)['dh_sim_node']['ros__parameters']['joint_names'] == [
        'joint1', 'joint2', 'joint3']


def test_a_preset_must_be_a_small_regular_file(tmp_path):
    fifo = tmp_path / 'pipe.yaml'
    os.mkfifo(fifo)  # opening it for reading used to wait for a writer forever
    with pytest.raises(ValueError, match='pipe.yaml: not a regular file'):
        load_preset(str(fifo))
    (tmp_path / 'folder.yaml').mkdir()
    with pytest.raises(ValueError, match='folder.yaml: not a regular file'):
        load_preset(str(tmp_path / 'folder.yaml'))
    os.symlink('/dev/stdin', tmp_path / 'stdin.yaml')
    with pytest.raises(ValueError, match='stdin.yaml: not a regular file'):
        load_preset(str(tmp_path / 'stdin.yaml'))
    big = tmp_path / 'big.yaml'
    big.write_text('# ' + 'x' * (32 << 10) + '\n')
    with pytest.raises(ValueError, match='more than the 32,768 a preset file may have'):
        load_preset(str(big))


def test_presets_naming_each_other_are_followed_a_few_deep_never_in_a_cycle(tmp_path):
    a, b = tmp_path / 'a.yaml', tmp_path / 'b.yaml'
    a.write_text(f'preset: {b}\n')
    b.write_text(f'preset: {a}\n')  # used to end in a RecursionError
    with pytest.raises(ValueError, match='name each other in a cycle'):
        load_preset(str(a))
    chain = [tmp_path / f'c{k}.yaml' for k in range(12)]
    for here, onward in zip(chain, chain[1:]):
        here.write_text(f'preset: {onward}\n')
    chain[-1].write_text('preset: scara\n')
    with pytest.raises(ValueError, match='more than 8 deep'):
        load_preset(str(chain[0]))
    assert load_preset(str(chain[-4])) == load_preset('scara')


def test_the_source_is_its_comment_line_and_the_indented_ones_after_it():
    assert source_line(['# An arm.\n', '# Source: a book,\n', '#   page 3\n',
                        '# Limits: the maker\n', '#   manual\n', 'joint_types: []\n']) == \
        'a book, page 3'
    assert source_line(['# Source: one line\n', 'a: [1.0]\n', '# Source: not this\n']) == \
        'one line'
    assert source_line(['# no source\n', 'a: [1.0]\n']) == ''


def puma_text():
    with open(os.path.join(preset_directory(), 'puma560.yaml'), encoding='utf-8') as stream:
        return stream.read()


def test_a_file_of_exactly_the_size_limit_is_read_whole(tmp_path):
    path = tmp_path / 'padded.yaml'
    text = puma_text().rstrip('\n')  # ends in ']': a byte short is a broken table
    padding = MAX_FILE_BYTES - len(text.encode('utf-8'))
    # the padding comes first: a file cut short would lose the table's last line
    path.write_text('#' * (padding - 1) + '\n' + text, encoding='utf-8')
    assert path.stat().st_size == MAX_FILE_BYTES
    assert preset_parameters(str(path)) == read_parameter_file(
        os.path.join(preset_directory(), 'puma560.yaml'))
    path.write_text('#' * padding + '\n' + text, encoding='utf-8')
    with pytest.raises(ValueError, match='padded.yaml'):
        preset_parameters(str(path))


def test_unreadable_and_unknown_presets_are_refused_by_name(tmp_path):
    latin = tmp_path / 'latin.yaml'
    latin.write_bytes(b'joint_types: [\xe9]\n')
    with pytest.raises(ValueError, match=r'latin.yaml: not UTF-8 text$'):
        preset_parameters(str(latin))
    deep = tmp_path / 'deep.yaml'
    deep.write_text('theta:\n  ' + '- ' * 900 + '0.0\n', encoding='utf-8')  # libyaml stops 1000
    with pytest.raises(ValueError, match=r'deep.yaml: not a D-H table: nested too deep$'):
        read_parameter_file(str(deep))
    listed = tmp_path / 'list.yaml'
    listed.write_text('- 1.0\n- 2.0\n', encoding='utf-8')
    with pytest.raises(ValueError, match=r'list.yaml: expected a mapping of D-H parameters'):
        read_parameter_file(str(listed))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('joint_types: [spherical]\n', encoding='utf-8')
    with pytest.raises(ValueError) as error:
        load_preset(str(bad))
    assert str(error.value).startswith(f'preset {bad}: ')
    for value in (5, None, ''):
        with pytest.raises(ValueError, match=r'^preset: expected a preset name or a file path$'):
            preset_parameters(value)


def test_a_relative_yaml_name_is_a_file_and_a_table_beside_a_preset_wins(
        tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    own = yaml.safe_load(puma_text())
    own['preset'] = 'scara'
    (tmp_path / 'arm.yaml').write_text(yaml.safe_dump(own), encoding='utf-8')
    assert load_preset('arm.yaml').dof == 6  # its own Puma table, not the 4-joint Cobra
    (tmp_path / 'pointer.yaml').write_text('preset: scara\n', encoding='utf-8')
    assert load_preset('pointer.yaml').dof == 4


def test_a_failed_write_leaves_no_temporary_file_and_raises_its_own_error(tmp_path):
    with pytest.raises(UnicodeEncodeError):
        _write_atomically('theta: [\udc80]\n', str(tmp_path / 'arm.yaml'))
    assert os.listdir(tmp_path) == []


def test_written_files_are_rooted_at_the_node_or_any_node_with_flow_lists(tmp_path):
    puma = load_preset('puma560')
    path = write_parameters_file(puma, str(tmp_path / 'puma.yaml'))
    with open(path, encoding='utf-8') as stream:
        text = stream.read()
    assert text.startswith('dh_sim_node:\n  ros__parameters:\n')
    assert re.search(r'^    theta: \[[^\]\n]+\]$', text, flags=re.MULTILINE)
    saved = save_parameters_file(robot_to_parameters(puma), str(tmp_path / 'saved.yaml'),
                                 save_header('puma', puma))
    with open(saved, encoding='utf-8') as stream:
        document = yaml.safe_load(stream)
    assert list(document) == ['/**'] and 'theta' in document['/**']['ros__parameters']


def test_a_save_header_says_when_it_was_saved():
    header = save_header('puma', load_preset('puma560'))
    assert re.search(r' \d{4}-\d\d-\d\dT\d\d:\d\d:\d\d[+-]\d\d:\d\d\.$',
                     header.splitlines()[0])


def test_the_explicit_params_files_are_written_as_committed(tmp_path):
    write_explicit_params_files(str(tmp_path))
    assert sorted(os.listdir(tmp_path)) == sorted(f'{n}.yaml' for n in EXPLICIT_PRESETS)
    for name in EXPLICIT_PRESETS:
        with open(os.path.join(CONFIG, f'{name}.yaml'), encoding='utf-8') as stream:
            assert (tmp_path / f'{name}.yaml').read_text(encoding='utf-8') == stream.read()


# ---------------------------------------------------------------------- hostile peers
@pytest.mark.parametrize('path', ['/etc/shadow', '/etc/passwd', '/dev/zero', 'dir/robot.json',
                                  '/tmp/robot.yaml.txt', '~/.bashrc'])
def test_a_preset_that_is_not_a_yaml_file_is_refused_before_it_is_opened(path, monkeypatch):
    opened = []
    monkeypatch.setattr(os, 'open', lambda *args: opened.append(args))
    with pytest.raises(ValueError, match=r'unknown preset .*, expected a \.yaml or \.yml'):
        preset_parameters(path)
    assert opened == []


def test_a_largest_saved_arm_fits_the_file_bound_and_loads(tmp_path):
    n = 100
    rng = np.random.default_rng(100)
    arm = Robot(['revolute'] * n, rng.uniform(-3, 3, n).tolist(), rng.uniform(0, 1, n).tolist(),
                rng.uniform(0, 1, n).tolist(), rng.uniform(-3, 3, n).tolist(),
                (-np.pi + rng.uniform(0, 0.1, n)).tolist(),
                (np.pi - rng.uniform(0, 0.1, n)).tolist(),
                joint_names=[f'shoulder_joint_{k:03d}' for k in range(n)])
    path = save_parameters_file(robot_to_parameters(arm), str(tmp_path / 'arm.yaml'),
                                save_header('arm', arm))
    assert os.path.getsize(path) <= MAX_FILE_BYTES
    assert load_preset(path) == arm


def test_a_file_is_parsed_once_while_it_is_unchanged(tmp_path, monkeypatch):
    path = tmp_path / 'arm.yaml'
    text = f'# {path}\njoint_types: [revolute]\na: [0.5]\n'
    path.write_text(text)
    parsed = []
    real_load = yaml.load
    monkeypatch.setattr(yaml, 'load', lambda document, **kw: parsed.append(document)
                        or real_load(document, **kw))
    first = preset_parameters(str(path))
    first['joint_types'].append('changed by a caller')
    for _ in range(50):
        assert preset_parameters(str(path)) == {'joint_types': ['revolute'], 'a': [0.5]}
    assert parsed == [text]
    path.write_text('preset: puma560\n')
    assert preset_parameters(str(path)) == preset_parameters('puma560')


def test_save_makes_no_folder_unless_told_to(tmp_path):
    robot = load_preset('scara')
    target = tmp_path / 'new' / 'deeper' / 'arm.yaml'
    with pytest.raises(ValueError, match=re.escape(
            f'{tmp_path / "new" / "deeper"}: no such folder (~/save makes only its default '
            'folder, ~/.ros/dh_robot_sim)')):
        save_parameters_file(robot_to_parameters(robot), str(target), save_header('a', robot),
                             create_folder=False)
    assert os.listdir(tmp_path) == []
    save_parameters_file(robot_to_parameters(robot), str(target), save_header('a', robot))
    assert target.exists()


def test_a_params_file_written_into_a_missing_folder_makes_the_folder(tmp_path):
    robot = load_preset('scara')
    target = tmp_path / 'new' / 'deeper' / 'scara.yaml'
    assert write_parameters_file(robot, str(target)) == str(target)
    assert load_preset(str(target)) == robot
    assert os.listdir(target.parent) == ['scara.yaml']  # the temporary was beside it


def test_saves_write_at_most_max_saved_files_new_files(tmp_path):
    robot = load_preset('scara')
    saves, header = Saves(), save_header('scara', robot)
    for k in range(MAX_SAVED_FILES):
        saves.save(robot_to_parameters(robot), str(tmp_path / f'{k}.yaml'), header, False)
    with pytest.raises(ValueError, match=f'has written {MAX_SAVED_FILES} files already; '
                                         'save over one of them, or restart the node$'):
        saves.save(robot_to_parameters(robot), str(tmp_path / 'one_more.yaml'), header, False)
    assert len(os.listdir(tmp_path)) == MAX_SAVED_FILES
    saves.save(robot_to_parameters(robot), str(tmp_path / '7.yaml'), header, False)  # its own
    assert (tmp_path / '7.yaml.bak').exists()


def test_saves_make_a_missing_folder_only_when_told_to(tmp_path):
    robot = load_preset('scara')
    saves, header = Saves(), save_header('scara', robot)
    target = tmp_path / 'new' / 'scara.yaml'
    with pytest.raises(ValueError, match=f'{tmp_path / "new"}: no such folder'):
        saves.save(robot_to_parameters(robot), str(target), header, False)
    assert os.listdir(tmp_path) == []
    assert saves.save(robot_to_parameters(robot), str(target), header, True) == str(target)
    assert load_preset(str(target)) == robot

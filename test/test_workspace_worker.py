"""The ~/workspace worker process: the cloud it serialises, its life, and its ending."""

import io
import os
import pickle
import signal
import subprocess
import sys
import threading
import time

from builtin_interfaces.msg import Time
from dh_robot_sim import load_preset, Robot
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.collision import self_collision_free
from dh_robot_sim.ros.workspace_worker import (LENGTH_BYTES, make_cloud, module_path,
                                               REPLY_TIMEOUT, worker_command, WORKER_NICENESS,
                                               WorkerEnded, WorkerSilent, WorkspaceWorker)
from dh_robot_sim.workspace import height_colours, sample_workspace
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros


def request(bodies, samples=500, seed=7, collision_free=False):
    return {'bodies': bodies, 'samples': samples, 'seed': seed, 'size': 1.0,
            'frame_id': 'world', 'stamp': (12, 345), 'collision_free': collision_free}


def points_of(marker):
    return np.array([(p.x, p.y, p.z) for p in marker.points])


def test_the_cloud_is_the_sampled_workspace_serialised_with_a_delete_all_first():
    robot = load_preset('cylindrical')
    description, cdr = make_cloud(request(BodyModel(robot)), lambda: False)
    delete_all, cloud = deserialize_message(cdr, MarkerArray).markers
    assert delete_all.action == Marker.DELETEALL and delete_all.header.frame_id == 'world'
    assert (cloud.ns, cloud.type, cloud.action) == ('workspace', Marker.POINTS, Marker.ADD)
    assert (cloud.header.frame_id, cloud.header.stamp.sec, cloud.header.stamp.nanosec) == (
        'world', 12, 345)
    expected = sample_workspace(robot, 500, np.random.default_rng(7))
    np.testing.assert_array_equal(points_of(cloud), expected.points)
    colours = np.array([(c.r, c.g, c.b, c.a) for c in cloud.colors])
    np.testing.assert_allclose(colours, height_colours(expected.points[:, 2]), atol=1e-6)
    assert description == expected.describe()
    # Spong's RPP arm reaches radius 0.2..0.8 m only
    radius = np.hypot(*points_of(cloud)[:, :2].T)
    assert radius.min() >= 0.2 - 1e-9 and radius.max() <= 0.8 + 1e-9


def test_a_collision_free_cloud_keeps_only_configurations_free_of_self_collision():
    robot = load_preset('planar_3r')
    bodies = BodyModel(robot, 0.08)  # full-turn joints fold the third link onto the first
    _, cdr = make_cloud(request(bodies, 2000, collision_free=True), lambda: False)
    cloud = deserialize_message(cdr, MarkerArray).markers[1]
    configurations = np.random.default_rng(7).uniform(robot.lower, robot.upper, (2000, 3))
    free = self_collision_free(bodies)(configurations)
    assert 0 < free.sum() < 2000
    np.testing.assert_allclose(points_of(cloud),
                               robot.fk_batch(configurations[free])[:, :3, 3], atol=1e-12)


def test_an_abandoned_request_makes_no_cloud():
    assert make_cloud(request(BodyModel(load_preset('puma560'))), lambda: True) is None


@pytest.fixture
def worker():
    made = WorkspaceWorker()
    yield made
    made.stop()


def test_the_worker_serves_request_after_request_from_one_low_priority_process(worker):
    bodies = BodyModel(load_preset('scara'))
    stamp = Time(sec=3, nanosec=4)
    first, cdr = worker.cloud(bodies, 300, 1, 1.0, 'world', stamp, False)
    process = worker._process
    second, again = worker.cloud(bodies, 300, 1, 1.0, 'world', stamp, False)
    assert worker._process is process and first == second
    cloud, same = (deserialize_message(data, MarkerArray).markers[1] for data in (cdr, again))
    np.testing.assert_array_equal(points_of(cloud), points_of(same))
    assert (cloud.header.stamp.sec, cloud.header.stamp.nanosec) == (3, 4)
    assert first.startswith('300 samples; bounding box (m): ')
    assert os.getpriority(os.PRIO_PROCESS, process.pid) == WORKER_NICENESS
    # a session of its own: a Ctrl-C at the terminal reaches the node, not the worker
    assert os.getsid(process.pid) == process.pid != os.getsid(0)


def test_a_request_the_worker_cannot_make_is_an_error_with_its_reason(worker):
    with pytest.raises(RuntimeError, match='workspace samples must be a whole number'):
        worker.cloud(BodyModel(load_preset('scara')), 0, 1, 1.0, 'world', Time(), False)
    process = worker._process
    worker.cloud(BodyModel(load_preset('scara')), 10, 1, 1.0, 'world', Time(), False)
    assert worker._process is process  # it lives on


def test_a_worker_killed_meanwhile_is_replaced_at_the_next_request(worker):
    bodies = BodyModel(load_preset('scara'))
    worker.cloud(bodies, 10, 1, 1.0, 'world', Time(), False)
    worker._process.kill()
    worker._process.wait()
    description, _ = worker.cloud(bodies, 10, 1, 1.0, 'world', Time(), False)
    assert description.startswith('10 samples')


def test_stop_ends_a_dense_cloud_at_once_and_no_request_after_it_starts_one(worker):
    n = 100
    arm = Robot(['revolute'] * n, [0.0] * n, [0.01] * n, [0.02] * n, [0.5] * n,
                [-3.0] * n, [3.0] * n)
    outcome = []

    def ask():
        try:
            worker.cloud(BodyModel(arm), 200_000, 1, 1.0, 'world', Time(), False)
        except WorkerEnded:
            outcome.append('ended')
    asking = threading.Thread(target=ask)
    asking.start()
    deadline = time.monotonic() + 10.0
    while worker._process is None and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.5)  # 200,000 poses of 100 joints take seconds
    pid = worker._process.pid
    start = time.monotonic()
    worker.stop()
    asking.join(5.0)
    assert not asking.is_alive() and outcome == ['ended']
    assert time.monotonic() - start < 1.0
    assert not os.path.exists(f'/proc/{pid}')  # killed and reaped
    with pytest.raises(WorkerEnded):
        worker.cloud(BodyModel(arm), 10, 1, 1.0, 'world', Time(), False)
    assert worker._process is None


def run_worker(node_pid, requests, cwd=None):
    """Run a worker process for ``node_pid`` on ``requests``; return (code, replies, stderr)."""
    feed = b''.join(pickle.dumps(r) for r in requests)
    done = subprocess.run(worker_command(node_pid), input=feed, capture_output=True,
                          timeout=60.0, cwd=cwd)
    replies, stream = [], io.BytesIO(done.stdout)
    while stream.tell() < len(done.stdout):
        length = int.from_bytes(stream.read(LENGTH_BYTES), 'little')
        replies.append(pickle.loads(stream.read(length)))
    return done.returncode, replies, done.stderr.decode()


def test_the_worker_ends_quietly_when_its_input_closes():
    code, replies, err = run_worker(os.getpid(), [request(BodyModel(load_preset('scara')))])
    assert code == 0 and err == ''
    assert [reply[0] for reply in replies] == ['cloud']


def test_a_worker_whose_node_is_gone_ends_without_answering():
    # its parent is this test, not pid 1: the node it was started for is gone
    code, replies, err = run_worker(1, [request(BodyModel(load_preset('scara')))])
    assert (code, replies, err) == (0, [], '')


def test_a_worker_that_cannot_import_says_so_in_one_line(tmp_path):
    hidden = tmp_path / 'rclpy'
    hidden.mkdir()
    (hidden / '__init__.py').write_text("raise ImportError('hidden')\n")
    done = subprocess.run(worker_command(os.getpid(), [str(tmp_path), *module_path()]),
                          input=b'', capture_output=True, timeout=60.0)
    assert done.returncode == 1 and done.stdout == b''
    assert done.stderr.decode().splitlines() == [
        'dh_sim_node ~/workspace worker: cannot start, hidden']


def test_a_worker_runs_no_code_from_its_working_folder_its_user_site_or_pythonpath(tmp_path,
                                                                                   monkeypatch):
    """A numpy.py in a shared working folder, such as /tmp, once ran as the node's user."""
    planted = tmp_path / 'planted'
    version = f'python{sys.version_info.major}.{sys.version_info.minor}'
    for folder in ('cwd', f'user/lib/{version}/site-packages', 'pythonpath'):
        (tmp_path / folder).mkdir(parents=True)
        for module in ('numpy', 'rclpy', 'dh_robot_sim', 'pickle', 'json'):
            (tmp_path / folder / f'{module}.py').write_text(
                f"open({str(planted)!r}, 'a').write('{folder} {module}\\n')\n")
    monkeypatch.chdir(tmp_path / 'cwd')
    monkeypatch.setenv('PYTHONPATH', str(tmp_path / 'pythonpath'))
    monkeypatch.setenv('PYTHONUSERBASE', str(tmp_path / 'user'))
    monkeypatch.syspath_prepend('')  # as a `python -c` parent has it
    assert str(tmp_path / 'cwd') not in module_path() and '' not in module_path()
    code, replies, err = run_worker(os.getpid(), [request(BodyModel(load_preset('scara')))],
                                    cwd=tmp_path / 'cwd')
    assert (code, [reply[0] for reply in replies], err) == (0, ['cloud'], '')
    assert not planted.exists(), planted.read_text()
    assert worker_command(1)[1] == '-I'


def test_a_worker_that_stops_answering_is_given_up_after_its_time_and_replaced(worker):
    bodies = BodyModel(load_preset('scara'))
    worker.cloud(bodies, 10, 1, 1.0, 'world', Time(), False)
    stalled = worker._process
    worker.timeout = 1.0
    os.kill(stalled.pid, signal.SIGSTOP)
    start = time.monotonic()
    with pytest.raises(WorkerSilent):
        worker.cloud(bodies, 10, 1, 1.0, 'world', Time(), False)
    assert 1.0 <= time.monotonic() - start < 5.0
    assert stalled.poll() is not None  # killed and reaped
    worker.timeout = REPLY_TIMEOUT
    description, _ = worker.cloud(bodies, 10, 1, 1.0, 'world', Time(), False)
    assert description.startswith('10 samples') and worker._process is not stalled

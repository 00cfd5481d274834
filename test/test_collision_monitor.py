"""
Collisions in a running dh_sim_node: obstacles, collision_distance, warn and the protective stop.

A dh_sim_node process of the Puma 560 over DDS; the expected figures come from the core's
checker (itself held to coal in test_collision.py) at the configurations the node reports.
"""

import math
import os
import signal
import subprocess
import sys

from action_msgs.msg import GoalStatus
from coal_oracle import oracle_distances, UrdfBodies
from control_msgs.action import FollowJointTrajectory
from dh_robot_sim import load_preset
from dh_robot_sim.bodies import BodyModel
from dh_robot_sim.collision import BOX, CollisionChecker, MAX_OBSTACLES, Obstacle, SPHERE
from dh_robot_sim.markers import COLLIDING_RED
from dh_robot_sim.ros.conversions import fill_pose
from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from ros_harness import (Cdr, duration, end_with_parent, FollowClient, humble_cube_array,
                         LATCHED)
from std_msgs.msg import Float64, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros

PUMA = load_preset('puma560')
# above the Puma's upper arm (along x at z = 0 at home): joint 2 from 0.33 rad runs into it
SPHERE_AT = (0.4, 0.0, 0.2)
SPHERE_DIAMETER = 0.1
RAISED = np.array([0.0, 0.42, 0.0, 0.0, 0.0, 0.0])
PUMA_ROS_ARGS = ('-p', 'publish_rate:=50.0')  # for conftest's puma: fresh distances often


def sphere_marker(ns='cell', marker_id=4, at=SPHERE_AT, diameter=SPHERE_DIAMETER,
                  frame_id='world', action=Marker.ADD):
    marker = Marker(type=Marker.SPHERE, action=action, ns=ns, id=marker_id)
    marker.header.frame_id = frame_id
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = at
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = diameter
    return marker


def checker(floor=False, with_sphere=True):
    """Return the core's checker of what the node is told in these tests."""
    pose = np.eye(4)
    pose[:3, 3] = SPHERE_AT
    obstacles = [Obstacle('cell/4', SPHERE, pose, (SPHERE_DIAMETER,) * 3)] if with_sphere else []
    return CollisionChecker(BodyModel(PUMA), floor=floor, obstacles=obstacles)


def smallest(q, **options):
    return float(checker(**options).clearance(PUMA.frames(q)).distance)


class Cell(FollowClient):
    """A probe with the obstacles topic and collision_distance, and the action client."""

    def __init__(self, context):
        super().__init__(context, 'cell_client')
        self.distances = []
        self.probe.node.create_subscription(Float64, 'collision_distance',
                                            lambda m: self.distances.append(m.data), 10)
        self.obstacles = self.probe.node.create_publisher(MarkerArray, 'obstacles', LATCHED)

    def publish(self, *markers):
        self.obstacles.publish(MarkerArray(markers=list(markers)))

    def add_sphere(self):
        """
        Publish the sphere; wait until the node counts it, and the robot is back at home.

        At home the sphere is not the closest solid, so the node is asked about a
        configuration nearer it, where the distance with it and without it differ.
        """
        self.publish(sphere_marker())
        near = np.array([0.0, 0.3, 0.0, 0.0, 0.0, 0.0])
        assert smallest(near) != smallest(near, with_sphere=False)
        self.probe.send([], near)
        assert self.probe.spin_until(lambda: self.distances and self.distances[-1] ==
                                     pytest.approx(smallest(near), abs=1e-12), 10.0)
        self.probe.send([], PUMA.home)
        self.settle(PUMA.home)

    def settle(self, q=None):
        """Wait for joint_states at ``q`` (or for any), then for a fresh collision_distance."""
        probe = self.probe
        assert probe.spin_until(lambda: probe.states and (q is None or np.allclose(
            probe.states[-1].position, q, rtol=0.0, atol=1e-12)), 10.0)
        self.distances.clear()
        assert probe.spin_until(lambda: self.distances, 10.0)
        return np.array(probe.states[-1].position)


FOLLOWER = Cell  # conftest's follower, the module's one client


@pytest.fixture
def cell(follower):
    """Yield the Cell: no obstacles, no floor, warn mode, the robot at home."""
    cell = follower
    cell.publish(Marker(action=Marker.DELETEALL))
    cell.probe.reset(collision_check='warn', collision_floor=False, max_joint_velocity=0.0)
    cell.probe.send([], PUMA.home)
    cell.settle(PUMA.home)
    # the empty cell is built on the obstacles thread, then swapped in
    assert cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] == pytest.approx(
        smallest(PUMA.home, with_sphere=False), abs=1e-12))
    return cell


def test_collision_distance_is_the_smallest_signed_distance_at_the_nodes_q(cell):
    q = cell.settle()
    assert cell.distances[-1] == pytest.approx(smallest(q, with_sphere=False), abs=1e-12)
    cell.publish(sphere_marker())
    cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] == pytest.approx(
        smallest(q), abs=1e-12))
    assert cell.distances[-1] == pytest.approx(smallest(q), abs=1e-12)
    cell.publish(sphere_marker(action=Marker.DELETE))
    assert cell.probe.spin_until(lambda: cell.distances[-1] == pytest.approx(
        smallest(q, with_sphere=False), abs=1e-12))


def test_in_warn_mode_the_robot_goes_through_and_the_bodies_turn_red(cell, puma):
    cell.add_sphere()
    cell.probe.send([], RAISED)
    q = cell.settle(RAISED)
    assert smallest(q) < 0.0 and cell.distances[-1] == pytest.approx(smallest(q), abs=1e-12)

    def red_links():
        for array in reversed(cell.probe.markers):
            for marker in array.markers:
                if marker.ns == 'links' and marker.colors:
                    return any((c.r, c.g, c.b) == pytest.approx(COLLIDING_RED[:3], abs=1e-6)
                               for c in marker.colors)
        return False
    assert cell.probe.spin_until(red_links, 5.0)
    assert cell.probe.spin_until(lambda: 'collision: link3 and obstacle cell/4' in
                                 puma.stderr(), 5.0)


def test_a_command_into_an_obstacle_stops_before_it_and_the_pair_is_named(cell, puma):
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    cell.add_sphere()
    assert smallest(RAISED) < 0.0  # the target is in the sphere
    cell.probe.send([], RAISED)
    cell.probe.spin_for(0.5)
    q = cell.settle()
    assert 0.0 < q[1] < RAISED[1]  # on its way, short of the target
    assert smallest(q) >= 0.0
    # the next check on the way would have overlapped: it stopped within a link radius
    ahead = q + (RAISED - q) * (BodyModel(PUMA).radius / PUMA.reach / abs(RAISED[1] - q[1]))
    assert smallest(ahead) < 0.0 + 2 * BodyModel(PUMA).radius
    assert 'protective stop: link3 and obstacle cell/4' in puma.stderr()


def test_a_robot_in_collision_may_leave_but_not_go_deeper(cell):
    cell.add_sphere()
    cell.probe.send([], RAISED)
    inside = cell.settle(RAISED)
    assert smallest(inside) < 0.0
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    deeper = inside + [0.0, 0.02, 0.0, 0.0, 0.0, 0.0]
    assert smallest(deeper) < smallest(inside)
    cell.probe.send([], deeper)
    cell.probe.spin_for(0.5)
    assert np.allclose(cell.settle(), inside, rtol=0.0, atol=1e-12)  # held
    cell.probe.send([], PUMA.home)  # out of it, and away
    cell.settle(PUMA.home)


# a slab across the upper arm, whose axis (along x at z = 0 at home) passes through it
# 20 mm above its lower face; raising joint 2 takes the arm deeper
SLAB_AT, SLAB_SIZE = (0.3, 0.0, 0.13), (0.05, 0.6, 0.3)


def slab_marker():
    marker = sphere_marker(marker_id=7, at=SLAB_AT)
    marker.type = Marker.CUBE
    marker.scale.x, marker.scale.y, marker.scale.z = SLAB_SIZE
    return marker


def published_urdf(probe):
    """Return the robot_description the node latched (a new subscriber hears it)."""
    heard = []
    subscription = probe.node.create_subscription(String, 'robot_description', heard.append,
                                                  LATCHED)
    assert probe.spin_until(lambda: heard)
    probe.node.destroy_subscription(subscription)
    return heard[-1].data


def test_a_link_through_a_box_is_as_deep_as_coal_says_and_a_stop_lets_it_no_deeper(cell):
    pose = np.eye(4)
    pose[:3, 3] = SLAB_AT
    slab = CollisionChecker(BodyModel(PUMA), obstacles=[Obstacle('cell/7', BOX, pose,
                                                                 SLAB_SIZE)])
    bodies = UrdfBodies(PUMA, slab.model, urdf=published_urdf(cell.probe))

    def coal_says(q):
        return float(oracle_distances(slab, bodies.posed(q), capsules=True).min())
    cell.publish(slab_marker())
    assert coal_says(PUMA.home) < -0.03  # the axis 20 mm in, and the radius
    assert cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] < -0.03)
    assert cell.distances[-1] == pytest.approx(coal_says(PUMA.home), abs=1e-4)
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    cell.probe.states.clear()
    cell.probe.send([], RAISED)
    cell.probe.spin_for(0.5)
    cell.probe.send([], [0.0, 0.05, 0.0, 0.0, 0.0, 0.0])
    cell.probe.spin_for(0.5)
    published = [np.array(state.position) for state in cell.probe.states]
    assert published
    depths = [coal_says(q) for q in published]
    assert min(depths) >= coal_says(PUMA.home) - 1e-4
    assert all(later >= earlier - 1e-4 for earlier, later in zip(depths, depths[1:]))
    out = [0.0, -0.05, 0.0, 0.0, 0.0, 0.0]
    cell.probe.send([], out)  # out of it, and away
    cell.settle(out)
    shallower = coal_says(out)
    assert shallower > coal_says(PUMA.home)
    assert cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] == pytest.approx(
        shallower, abs=1e-4)), (cell.distances[-5:], shallower)


def test_a_goal_through_an_obstacle_is_aborted_as_path_tolerance_violated(cell):
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    cell.add_sphere()
    assert cell.wait_for_server(timeout=20.0)
    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = list(PUMA.joint_names)
    goal.trajectory.points = [JointTrajectoryPoint(positions=RAISED.tolist(),
                                                   time_from_start=duration(1.0))]
    status, answer = cell.run(goal)  # accepted, and answered within 15 s
    assert status == GoalStatus.STATUS_ABORTED
    assert answer.error_code == FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED
    assert 'collision: link3 and obstacle cell/4' in answer.error_string
    q = cell.settle()
    assert smallest(q) >= 0.0 and 0.0 < q[1] < RAISED[1]


BEYOND = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])  # the upper arm past the sphere, clear


def test_home_stopped_short_by_a_protective_stop_answers_where_and_why(cell):
    cell.add_sphere()
    cell.probe.send([], BEYOND)  # through the sphere, with collisions only warned of
    cell.settle(BEYOND)
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    answer = cell.probe.call('home')
    # the state before the answer may still be the latest heard: wait for the move
    assert cell.probe.spin_until(lambda: cell.probe.states[-1].position[1] < BEYOND[1])
    q = cell.settle()
    assert smallest(q) >= 0.0 and 0.5 < q[1] < BEYOND[1]  # short of the sphere, on its side
    assert not answer.success
    assert answer.message.startswith(f'home: stopped short at joint1=0, joint2={q[1]:.6g}, ')
    assert 'by a protective stop, link3 and obstacle cell/4' in answer.message
    assert answer.message.endswith('ahead; the target was joint1=0, joint2=0, joint3=0, '
                                   'joint4=0, joint5=0, joint6=0')
    cell.probe.send([], BEYOND)
    cell.settle(BEYOND)
    answer = cell.probe.call('random')  # a draw clear of the sphere, whose path may not be
    assert answer.message.startswith('random: ' if answer.success else 'random: stopped short')


def test_set_under_a_protective_stop_refuses_a_robot_whose_home_is_in_an_obstacle(cell):
    cell.add_sphere()
    cell.probe.send([], BEYOND)
    cell.settle(BEYOND)
    on_home = sphere_marker(marker_id=5, at=(0.4, 0.0, 0.05))
    pose = np.eye(4)
    pose[:3, 3] = (0.4, 0.0, 0.05)
    deepest = CollisionChecker(BodyModel(PUMA), obstacles=[Obstacle(
        'cell/5', SPHERE, pose, (SPHERE_DIAMETER,) * 3)]).clearance(PUMA.frames(PUMA.home)).closest
    assert deepest.distance < 0.0
    cell.publish(on_home)
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    cell.probe.spin_for(0.3)
    answer = cell.probe.call('set')
    assert not answer.success
    assert answer.message == ('set refused, the running robot is unchanged: under '
                              f'collision_check stop, its home would put {deepest.first} and '
                              f'obstacle cell/5, {-1e3 * deepest.distance:.1f} mm deep')
    cell.probe.spin_for(0.3)
    assert np.array_equal(cell.settle(), BEYOND)
    assert cell.probe.set_parameters(collision_check='warn')[0].successful
    assert cell.probe.call('set').success  # warned of, not stopped
    cell.settle(PUMA.home)


def random_answer(probe):
    """Call ~/random; return the configuration it answers with."""
    answer = probe.call('random')
    assert answer.success, answer.message
    return np.array([float(text.split('=')[1]) for text in
                     answer.message.removeprefix('random: ').split(', ')])


def test_random_draws_configurations_clear_of_the_obstacles(cell):
    # warned of, so that the robot goes straight there: under a stop the way may be blocked
    cell.publish(sphere_marker(diameter=0.6))  # a third of the Puma's reach
    cell.probe.spin_for(0.3)
    free = checker(with_sphere=False)
    for _ in range(5):
        q = random_answer(cell.probe)
        pose = np.eye(4)
        pose[:3, 3] = SPHERE_AT
        big = CollisionChecker(free.model, obstacles=[Obstacle('cell/4', SPHERE, pose,
                                                               (0.6,) * 3)])
        assert big.clearance(PUMA.frames(q)).distance >= 0.0


def test_random_draws_configurations_off_the_floor(sim):
    # the UR5 stands on the floor: its first link, along joint 1, is spared. In a namespace
    # of its own, apart from the module's Puma.
    node, probe = sim(namespace='/ur5', preset='ur5', collision_check='warn',
                      collision_floor=True)
    floor = CollisionChecker(BodyModel(node.robot), floor=True)
    for _ in range(5):
        q = random_answer(probe)
        assert floor.clearance(node.robot.frames(q)).distance >= 0.0


def test_obstacles_that_are_no_solids_are_refused_with_reasons(cell, puma):
    cell.publish(sphere_marker(diameter=math.nan, marker_id=1),
                 sphere_marker(frame_id='map', marker_id=2),
                 sphere_marker(diameter=1e5, marker_id=3))
    cell.probe.spin_for(0.5)
    q = cell.settle()
    assert cell.distances[-1] == pytest.approx(smallest(q, with_sphere=False), abs=1e-12)
    err = puma.stderr()
    assert 'obstacle refused: obstacle cell/1: its scale [nan, nan, nan] is not finite' in err
    assert '(and 2 more)' in err


def test_a_full_cell_refuses_a_new_obstacle_unread_and_still_takes_a_replacement(cell, puma):
    far = [sphere_marker(ns='far', marker_id=k, at=(10.0 + k, 10.0, 0.0))
           for k in range(MAX_OBSTACLES)]
    # past the cap, and no solid either: refused for the cap, so before it is read
    past = sphere_marker(marker_id=77, diameter=math.nan)
    refusal = (f'obstacle refused: obstacle cell/77: {MAX_OBSTACLES} obstacles are held, '
               'the most; delete some first')
    sent, logged_before = [], len(puma.stderr())

    def refused():  # sent again until heard: the warning may be throttled by an earlier one
        if not len(sent) % 20:
            cell.publish(*far, past)
        sent.append(1)
        return refusal in puma.stderr()[logged_before:]
    assert cell.probe.spin_until(refused, 10.0)
    assert 'cell/77: its scale' not in puma.stderr()[logged_before:]
    q = cell.settle()
    held = []
    for k in range(MAX_OBSTACLES):
        pose = np.eye(4)
        pose[:3, 3] = (10.0 + k, 10.0, 0.0)
        held.append(Obstacle(f'far/{k}', SPHERE, pose, (SPHERE_DIAMETER,) * 3))
    expected = CollisionChecker(BodyModel(PUMA), obstacles=held).clearance(PUMA.frames(q))
    # the cell is built on its own thread, then swapped in: the warning may come first
    assert cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] ==
                                 pytest.approx(expected.distance, abs=1e-12), 10.0)
    # full, a held one may still be replaced: far/0 becomes the sphere by the arm
    cell.publish(sphere_marker(ns='far', marker_id=0))
    assert cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] ==
                                 pytest.approx(smallest(q), abs=1e-12), 10.0)


def test_bytes_that_do_not_unpack_are_refused_and_the_node_takes_the_next_cell(cell, puma):
    """A truncated array and a Humble peer's Marker (another layout) once ended the node."""
    for serialized in (bytes(Cdr().put('I', 1).data), humble_cube_array()):
        cell.obstacles.publish(serialized)
    assert cell.probe.spin_until(lambda: 'obstacles refused: not a visualization_msgs/'
                                 'MarkerArray' in puma.stderr(), 10.0), puma.stderr()[-2000:]
    assert puma.process.poll() is None
    cell.add_sphere()
    assert 'Traceback' not in puma.stderr()


def test_the_collision_parameters_refuse_what_they_cannot_be(cell):
    for values, reason in (({'collision_check': 'Stop'}, "'off', 'warn' or 'stop'"),
                           ({'link_radius': 5.0}, 'link_radius must be a number of m'),
                           ({'link_radius': math.nan}, 'link_radius must be a number of m'),
                           ({'link_radius': 2.2250738585072014e-308}, 'or at least 0.0001 m'),
                           ({'link_radius': 9e-5}, 'or at least 0.0001 m')):
        result, = cell.probe.set_parameters(**values)
        assert not result.successful and reason in result.reason


def readme_cell_block():
    """Return doc/collisions.md's python block that publishes a cell."""
    with open(os.path.join(os.path.dirname(__file__), '..', 'doc', 'collisions.md'),
              encoding='utf-8') as stream:
        text = stream.read()
    section = text[text.index('### Bodies and collisions'):]
    return section[section.index('```python\n') + 10:section.index('```\n', section.index(
        '```python\n') + 10)]


def test_the_readmes_cell_runs_as_written_and_the_node_takes_its_box(cell, tmp_path):
    script = tmp_path / 'cell.py'
    script.write_text(readme_cell_block())
    pose = np.eye(4)
    pose[:3, 3] = (0.4, 0.0, 0.2)
    boxed = CollisionChecker(BodyModel(PUMA), obstacles=[Obstacle('cell/4', BOX, pose,
                                                                  (0.1, 0.1, 0.1))])
    expected = boxed.clearance(PUMA.frames(PUMA.home)).distance
    assert expected < smallest(PUMA.home, with_sphere=False)  # the box is the nearest
    process = subprocess.Popen([sys.executable, str(script)], stderr=subprocess.PIPE,
                               text=True, preexec_fn=end_with_parent)
    try:
        assert cell.probe.spin_until(lambda: cell.distances and cell.distances[-1] ==
                                     pytest.approx(expected, abs=1e-12), 20.0)
    finally:
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=15.0)
    assert process.returncode == 0 and 'Traceback' not in err, err


def test_a_trajectory_and_a_target_pose_into_an_obstacle_stop_before_it(cell):
    assert cell.probe.set_parameters(collision_check='stop')[0].successful
    cell.add_sphere()
    trajectory = JointTrajectory(joint_names=list(PUMA.joint_names))
    trajectory.points = [JointTrajectoryPoint(positions=RAISED.tolist(),
                                              time_from_start=duration(0.5))]
    cell.probe.trajectories.publish(trajectory)
    cell.probe.spin_for(1.0)
    q = cell.settle()
    assert smallest(q) >= 0.0 and 0.0 < q[1] < RAISED[1]
    cell.probe.send([], PUMA.home)
    cell.settle(PUMA.home)
    target = PoseStamped()
    target.header.frame_id = 'world'
    fill_pose(target.pose, PUMA.fk(RAISED))
    cell.probe.targets.publish(target)
    cell.probe.spin_for(1.0)
    q = cell.settle()
    assert not np.array_equal(q, PUMA.home) and smallest(q) >= 0.0


def test_the_workspace_can_leave_out_the_samples_in_which_the_robot_meets_itself(sim):
    # three links of 1 m in a plane: folded back, the third lies on the first
    node, probe = sim(namespace='/folded', joint_types=['revolute'] * 3, theta=[0.0] * 3,
                      d=[0.0] * 3, a=[1.0] * 3, alpha=[0.0] * 3, joint_min=[-3.1] * 3,
                      joint_max=[3.1] * 3, workspace_samples=4000,
                      workspace_collision_free=True)
    answer = probe.call('workspace', timeout=30.0)
    kept = int(answer.message.split()[1])
    assert answer.success and 0 < kept < 4000, answer.message
    assert probe.set_parameters(workspace_collision_free=False)[0].successful
    assert probe.call('workspace', timeout=30.0).message.startswith('workspace: 4000 samples')

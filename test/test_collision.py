"""
The collision checker (dh_robot_sim.collision) against coal, on the URDF's own bodies.

coal is the oracle (coal_oracle.py): the URDF's <collision> elements against the floor and
random boxes, spheres and cylinders, over 6,000 configurations of presets and random
tables, apart and overlapping, and single segments through and beside each solid.
"""

import math

import coal
from coal_oracle import (assert_as_deep_as_coal, coal_capsule, coal_request, oracle_distances,
                         UrdfBodies)
from dh_robot_sim import collision, load_preset, Robot
from dh_robot_sim.bodies import BodyModel, robot_size
from dh_robot_sim.collision import (BOX, CHECK_BUDGET, CollisionChecker, CYLINDER,
                                    first_blocked, MAX_SWEEP_CHECKS, Obstacle, obstacle_problem,
                                    point_segment_distance, segment_box_distance,
                                    segment_cylinder_distance, segment_segment_distance,
                                    SPHERE, Sweep, sweep, sweep_checks, travel_bound)
from dh_robot_sim.kinematics import quaternion_to_matrix
from hypothesis import assume, given, HealthCheck, settings, strategies as st
import numpy as np
import pytest
from strategies import robots

ORACLE_PRESETS = ('puma560', 'ur5', 'panda', 'stanford', 'example3', 'scara')
APART = 1e-9  # m: closer than this to touching, a verdict is a tie either way


def random_obstacles(rng, reach, count=6):
    """Return boxes, spheres and cylinders of 2-50% of ``reach``, around the base."""
    obstacles = []
    for k in range(count):
        shape = (BOX, SPHERE, CYLINDER)[k % 3]
        pose = np.eye(4)
        pose[:3, :3] = quaternion_to_matrix(rng.normal(size=4))
        pose[:3, 3] = rng.uniform(-0.8 * reach, 0.8 * reach, 3)
        if shape == BOX:
            size = rng.uniform(0.02, 0.5, 3) * reach
        elif shape == SPHERE:
            size = np.full(3, rng.uniform(0.02, 0.5) * reach)
        else:
            diameter, height = rng.uniform(0.02, 0.5, 2) * reach
            size = np.array([diameter, diameter, height])
        obstacles.append(Obstacle(f'cell/{k}', shape, pose, tuple(size)))
    return obstacles


def compare(robot, configurations, rng):
    """Check ``configurations`` of ``robot`` against coal; return (pairs, collisions) seen."""
    model = BodyModel(robot)
    # a robot of reach 0 (a tool offset only) gets obstacles as large as one of 0.2 m: of
    # size 0, all at its base, coal gave up or took a sphere on a link for a point
    checker = CollisionChecker(model, floor=True,
                               obstacles=random_obstacles(rng, robot_size(robot)))
    bodies = UrdfBodies(robot, model)
    seen = collided = 0
    # all at once, as a sweep checks them: far pairs by spheres about them first
    stacked = checker.distances(np.array([robot.frames(q) for q in configurations]))
    for q, batched in zip(configurations, stacked):
        ours = checker.distances(robot.frames(q), exact=True)
        posed = bodies.posed(q)
        theirs = oracle_distances(checker, posed)
        culled = checker.distances(robot.frames(q))  # far pairs by their lower bounds
        for bounded in (culled, batched):
            assert bounded.min(initial=math.inf) == pytest.approx(ours.min(initial=math.inf),
                                                                  abs=1e-12)
            np.testing.assert_array_equal(bounded < 0.0, ours < 0.0)
            assert np.all(bounded <= ours + 1e-12)
        assert culled.min(initial=math.inf) == ours.min(initial=math.inf)
        decided = np.abs(theirs) > APART
        np.testing.assert_array_equal(ours[decided] < 0.0, theirs[decided] < 0.0,
                                      err_msg=f'verdicts of {robot} at {q.tolist()}')
        apart = decided & (theirs > 0.0)
        np.testing.assert_allclose(ours[apart], theirs[apart], rtol=0.0, atol=1e-6,
                                   err_msg=f'distances of {robot} at {q.tolist()}')
        overlapping = np.flatnonzero(decided & (theirs < 0.0))
        assert_as_deep_as_coal(
            ours[overlapping], oracle_distances(checker, posed, True, overlapping),
            lambda astray: oracle_distances(checker, posed, True, overlapping[astray], True),
            err_msg=f'depths of {robot} at {q.tolist()}')
        seen += int(np.sum(decided))
        collided += int(np.sum(decided & (theirs < 0.0)))
    return seen, collided


@pytest.mark.parametrize('name', ORACLE_PRESETS)
def test_verdicts_and_distances_agree_with_coal_on_presets(name):
    robot = load_preset(name)
    rng = np.random.default_rng(sum(map(ord, name)))
    configurations = [robot.random(rng) for _ in range(500)]
    seen, collided = compare(robot, configurations, rng)
    assert collided > 0 and seen - collided > 0  # both verdicts were put to the test


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(robots(max_dof=6), st.integers(0, 2 ** 32 - 1))
def test_verdicts_and_distances_agree_with_coal_on_random_tables(robot, seed):
    rng = np.random.default_rng(seed)
    compare(robot, [robot.random(rng) for _ in range(60)], rng)


# ---------------------------------------------------------------------- closed forms
def test_segment_distances_of_known_figures():
    origin, x = np.zeros(3), np.array([1.0, 0.0, 0.0])
    # parallel unit segments 2 m apart, and crossed ones 1 m apart at their middles
    assert segment_segment_distance(origin, x, origin + [0, 2, 0], x + [0, 2, 0]) == 2.0
    assert segment_segment_distance(origin, x, np.array([0.5, -1, 1]),
                                    np.array([0.5, 1, 1])) == pytest.approx(1.0)
    # end to end along a line, and a point (a zero-length segment) off a segment's end
    assert segment_segment_distance(origin, x, x * 3, x * 4) == pytest.approx(2.0)
    assert segment_segment_distance(origin, x, np.array([4.0, 4.0, 0.0]),
                                    np.array([4.0, 4.0, 0.0])) == pytest.approx(5.0)
    assert point_segment_distance(np.array([0.5, 3.0, 0.0]), origin, x) == pytest.approx(3.0)


def test_box_and_cylinder_distances_of_known_figures():
    half = np.array([1.0, 1.0, 1.0])
    # towards a corner: (3, 3, 3) is sqrt(12) from (1, 1, 1)
    assert segment_box_distance(np.array([3.0, 3.0, 3.0]), np.array([5.0, 5.0, 5.0]),
                                half) == pytest.approx(math.sqrt(12.0))
    # past an edge, parallel to it, 1 m beyond the faces x = 1 and y = 1
    assert segment_box_distance(np.array([2.0, 2.0, -5.0]), np.array([2.0, 2.0, 5.0]),
                                half) == pytest.approx(math.sqrt(2.0))
    # through the middle, along x: the shortest way out is 1 m sideways
    assert segment_box_distance(np.array([-5.0, 0.0, 0.0]), np.array([5.0, 0.0, 0.0]),
                                half) == pytest.approx(-1.0)
    # a cylinder of radius 1 and height 2: beside it, above its rim, and along its axis (out
    # by its radius, sideways)
    assert segment_cylinder_distance(np.array([3.0, 0.0, -0.5]), np.array([3.0, 0.0, 0.5]),
                                     1.0, 1.0) == pytest.approx(2.0)
    assert segment_cylinder_distance(np.array([4.0, 0.0, 5.0]), np.array([-4.0, 0.0, 5.0]),
                                     1.0, 1.0) == pytest.approx(4.0)
    assert segment_cylinder_distance(np.array([0.0, 0.0, -3.0]), np.array([0.0, 0.0, 3.0]),
                                     1.0, 1.0) == pytest.approx(-1.0)
    # level, beside and above it: nearest to the rim at (1, 0, 1)
    assert segment_cylinder_distance(np.array([1.5, -3.0, 2.0]), np.array([1.5, 3.0, 2.0]),
                                     1.0, 1.0) == pytest.approx(math.hypot(0.5, 1.0))


def coal_segment_distance(start, end, radius, geometry, loose=False):
    """Return coal's signed distance (m) of the capsule start-end from ``geometry`` at 0."""
    return coal.distance(*coal_capsule(start, end, radius), geometry, coal.Transform3s(),
                         coal_request(loose), coal.DistanceResult())


def test_a_segment_through_a_cube_corner_to_corner_is_as_deep_as_coal_says():
    # the shortest way out is normal to the diagonal, towards an edge: along n = (1, -1, 0)
    # / sqrt(2) the cube reaches sqrt(2), the segment 0, and no other direction does better
    # (along an axis it is 1 + 2); its deepest point, the centre, is only 1 m inside
    start, end, half = np.full(3, -2.0), np.full(3, 2.0), np.ones(3)
    assert segment_box_distance(start, end, half) == pytest.approx(-math.sqrt(2.0), abs=1e-12)
    assert coal_segment_distance(start, end, 0.01, coal.Box(2.0, 2.0, 2.0)) == pytest.approx(
        -math.sqrt(2.0) - 0.01, abs=1e-9)


def test_a_segment_through_a_box_is_not_measured_as_touching_it():
    # the stationary point of the piece by which it leaves the box was rounded one ulp out
    # of it, and this segment, 0.43 m deep, was measured 2.8e-17 m apart
    start = np.array([-1.0642875556245153, 0.0252567207903987, 1.053225124813286])
    end = np.array([1.192633908196371, 0.7951362118564702, -0.8067086187123512])
    half = np.array([0.06570125375210265, 0.8226067272402589, 0.9171177984138357])
    ours = segment_box_distance(start, end, half)
    assert ours == pytest.approx(coal_segment_distance(start, end, 0.0, coal.Box(*(2.0 * half))),
                                 abs=1e-9)
    assert ours < -0.4


def through(half, inside, direction, before, after):
    """Return (start, end) of a segment through the point ``inside`` * ``half`` (m)."""
    direction = np.array(direction)
    assume(np.linalg.norm(direction) > 0.1)
    direction /= np.linalg.norm(direction)
    point = np.array(inside) * half
    reach = np.linalg.norm(half)  # more than that from the point, an end is outside
    return (point - (2.0 + before) * reach * direction,
            point + (2.0 + after) * reach * direction)


extents = st.tuples(*[st.floats(0.01, 1.0)] * 3)
inner = st.tuples(*[st.floats(-0.99, 0.99)] * 3)
directions = st.tuples(*[st.floats(-1.0, 1.0)] * 3)
lengths = st.floats(0.0, 2.0)
radii = st.floats(0.0, 0.05)


@settings(max_examples=300, deadline=None)
@given(extents, inner, directions, lengths, lengths, radii)
def test_a_segment_through_a_box_is_as_deep_as_coal_says(half, inside, direction, before,
                                                         after, radius):
    half = np.array(half)
    start, end = through(half, inside, direction, before, after)
    ours = segment_box_distance(start, end, half)
    assert ours < 0.0
    theirs = coal_segment_distance(start, end, radius, coal.Box(*(2.0 * half)))
    assert ours - radius == pytest.approx(theirs, abs=1e-6)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2 ** 32 - 1))
def test_a_segment_through_a_cylinder_is_as_deep_as_coal_says(seed):
    # drawn from a seed, not shrunk to round numbers: coal's EPA creeps where many ways
    # out are as short, and for a segment along the axis of a cylinder of radius 1, 1 m
    # deep, stopped at 0.995 m
    rng = np.random.default_rng(seed)
    cylinder_radius, half_height = rng.uniform(0.01, 1.0, 2)
    # its inscribed box, x and y at radius / sqrt(2), holds the point it passes
    half = np.array([cylinder_radius / math.sqrt(2.0)] * 2 + [half_height])
    start, end = through(half, rng.uniform(-0.99, 0.99, 3), rng.normal(size=3),
                         *rng.uniform(0.0, 2.0, 2))
    ours = segment_cylinder_distance(start, end, cylinder_radius, half_height)
    assert ours < 0.0
    radius = rng.uniform(0.0, 0.05)
    cylinder = coal.Cylinder(cylinder_radius, 2.0 * half_height)
    assert_as_deep_as_coal(ours - radius, coal_segment_distance(start, end, radius, cylinder),
                           lambda _: coal_segment_distance(start, end, radius, cylinder, True))


points = st.tuples(*[st.floats(-2.0, 2.0)] * 3)


@settings(max_examples=300, deadline=None)
@given(extents, points, points, radii)
def test_a_segment_beside_a_box_is_as_far_as_coal_says(half, start, end, radius):
    # apart, where coal's GJK holds to 1e-10 m; segments along an axis or a face as often
    half, start, end = np.array(half), np.array(start), np.array(end)
    assume(np.linalg.norm(end - start) > 1e-3)
    theirs = coal_segment_distance(start, end, radius, coal.Box(*(2.0 * half)))
    assume(theirs > 1e-3)
    assert segment_box_distance(start, end, half) - radius == pytest.approx(theirs, abs=1e-6)


@settings(max_examples=300, deadline=None)
@given(st.floats(0.01, 1.0), st.floats(0.01, 1.0), points, points, radii)
def test_a_segment_beside_a_cylinder_is_as_far_as_coal_says(cylinder_radius, half_height,
                                                            start, end, radius):
    # apart likewise: level segments (the cylinder projects along them to a rectangle, to
    # whose corners the nearest was missed once) and upright ones as often as any
    start, end = np.array(start), np.array(end)
    assume(np.linalg.norm(end - start) > 1e-3)
    theirs = coal_segment_distance(start, end, radius,
                                   coal.Cylinder(cylinder_radius, 2.0 * half_height))
    assume(theirs > 1e-3)
    ours = segment_cylinder_distance(start, end, cylinder_radius, half_height)
    assert ours - radius == pytest.approx(theirs, abs=1e-6)


# ---------------------------------------------------------------------- the model
def test_the_floor_spares_the_bodies_of_frame_0_and_finds_a_link_below_it():
    robot = load_preset('ur5')  # its first link stands on the floor, along joint 1's axis
    model = BodyModel(robot)
    assert model.frames[0] == 0 and 0 not in model.floor_bodies
    checker = CollisionChecker(model, floor=True)
    upright = np.array([0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0])
    standing = robot.frames(upright)
    assert model.segments(standing)[0, :, 2].min() - model.radius < 0.0  # its foot, spared
    assert checker.clearance(standing).collisions == ()
    # at zero the UR5's wrist points down from a shoulder 8.9 cm up: it is in the floor
    assert ('link4', 'the floor') in checker.clearance(robot.frames(robot.home)).depths()
    q = upright.copy()
    q[1] = math.pi / 2  # the upper arm hangs down, through the floor
    found = checker.clearance(robot.frames(q))
    assert found.distance < 0.0
    assert ('link2', 'the floor') in found.depths()


def test_neighbours_are_never_checked_and_bodies_two_joints_apart_are():
    for name in ORACLE_PRESETS:
        model = BodyModel(load_preset(name))
        for j, k in model.self_pairs:
            assert k >= j + 2 and abs(model.frames[k] - model.frames[j]) >= 2


def test_a_folded_arm_collides_with_itself_and_the_pair_is_named():
    # three links of 1 m in a plane: folded back, link 3 lies along link 1
    robot = Robot(['revolute'] * 3, [0.0] * 3, [0.0] * 3, [1.0] * 3, [0.0] * 3,
                  [-3.1] * 3, [3.1] * 3)
    checker = CollisionChecker(BodyModel(robot))
    assert checker.clearance(robot.frames([0.0, 0.0, 0.0])).collisions == ()
    folded = checker.clearance(robot.frames([0.0, 3.1, 3.1]))
    assert [(c.first, c.second) for c in folded.collisions] == [('link1', 'link3')]
    assert folded.colliding == {0, 2}


def test_a_sphere_in_the_way_is_named_with_its_depth():
    robot = load_preset('puma560')
    model = BodyModel(robot)
    elbow = robot.frames(robot.home)[2][:3, 3]
    pose = np.eye(4)
    pose[:3, 3] = elbow
    checker = CollisionChecker(model, obstacles=[Obstacle('cell/4', SPHERE, pose,
                                                          (0.1, 0.1, 0.1))])
    found = checker.clearance(robot.frames(robot.home))
    assert found.closest.second == 'obstacle cell/4'
    assert found.distance == pytest.approx(-(0.05 + model.radius))


@pytest.mark.parametrize('shape, size, pose, reason', [
    (SPHERE, (0.1, 0.2, 0.1), np.eye(4), 'ellipsoid'),
    (CYLINDER, (0.1, 0.2, 0.1), np.eye(4), 'elliptic'),
    (BOX, (0.0, 0.2, 0.1), np.eye(4), 'outside'),
    (BOX, (1e4, 0.2, 0.1), np.eye(4), 'outside'),
    (BOX, (math.nan, 0.2, 0.1), np.eye(4), 'not finite'),
    (BOX, (0.1, 0.2, 0.1), np.full((4, 4), math.nan), 'pose is not finite'),
    ('arrow', (0.1, 0.1, 0.1), np.eye(4), 'not a solid'),
])
def test_an_obstacle_that_is_no_solid_is_refused_with_its_name_and_reason(shape, size, pose,
                                                                          reason):
    problem = obstacle_problem('cell/7', shape, pose, size)
    assert problem.startswith('obstacle cell/7') and reason in problem


def test_a_batch_of_configurations_gives_each_its_own_smallest_distance():
    robot = load_preset('ur5')
    rng = np.random.default_rng(8)
    checker = CollisionChecker(BodyModel(robot), floor=True,
                               obstacles=random_obstacles(rng, robot.reach))
    configurations = np.array([robot.random(rng) for _ in range(50)])
    frames = np.array([robot.frames(q) for q in configurations])
    batch = checker.smallest_distances(frames)
    one_by_one = [checker.clearance(f).distance for f in frames]
    np.testing.assert_allclose(batch, one_by_one, rtol=0.0, atol=1e-12)
    # every pair measured, and a stack of any shape
    exact = checker.distances(frames.reshape((5, 10) + frames.shape[1:]), exact=True)
    np.testing.assert_allclose(exact.reshape(50, -1),
                               [checker.distances(f, exact=True) for f in frames],
                               rtol=0.0, atol=1e-12)


def test_a_configuration_of_many_pairs_with_solids_is_bounded_by_spheres_first(monkeypatch):
    robot = load_preset('panda')
    rng = np.random.default_rng(9)
    checker = CollisionChecker(BodyModel(robot), floor=True,
                               obstacles=random_obstacles(rng, robot.reach, count=30))
    monkeypatch.setattr(collision, 'NEAR_ROWS', 0)  # as if those 180 pairs were 500 or more
    for q in (robot.random(rng) for _ in range(100)):
        frames = robot.frames(q)
        bounded, exact = checker.distances(frames), checker.distances(frames, exact=True)
        assert bounded.min() == pytest.approx(exact.min(), abs=1e-12)
        np.testing.assert_array_equal(bounded < 0.0, exact < 0.0)
        assert np.all(bounded <= exact + 1e-12)


# ---------------------------------------------------------------------- the protective stop
@settings(max_examples=60, deadline=None)
@given(robots(max_dof=6), st.integers(0, 2 ** 32 - 1))
def test_a_sweep_checks_so_finely_that_no_body_moves_more_than_its_radius(robot, seed):
    rng = np.random.default_rng(seed)
    model = BodyModel(robot)
    start, end = robot.random(rng), robot.random(rng)
    count = sweep_checks(robot, model.radius, start, end)
    path = start + np.linspace(0.0, 1.0, count + 1)[:, None] * (end - start)
    ends = model.segments(robot.frames_batch(path))  # (count + 1, B, 2, 3)
    if len(model):
        moved = np.linalg.norm(np.diff(ends, axis=0), axis=-1).max()
        assert moved <= model.radius * (1.0 + 1e-9)


def test_sweep_checks_are_bounded_and_never_raise_for_any_radius_or_travel():
    robot = load_preset('puma560')
    start, end = robot.home, robot.home + 0.1
    # travel / radius is inf (2.2e-308), or a radius of 0 would divide by it
    for radius in (2.2e-308, 5e-324, 0.0):
        assert sweep_checks(robot, radius, start, end) == MAX_SWEEP_CHECKS
    assert sweep_checks(robot, 0.0, start, start) == 1  # no travel
    for far in (math.inf, math.nan):
        assert sweep_checks(robot, 0.01, start, np.full(6, far)) == 1
    # with bodies of radius 0, a sweep stops when its time is up, neither done nor blocked
    checker = CollisionChecker(BodyModel(robot, radius=0.0),
                               obstacles=[Obstacle('cell/1', BOX, np.eye(4), (0.1, 0.1, 0.1))])
    result = sweep(robot, checker, start, end, seconds=0.0)
    assert isinstance(result, Sweep) and result.blocked is None and not result.complete


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(ORACLE_PRESETS), st.integers(0, 2 ** 32 - 1))
def test_a_sweep_stops_at_the_last_free_configuration_before_a_collision(name, seed):
    robot = load_preset(name)
    rng = np.random.default_rng(seed)
    checker = CollisionChecker(BodyModel(robot), floor=False,
                               obstacles=random_obstacles(rng, robot.reach, count=3))
    start = next((q for q in (robot.random(rng) for _ in range(1000))
                  if checker.clearance(robot.frames(q)).distance >= 0.0), None)
    assume(start is not None)  # an obstacle can fill the whole reach
    end = robot.random(rng)
    result = sweep(robot, checker, start, end, seconds=math.inf)  # no time limit
    assert checker.clearance(robot.frames(result.q)).distance >= 0.0
    needed = sweep_checks(robot, checker.model.radius, start, end)
    if result.blocked is None:
        assert result.complete
        np.testing.assert_array_equal(result.q, end)
        part = sweep(robot, checker, start, end, seconds=0.0)  # one part only
        far = part.distances is None  # clear of everything by more than it travels
        assert part.complete == (far or needed <= CHECK_BUDGET // checker.cost)
        if far:
            clearance = checker.clearance(robot.frames(start)).distance
            assert clearance > 2 * travel_bound(robot, start, end)
    else:
        # the next configuration checked on the way overlaps, on the pair it names
        ahead = result.q + (end - start) / needed
        found = checker.clearance(robot.frames(ahead))
        assert (result.blocked.first, result.blocked.second) in found.depths()


def test_first_blocked_forbids_a_new_or_deeper_overlap_but_not_leaving_one():
    before = np.array([0.1, -0.02])
    path = np.array([[0.05, -0.01],   # out of the second pair's overlap: allowed
                     [0.02, -0.01],   # no deeper: allowed
                     [0.01, -0.015],  # deeper again: forbidden
                     [-0.01, 0.0]])
    assert first_blocked(path, before) == 2
    assert first_blocked(path[:2], before) is None
    assert first_blocked(np.array([[-0.001, -0.03]]), np.array([0.0, -0.02])) == 0


@settings(max_examples=60, deadline=None)
@given(robots(max_dof=6), st.integers(0, 2 ** 32 - 1), st.floats(1e-4, 1.0))
def test_no_point_of_a_body_travels_farther_than_the_bound(robot, seed, fraction):
    rng = np.random.default_rng(seed)
    model = BodyModel(robot)
    start = robot.random(rng)
    end = start + fraction * (robot.random(rng) - start)
    path = start + np.linspace(0.0, 1.0, 50)[:, None] * (end - start)
    ends = model.segments(robot.frames_batch(path))
    if len(model):
        travelled = np.linalg.norm(ends - ends[0], axis=-1).max()
        assert travelled <= travel_bound(robot, start, end) * (1.0 + 1e-9) + 1e-12

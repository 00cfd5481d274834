"""
coal as the oracle of the collision checks: the URDF's own bodies, posed and measured.

coal, the maintained successor of hpp-fcl, measures the URDF's <collision> elements (a
capsule is a cylinder and two spheres), posed by yourdfpy's forward kinematics, with its
GJK/EPA. The gap of two bodies apart is the least of their parts'; the depth of two that
overlap, the shortest translation that separates them, is not, so it is measured with
coal's own capsule, of the URDF cylinder's pose, length and radius.
"""

import functools
import io
import math

import coal
from dh_robot_sim.bodies import frame_along
from dh_robot_sim.collision import BOX, CYLINDER, SPHERE
from dh_robot_sim.urdf import robot_to_urdf
import numpy as np
from urdf_capsules import capsule_elements
import yourdfpy


def coal_obstacle(obstacle):
    """Return (coal geometry, Transform3s) of an Obstacle."""
    x, y, z = obstacle.size
    geometry = {BOX: lambda: coal.Box(x, y, z), SPHERE: lambda: coal.Sphere(x / 2.0),
                CYLINDER: lambda: coal.Cylinder(x / 2.0, z)}[obstacle.shape]()
    return geometry, coal.Transform3s(obstacle.pose[:3, :3], obstacle.pose[:3, 3])


class UrdfBodies:
    """The URDF's <collision> elements of a robot, grouped three to a capsule, via yourdfpy."""

    def __init__(self, robot, model, urdf=None):
        """Read ``urdf`` (text; robot_to_urdf(robot) if None), of ``model``'s capsules."""
        self.urdf = yourdfpy.URDF.load(io.StringIO(urdf or robot_to_urdf(robot)),
                                       build_scene_graph=True, load_meshes=False)
        self.robot = robot
        # per capsule: [(link, 4x4 link <- part, coal geometry)] * 3
        self.parts = [[(capsule.name, element.origin, self._geometry(element))
                       for element in elements]
                      for capsule, elements in zip(model.capsules,
                                                   capsule_elements(self.urdf, model))]

    @staticmethod
    def _geometry(element):
        geometry = element.geometry
        if geometry.cylinder is not None:
            return coal.Cylinder(geometry.cylinder.radius, geometry.cylinder.length)
        return coal.Sphere(geometry.sphere.radius)

    def posed(self, q):
        """Return per capsule [(coal geometry, Transform3s in the world)] at q."""
        self.urdf.update_cfg(dict(zip(self.robot.joint_names, q)))
        posed = []
        for parts in self.parts:
            link_pose = self.urdf.get_transform(parts[0][0], 'world')
            posed.append([(geometry, self._transform(link_pose @ origin))
                          for _, origin, geometry in parts])
        return posed

    @staticmethod
    def _transform(pose):
        return coal.Transform3s(pose[:3, :3], pose[:3, 3])


def coal_request(loose=False):
    """
    Return coal's DistanceRequest for signed distances, as tight as it stays reliable.

    ``loose``: its EPA at its defaults, 1e-6 in 64 steps, which leave segments through a
    cylinder up to 3.1e-6 m too shallow (in 10,000), and never too deep. At 1e-7 in 128
    steps they came within 4.5e-7 m, but for 1 in 10,000 it went astray, 2.4 cm too deep
    (at 1e-8, 1 in 100, or to -1.8e308 m).
    """
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    request.gjk_tolerance = 1e-10  # tighter, GJK can stop short: 1e-12 gave 0.18 for 0.30
    if not loose:
        request.epa_tolerance = 1e-7
        request.epa_max_iterations = 128
    return request


def coal_distance(first, second, loose=False):
    """Return coal's signed distance between two unions of (geometry, transform) (m)."""
    request = coal_request(loose)
    best = math.inf
    for geometry_a, pose_a in first:
        for geometry_b, pose_b in second:
            result = coal.DistanceResult()
            best = min(best, coal.distance(geometry_a, pose_a, geometry_b, pose_b, request,
                                           result))
    return best


def assert_as_deep_as_coal(ours, tight, loose, err_msg=''):
    """
    Assert that ``ours``, signed distances (m) of overlapping pairs, are coal's.

    Within 1e-6 m of ``tight``, coal's with coal_request(); where that went astray, deeper
    than ours, within 5e-6 m of coal's loose figures and not deeper than them: ``loose``,
    a function of the indices of those pairs, returns them.
    """
    ours, tight = np.atleast_1d(ours), np.atleast_1d(tight)
    astray = np.flatnonzero(~(np.abs(ours - tight) <= 1e-6))
    if len(astray):
        np.testing.assert_array_less(tight[astray], ours[astray], err_msg=err_msg)
        shallower = np.asarray(loose(astray)) - ours[astray]
        assert np.all((shallower >= -1e-9) & (shallower <= 5e-6)), err_msg


def coal_capsule(start, end, radius):
    """Return (coal Capsule, Transform3s) of the segment start-end (world, m) and radius."""
    frame = frame_along(np.asarray(start, dtype=float), np.asarray(end, dtype=float))
    return (coal.Capsule(radius, float(np.linalg.norm(np.subtract(end, start)))),
            coal.Transform3s(frame[:3, :3], frame[:3, 3]))


FLOOR = [(coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0), coal.Transform3s())]


@functools.lru_cache(maxsize=1)
def _pairs(checker):
    return checker.pairs


def oracle_distances(checker, posed, capsules=False, which=None, loose=False):
    """
    Return coal's signed distance of checker.pairs, in its order, or of pairs ``which``.

    ``posed``: UrdfBodies.posed(q). ``capsules``: each body as coal's capsule, of its URDF
    cylinder's pose, length and radius, not as the union of its parts. ``loose``: with
    coal_request(loose=True).
    """
    obstacles = {f'obstacle {o.label}': [coal_obstacle(o)] for o in checker.obstacles}
    if capsules:
        posed = [[(coal.Capsule(cylinder.radius, 2.0 * cylinder.halfLength), pose)]
                 for (cylinder, pose), *_ in posed]
    pairs = _pairs(checker)
    distances = []
    for index in range(len(pairs)) if which is None else which:
        _, second, bodies = pairs[index]
        other = (posed[bodies[1]] if len(bodies) == 2
                 else FLOOR if second == 'the floor' else obstacles[second])
        distances.append(coal_distance(posed[bodies[0]], other, loose))
    return np.array(distances)

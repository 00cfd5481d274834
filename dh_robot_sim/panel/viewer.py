"""
MarkerSpecs drawn in a viser scene, applied as RViz applies markers: by (ns, id).

``MarkerViewer.add(spec)`` creates a scene node for a new (ns, id) and, for one already
drawn, moves it when only its pose changed (cheap: one small message) or redraws it when
its shape, colour or points changed; ``delete`` and ``delete_all`` remove. Every marker
kind dh_sim_node publishes is drawn in its colour: CYLINDER, CUBE, SPHERE, SPHERE_LIST,
LINE_LIST, LINE_STRIP, TRIANGLE_LIST (the cone), POINTS and TEXT_VIEW_FACING (a label).
Never imports rclpy.
"""

from dataclasses import replace

import numpy as np

from ..kinematics import matrix_to_quaternion

MAX_POINTS = 1_000_000  # of one marker: the densest workspace cloud has 200,000
MAX_COORDINATE = 1e9  # the largest number (m, or a colour) a marker may carry
MAX_TEXT = 10_000  # characters of a label
KINDS = ('CYLINDER', 'CUBE', 'SPHERE', 'SPHERE_LIST', 'LINE_LIST', 'LINE_STRIP',
         'TRIANGLE_LIST', 'POINTS', 'TEXT_VIEW_FACING')


def rgb(color):
    """Return an (r, g, b, a) colour of floats in [0, 1] as viser's (r, g, b) of 0..255."""
    return tuple(int(round(255 * min(max(float(c), 0.0), 1.0))) for c in color[:3])


def opacity(color):
    """Return viser's opacity of an (r, g, b, a) colour: None when opaque."""
    alpha = float(color[3])
    return None if alpha >= 1.0 else max(alpha, 0.0)


def wxyz_position(pose):
    """Return (wxyz quaternion, position) of a 4x4 pose, as viser takes them."""
    x, y, z, w = matrix_to_quaternion(pose[:3, :3])
    return (w, x, y, z), tuple(float(v) for v in pose[:3, 3])


def _shape(spec):
    """
    Return (style, points) of a marker: what must be equal for it to be moved, not redrawn.

    A line, a one-colour cloud or a label whose style is unchanged takes its new points or
    text in place.
    """
    points = None if spec.points is None else spec.points.tobytes()
    colors = None if spec.colors is None else np.asarray(spec.colors, dtype=float).tobytes()
    return (spec.kind, spec.scale, tuple(spec.color), colors), (points, spec.text)


def _segments(spec):
    """Return a LINE_LIST's or LINE_STRIP's points as viser's (N, 2, 3) segments."""
    points = np.asarray(spec.points, dtype=float)
    if spec.kind == 'LINE_STRIP':
        return np.stack([points[:-1], points[1:]], axis=1)
    return points[:len(points) // 2 * 2].reshape(-1, 2, 3)


def draw(scene, name, spec):
    """Add ``spec`` to a viser scene as node ``name``; return its handle, or None if empty."""
    wxyz, position = wxyz_position(spec.pose)
    where = {'wxyz': wxyz, 'position': position}
    kind, (sx, sy, sz) = spec.kind, spec.scale
    color, alpha = rgb(spec.color), opacity(spec.color)
    if kind == 'CYLINDER':
        return scene.add_cylinder(name, radius=0.5, height=1.0, color=color, opacity=alpha,
                                  scale=(sx, sy, sz), **where)
    if kind == 'CUBE':
        return scene.add_box(name, color=color, dimensions=(sx, sy, sz), opacity=alpha,
                             **where)
    if kind == 'SPHERE':
        return scene.add_icosphere(name, radius=0.5, color=color, scale=(sx, sy, sz),
                                   opacity=alpha, **where)
    if kind == 'TEXT_VIEW_FACING':
        return scene.add_label(name, spec.text or '', **where)
    if spec.points is None or len(spec.points) == 0:
        return None
    points = np.asarray(spec.points, dtype=np.float32)
    if kind in ('LINE_LIST', 'LINE_STRIP'):
        segments = _segments(spec)
        if not len(segments):
            return None
        if spec.colors is not None and kind == 'LINE_LIST':  # a colour per point, as RViz
            color = np.array([rgb(c) for c in np.asarray(spec.colors, dtype=float)],
                             dtype=np.uint8)[:2 * len(segments)].reshape(-1, 2, 3)
        return scene.add_line_segments(name, segments, color, thickness=sx, **where)
    if kind == 'TRIANGLE_LIST':
        count = len(points) // 3 * 3
        return scene.add_mesh_simple(name, points[:count], np.arange(count).reshape(-1, 3),
                                     color=color, opacity=alpha, side='double', **where)
    if kind in ('POINTS', 'SPHERE_LIST'):
        colors = color if spec.colors is None else np.array(
            [rgb(c) for c in np.asarray(spec.colors, dtype=float)], dtype=np.uint8)
        return scene.add_point_cloud(name, points, colors, point_size=sx,
                                     point_shape='circle', **where)
    return None


def marker_problem(spec):
    """Return why a MarkerSpec cannot be drawn (non-finite or oversized), or None."""
    name = f'marker {str(spec.ns)[:64]}/{spec.id}'
    for array in (spec.points, spec.colors):
        if array is not None and len(array) > MAX_POINTS:
            return f'{name}: {len(array):,} points, more than {MAX_POINTS:,}'
    if spec.text is not None and len(spec.text) > MAX_TEXT:
        return f'{name}: a text of {len(spec.text):,} characters'
    numbers = [np.asarray(spec.pose, dtype=float), np.asarray(spec.scale, dtype=float),
               np.asarray(spec.color, dtype=float)] + [
        np.asarray(array, dtype=float) for array in (spec.points, spec.colors)
        if array is not None]
    # NaN fails every comparison, so one test per array finds NaN, inf and the too large
    if all((np.abs(array) <= MAX_COORDINATE).all() for array in numbers):
        return None
    if not all(np.isfinite(array).all() for array in numbers):
        return f'{name}: NaN or inf in its pose, scale, colour or points'
    return f'{name}: a number beyond 1e9'


def _points_in_place(handle, spec):
    """Give a drawn line, cloud or label ``spec``'s points or text; return whether it could."""
    if spec.kind == 'TEXT_VIEW_FACING':
        handle.text = spec.text or ''
        return True
    if spec.kind in ('LINE_LIST', 'LINE_STRIP'):
        segments = _segments(spec)
        if len(segments):
            handle.points = segments.astype(np.float32)
            return True
    elif spec.kind in ('POINTS', 'SPHERE_LIST') and spec.colors is None and len(spec.points):
        handle.points = np.asarray(spec.points, dtype=np.float32)
        return True
    return False


class MarkerViewer:
    """The markers standing in a viser scene under ``root``, keyed by (ns, id)."""

    def __init__(self, scene, root):
        self._scene = scene
        self._root = root.rstrip('/')
        self._drawn = {}  # (ns, id) -> (handle, shape)
        self.specs = {}  # (ns, id) -> MarkerSpec: what is standing

    def _name(self, key):
        ns, marker_id = key
        return f'{self._root}/{ns or "_"}/{marker_id}'

    def add(self, spec):
        """
        Draw ``spec``, or move its drawn (ns, id) when only the pose or points changed.

        Return None, or why the marker was left out (what stood under its (ns, id) stays).
        """
        problem = marker_problem(spec)
        if problem:
            return problem
        if spec.colors is not None and (spec.points is None
                                        or len(spec.colors) != len(spec.points)):
            spec = replace(spec, colors=None)  # as RViz: one colour for all
        try:
            self._add(spec)
        except (ValueError, TypeError) as error:  # viser's own checks: the marker is left out
            self.specs.pop((spec.ns, spec.id), None)
            return f'marker {spec.ns}/{spec.id}: {error}'
        return None

    def _add(self, spec):
        key = (spec.ns, spec.id)
        previous = self.specs.get(key)
        self.specs[key] = spec
        shape = _shape(spec)
        drawn = self._drawn.get(key)
        if drawn is not None and drawn[1][0] == shape[0] and (
                drawn[1][1] == shape[1] or _points_in_place(drawn[0], spec)):
            handle = drawn[0]
            if previous is None or not np.array_equal(previous.pose, spec.pose):
                handle.wxyz, handle.position = wxyz_position(spec.pose)
            self._drawn[key] = (handle, shape)
            return
        if drawn is not None:
            drawn[0].remove()
        handle = draw(self._scene, self._name(key), spec)
        if handle is None:
            self._drawn.pop(key, None)
        else:
            self._drawn[key] = (handle, shape)

    def delete(self, ns, marker_id):
        """Remove marker (ns, id), if standing."""
        self.specs.pop((ns, marker_id), None)
        drawn = self._drawn.pop((ns, marker_id), None)
        if drawn is not None:
            drawn[0].remove()

    def delete_all(self):
        """Remove every marker."""
        for handle, _ in self._drawn.values():
            handle.remove()
        self._drawn.clear()
        self.specs.clear()

    def set_visible(self, visible):
        """Show or hide every marker."""
        for handle, _ in self._drawn.values():
            handle.visible = visible

    def __len__(self):
        """Return the number of markers drawn."""
        return len(self._drawn)


__all__ = ['draw', 'KINDS', 'marker_problem', 'MarkerViewer', 'opacity', 'rgb', 'wxyz_position']

# Copyright 2026 dh_robot_sim contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
dh_sim_snapshot: the robot's markers rendered to PNG with matplotlib, without RViz.

    dh_sim_snapshot --preset puma560 --deg -60 30 -10 -20 90 -180 --output puma.png

Draws the same geometry as robot_markers (markers.RobotScene): the shaded ground and back
walls, links, joints, the green base, the gripper, the red end-effector point with its
projections, and the n/o/a/P table beside the 3D view.
"""

import sys

from .cli import (add_robot_arguments, clamp_with_warnings, EXIT_USAGE, OneLineParser,
                  robot_and_configuration)
from .markers import readout_text, RobotScene

DPI = 100


def render(robot, q, output, width=960, height=640, azimuth=-60.0, elevation=25.0, title=''):
    """Write a PNG of ``robot`` at ``q`` (rad / m) to ``output``; return its path."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    scene = RobotScene(robot, show_readout=False)
    specs = scene.markers(q)
    figure = pyplot.figure(figsize=(width / DPI, height / DPI), dpi=DPI)
    axes = figure.add_axes([0.0, 0.0, 0.7, 1.0], projection='3d')
    (x0, y0, z0), (x1, y1, z1) = scene.room_min, scene.room_max
    walls = [[(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)],
             [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)],
             [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)]]
    axes.add_collection3d(Poly3DCollection(walls, facecolors=[(0.85, 0.85, 0.8, 0.6),
                                                              (0.9, 0.9, 0.92, 0.5),
                                                              (0.9, 0.9, 0.92, 0.5)]))
    for spec in specs:
        _draw(axes, spec, Poly3DCollection)
    axes.set_xlim(x0, x1)
    axes.set_ylim(y0, y1)
    axes.set_zlim(z0, z1)
    axes.set_box_aspect((x1 - x0, y1 - y0, z1 - z0))
    axes.view_init(elev=elevation, azim=azimuth)
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')
    axes.set_zlabel('z (m)')
    figure.text(0.77, 0.62, readout_text(robot.fk(q)), family='monospace', fontsize=11,
                va='top')
    if title:
        figure.text(0.77, 0.9, title, fontsize=12, va='top')
    figure.savefig(output, dpi=DPI)
    pyplot.close(figure)
    return output


def _world_points(spec):
    """Return a spec's points in the world frame (K x 3)."""
    return spec.points @ spec.pose[:3, :3].T + spec.pose[:3, 3]


def _draw(axes, spec, polygons):
    """Draw one MarkerSpec on 3D ``axes``; the room grid is left to the shaded walls."""
    colour = spec.color[:3]
    if spec.ns == 'room':
        return
    if spec.kind == 'TRIANGLE_LIST':
        axes.add_collection3d(polygons(_world_points(spec).reshape(-1, 3, 3),
                                       facecolors=colour, edgecolors='none'))
    elif spec.kind == 'LINE_LIST':
        width = 7.0 if spec.ns == 'links' else 1.2
        for a, b in _world_points(spec).reshape(-1, 2, 3):
            axes.plot(*zip(a, b), color=colour, linewidth=width, solid_capstyle='round')
    elif spec.kind in ('CYLINDER', 'CUBE'):
        half = 0.5 * spec.scale[2] * spec.pose[:3, 2]
        centre = spec.pose[:3, 3]
        axes.plot(*zip(centre - half, centre + half), color=colour,
                  linewidth=12 if spec.ns == 'joints' else 5)
    elif spec.kind == 'SPHERE':
        size = 80 if spec.id == 0 else 25
        axes.scatter(*spec.pose[:3, 3], color=colour, s=size, depthshade=False)


def main(argv=None):
    """Run dh_sim_snapshot; return the exit code (0, or 2 for bad input)."""
    parser = OneLineParser(prog='dh_sim_snapshot', description=__doc__.split('\n')[1])
    add_robot_arguments(parser)
    parser.add_argument('--output', '-o', default='snapshot.png', help='PNG to write')
    parser.add_argument('--azimuth', type=float, default=-60.0, help='view azimuth (deg)')
    parser.add_argument('--elevation', type=float, default=25.0, help='view elevation (deg)')
    parser.add_argument('--width', type=int, default=960, help='pixels, at least 640')
    parser.add_argument('--height', type=int, default=640, help='pixels, at least 480')
    args = parser.parse_args(argv)
    if args.width < 640 or args.height < 480:
        parser.error('the picture must be at least 640 x 480')
    try:
        robot, q, label = robot_and_configuration(args)
        q, warnings = clamp_with_warnings(robot, q)
        for line in warnings:
            print(line, file=sys.stderr)
        render(robot, q, args.output, args.width, args.height, args.azimuth, args.elevation,
               title=label)
    except (ValueError, OSError) as error:
        print(f'dh_sim_snapshot: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    print(args.output)
    return 0


if __name__ == '__main__':
    sys.exit(main())

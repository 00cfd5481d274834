"""
dh_sim_snapshot: the robot's markers rendered to PNG with matplotlib, without RViz.

    dh_sim_snapshot --preset puma560 --deg -60 30 -10 -20 90 -180 --output puma.png
    dh_sim_snapshot --live --output now.png
    dh_sim_snapshot --preset scara --workspace --output scara_workspace.png

Draws the same geometry as robot_markers (markers.RobotScene): the shaded ground and back
walls, links, joints, the green base, the gripper, the red end-effector point with its
projections, and the n/o/a/P table beside the 3D view. ``--live`` draws what a running
dh_sim_node publishes on robot_markers and end_effector_pose; ``--workspace`` adds the
reachable workspace (offline: sampled here; live: the node's ~/workspace).
"""

import os
import sys

import numpy as np

from .cli import (add_robot_arguments, clamp_with_warnings, EXIT_USAGE, OneLineParser,
                  robot_and_configuration)
from .markers import readout_text, RobotScene, room_of, world_points
from .workspace import DEFAULT_SAMPLES, sample_workspace, workspace_spec

DPI = 100
EXIT_NOTHING_SEEN = 1


class View:
    """
    What a picture shows: MarkerSpecs, the room box and the end-effector pose.

    room_min / room_max: opposite corners of the room (m, world frame); end_effector: the
    4x4 world <- tool pose for the n/o/a/P table; title: a line of text, or ''.
    """

    __slots__ = ('specs', 'room_min', 'room_max', 'end_effector', 'title')

    def __init__(self, specs, room_min, room_max, end_effector, title=''):
        self.specs = specs
        self.room_min = np.asarray(room_min, dtype=float)
        self.room_max = np.asarray(room_max, dtype=float)
        self.end_effector = end_effector
        self.title = title


def robot_view(robot, q, title='', workspace_samples=0, rng=None):
    """Return the View of ``robot`` at ``q`` (rad / m), with a sampled workspace if asked."""
    scene = RobotScene(robot, show_readout=False)
    specs = scene.markers(q)
    if workspace_samples:
        specs.append(workspace_spec(sample_workspace(robot, workspace_samples, rng),
                                    scene.size))
    return View(specs, scene.room_min, scene.room_max, robot.fk(q), title)


def render(robot, q, output, width=960, height=640, azimuth=-60.0, elevation=25.0, title='',
           workspace_samples=0):
    """Write a PNG of ``robot`` at ``q`` (rad / m) to ``output``; return its path."""
    return render_view(robot_view(robot, q, title, workspace_samples), output, width, height,
                       azimuth, elevation)


def render_view(view, output, width=960, height=640, azimuth=-60.0, elevation=25.0):
    """Write a PNG of a View to ``output`` (width x height pixels); return its path."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    figure = pyplot.figure(figsize=(width / DPI, height / DPI), dpi=DPI)
    axes = figure.add_axes([0.0, 0.0, 0.66, 1.0], projection='3d')
    fontsize = 10.0 * width / 960
    (x0, y0, z0), (x1, y1, z1) = view.room_min, view.room_max
    walls = [[(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)],
             [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)],
             [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)]]
    axes.add_collection3d(Poly3DCollection(walls, facecolors=[(0.85, 0.85, 0.8, 0.6),
                                                              (0.9, 0.9, 0.92, 0.5),
                                                              (0.9, 0.9, 0.92, 0.5)]))
    axes.computed_zorder = False  # stacked: walls, the workspace cloud, the robot, the red point
    for layer, spec in enumerate(sorted(view.specs, key=_layer), start=2):
        _draw(axes, spec, Poly3DCollection, layer)
    axes.set_xlim(x0, x1)
    axes.set_ylim(y0, y1)
    axes.set_zlim(z0, z1)
    axes.set_box_aspect((x1 - x0, y1 - y0, z1 - z0))
    axes.view_init(elev=elevation, azim=azimuth)
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')
    axes.set_zlabel('z (m)')
    if view.end_effector is not None:
        figure.text(0.74, 0.62, readout_text(view.end_effector), family='monospace',
                    fontsize=fontsize, va='top')
    if view.title:
        figure.text(0.74, 0.9, view.title, fontsize=1.1 * fontsize, va='top')
    figure.savefig(output, dpi=DPI)
    pyplot.close(figure)
    return output


def _layer(spec):
    """Return the stacking rank of a spec: the workspace cloud lowest, the red point on top."""
    if spec.kind == 'POINTS':
        return 0
    return 2 if (spec.ns, spec.id) == ('projection', 0) else 1


def _draw(axes, spec, polygons, zorder):
    """Draw one MarkerSpec on 3D ``axes`` at ``zorder``; the room grid is left to the walls."""
    colour = spec.color[:3]
    if spec.ns == 'room':
        return
    if spec.kind == 'TRIANGLE_LIST':
        axes.add_collection3d(polygons(world_points(spec).reshape(-1, 3, 3),
                                       facecolors=colour, edgecolors='none', zorder=zorder))
    elif spec.kind == 'LINE_LIST':
        width = 7.0 if spec.ns == 'links' else 1.2
        for a, b in world_points(spec).reshape(-1, 2, 3):
            axes.plot(*zip(a, b), color=colour, linewidth=width, solid_capstyle='round',
                      zorder=zorder)
    elif spec.kind in ('CYLINDER', 'CUBE'):
        half = 0.5 * spec.scale[2] * spec.pose[:3, 2]
        centre = spec.pose[:3, 3]
        axes.plot(*zip(centre - half, centre + half), color=colour,
                  linewidth=12 if spec.ns == 'joints' else 5, zorder=zorder)
    elif spec.kind == 'SPHERE':
        axes.scatter(*spec.pose[:3, 3], color=colour, s=80, depthshade=False, zorder=zorder)
    elif spec.kind == 'SPHERE_LIST':
        points = world_points(spec)
        axes.scatter(points[:, 0], points[:, 1], points[:, 2], color=colour, s=25,
                     depthshade=False, zorder=zorder)
    elif spec.kind == 'POINTS':
        points = world_points(spec)
        colours = spec.colors[:, :3] if spec.colors is not None else colour
        axes.scatter(points[:, 0], points[:, 1], points[:, 2], c=colours, s=1.5, alpha=0.35,
                     depthshade=False, linewidths=0, zorder=zorder)


# ---------------------------------------------------------------------- live
def live_view(namespace='', timeout=5.0, with_workspace=False, ros_args=None):
    """
    Return the View of a running dh_sim_node, from its robot_markers and end_effector_pose.

    With ``with_workspace`` the node's ~/workspace is called first and its cloud drawn.
    Raises TimeoutError naming the topic or service that stayed silent.
    """
    import time

    from geometry_msgs.msg import PoseStamped
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_srvs.srv import Trigger
    from visualization_msgs.msg import MarkerArray

    from .ros.conversions import markers_in_view, pose_to_matrix
    from .ros.qos import LATCHED as latched
    context = rclpy.Context()
    rclpy.init(args=ros_args, context=context)
    node = rclpy.create_node(f'dh_sim_snapshot_{os.getpid()}', namespace=namespace or None,
                             context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def spin_until(condition, what):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise TimeoutError(f'nothing from {what} within {timeout:g} s; '
                                   'is dh_sim_node running in this namespace and domain?')
            executor.spin_once(timeout_sec=0.05)

    try:
        arrays, poses, clouds = [], [], []
        if with_workspace:
            client = node.create_client(Trigger, 'dh_sim_node/workspace')
            spin_until(client.service_is_ready, client.srv_name)
            future = client.call_async(Trigger.Request())
            spin_until(future.done, client.srv_name)
            clouds_sub = node.create_subscription(MarkerArray, 'workspace_markers',
                                                  clouds.append, latched)
            spin_until(lambda: clouds, clouds_sub.topic_name)
        markers_sub = node.create_subscription(MarkerArray, 'robot_markers', arrays.append,
                                               latched)
        pose_sub = node.create_subscription(PoseStamped, 'end_effector_pose', poses.append, 10)
        # A move resends only the moving markers; the whole robot comes at least once a second.
        spin_until(lambda: any(m.ns == 'room' for a in arrays for m in a.markers),
                   markers_sub.topic_name)
        spin_until(lambda: poses, pose_sub.topic_name)
        title = f'live: {node.get_namespace()}'
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    specs = markers_in_view(arrays)
    room_min, room_max = room_of(specs)
    specs += markers_in_view(clouds)
    return View(specs, room_min, room_max, pose_to_matrix(poses[-1].pose), title)


def main(argv=None):
    """Run dh_sim_snapshot; return the exit code (0; 1 when --live sees nothing; 2 bad input)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    ros_args = None
    if '--ros-args' in argv:
        split = argv.index('--ros-args')
        argv, ros_args = argv[:split], ['dh_sim_snapshot'] + argv[split:]
    parser = OneLineParser(prog='dh_sim_snapshot', description=__doc__.split('\n')[1])
    add_robot_arguments(parser)
    parser.add_argument('--output', '-o', default='snapshot.png', help='PNG to write')
    parser.add_argument('--azimuth', type=float, default=-60.0, help='view azimuth (deg)')
    parser.add_argument('--elevation', type=float, default=25.0, help='view elevation (deg)')
    parser.add_argument('--width', type=int, default=960, help='pixels, at least 640')
    parser.add_argument('--height', type=int, default=640, help='pixels, at least 480')
    parser.add_argument('--workspace', action='store_true',
                        help="draw the reachable workspace (live: from the node's ~/workspace)")
    parser.add_argument('--samples', type=int, default=DEFAULT_SAMPLES,
                        help=f'offline workspace samples (default {DEFAULT_SAMPLES})')
    parser.add_argument('--seed', type=int, help='offline workspace random seed, for a '
                        'picture that is the same on every run')
    live = parser.add_argument_group('live')
    live.add_argument('--live', action='store_true',
                      help='draw what a running dh_sim_node publishes')
    live.add_argument('--namespace', default='', help="the node's namespace, e.g. /arm1")
    live.add_argument('--timeout', type=float, default=5.0,
                      help='seconds to wait for the node (default 5)')
    args = parser.parse_args(argv)
    if args.width < 640 or args.height < 480:
        parser.error('the picture must be at least 640 x 480')
    if args.samples < 1:
        parser.error('--samples must be at least 1')
    if args.live and (args.preset or args.params_file or args.deg or args.rad):
        parser.error('--live draws the running robot; leave out --preset, --params-file, '
                     '--deg and --rad')
    try:
        if args.live:
            view = live_view(args.namespace, args.timeout, args.workspace, ros_args)
        else:
            robot, q, label = robot_and_configuration(args)
            q, warnings = clamp_with_warnings(robot, q)
            for line in warnings:
                print(line, file=sys.stderr)
            view = robot_view(robot, q, label, args.samples if args.workspace else 0,
                              np.random.default_rng(args.seed))
        render_view(view, args.output, args.width, args.height, args.azimuth, args.elevation)
    except TimeoutError as error:
        print(f'dh_sim_snapshot: error: {error}', file=sys.stderr)
        return EXIT_NOTHING_SEEN
    except (ValueError, OSError) as error:
        print(f'dh_sim_snapshot: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    except RuntimeError as error:  # rclpy's RCLError, e.g. for bad --ros-args
        print(f'dh_sim_snapshot: error: {str(error).splitlines()[0]}', file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    print(args.output)
    return 0


if __name__ == '__main__':
    sys.exit(main())

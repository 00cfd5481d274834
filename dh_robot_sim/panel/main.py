"""
dh_sim_panel: the seed's control panel in a browser, as a client of a running dh_sim_node.

    dh_sim_panel [--host 127.0.0.1] [--port 8080] [--ros-args -r __ns:=/arm1]
"""

import argparse
import sys

import rclpy
from rclpy.logging import get_logger
from rclpy.utilities import remove_ros_args

from .compat import viser_server
from .node import PANEL_NAME, PanelNode
from ..ros.lifecycle import init_or_report, run_node, shortened

LOOPBACK = ('127.0.0.1', 'localhost', '::1')


def parse_arguments(argv):
    """Return the panel's own options (--host, --port) from ``argv`` without the ROS ones."""
    parser = argparse.ArgumentParser(prog=PANEL_NAME, description=__doc__.split('\n')[1])
    parser.add_argument('--host', default='127.0.0.1',
                        help='address to serve the page on (default 127.0.0.1: this machine)')
    parser.add_argument('--port', type=int, default=8080, help='port (default 8080)')
    return parser.parse_args(remove_ros_args(argv)[1:])


def main(args=None):
    """Serve the panel until Ctrl-C or SIGTERM; return 0, or 1 when it cannot start."""
    argv = sys.argv if args is None else args
    options = parse_arguments(argv)
    if not init_or_report(PANEL_NAME, argv):
        return 1
    logger = get_logger(PANEL_NAME)
    try:
        server = viser_server(options.host, options.port)
    except (OSError, RuntimeError) as error:
        logger.error(f'cannot serve on {options.host}:{options.port}: {error}')
        rclpy.try_shutdown()
        return 1
    server.gui.configure_theme(control_width='large')

    def refused(loop, context):  # viser's own check of a page's message: one line, no trace
        error = context.get('exception')
        text = f'{type(error).__name__}: {error}' if error else context.get('message')
        logger.warning(shortened(f'a page message was refused: {text}'),
                       throttle_duration_sec=1.0)
    server.get_event_loop().call_soon_threadsafe(
        server.get_event_loop().set_exception_handler, refused)

    def started(node):  # say where the page is, and what is risky about it
        if server.get_port() != options.port:
            logger.warning(f'port {options.port} is in use; serving on {server.get_port()}')
        if options.host not in LOOPBACK:
            logger.warning(f'serving on {options.host}: anyone who can reach port '
                           f'{server.get_port()} can move the robot')
        host = options.host if ':' not in options.host else f'[{options.host}]'
        print(f'{PANEL_NAME}: open http://{host}:{server.get_port()} for {node.simulator}',
              flush=True)
    return run_node(PANEL_NAME, lambda: PanelNode(server), started, server.stop)


if __name__ == '__main__':
    sys.exit(main())

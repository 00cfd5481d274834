"""
The README's picture of dh_sim_panel: a real node and panel, shot in Debian's Chromium.

    python doc/panel_picture.py doc/images/panel.png

Run by `make pictures`. The node and the panel run in a ROS domain of their own, on
localhost, and end with this script.
"""

import os
import signal
import socket
import subprocess
import sys
import time

DOMAIN = str(1 + (os.getpid() + 25) % 100)
os.environ['ROS_DOMAIN_ID'] = DOMAIN if DOMAIN != os.environ.get('ROS_DOMAIN_ID') else '101'
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

from ament_index_python.packages import get_package_prefix  # noqa: E402

CHROMIUM = '/usr/bin/chromium'
POSE_DEG = (-60.0, 30.0, -10.0, -20.0, 60.0, 0.0)


def program(name):
    """Return the path of an installed dh_robot_sim console script."""
    return os.path.join(get_package_prefix('dh_robot_sim'), 'lib', 'dh_robot_sim', name)


def free_port():
    """Return a free TCP port on 127.0.0.1."""
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


def main(output):
    """Shoot the panel on the Puma 560 at POSE_DEG; write the PNG to ``output``."""
    if not os.path.exists(CHROMIUM):
        print(f'{CHROMIUM} is missing: sudo apt-get install chromium', file=sys.stderr)
        return 1
    from playwright.sync_api import sync_playwright
    port = free_port()
    started = [subprocess.Popen([program('dh_sim_node'), '--ros-args', '-p',
                                 'preset:=puma560']),
               subprocess.Popen([program('dh_sim_panel'), '--port', str(port)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=CHROMIUM,
                args=['--use-angle=swiftshader', '--enable-unsafe-swiftshader'])
            page = browser.new_page(viewport={'width': 1280, 'height': 800})
            time.sleep(2.0)
            page.goto(f'http://127.0.0.1:{port}')
            page.get_by_text('connected to').wait_for(timeout=60000)
            for index, value in enumerate(POSE_DEG, start=1):
                box = page.locator(
                    f'xpath=//label[normalize-space(text())="joint{index}"]/ancestor::div'
                    '[contains(@class, "mantine-Flex-root")][1]'
                    '//input[contains(@class, "NumberInput-input")]').first
                box.click()
                box.press('Control+A')
                box.type(f'{value:g}')
                box.press('Enter')
            page.get_by_role('button', name='Random', exact=True).wait_for(timeout=30000)
            for button in page.locator('.mantine-Notification-closeButton').all():
                button.click()
            time.sleep(3.0)
            page.screenshot(path=output)
            browser.close()
    finally:
        for process in started:
            process.send_signal(signal.SIGINT)
            process.wait(15)
    print(f'wrote {output}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else 'doc/images/panel.png'))

"""
What dh_sim_panel costs: its lag behind the robot, its CPU, and the node's latency beside it.

    python bench/panel.py [rounds]

1. Lag: a commander streams joint_commands at 100 Hz to dh_sim_node (puma560); a panel
   runs in this process on a real viser server and records when each robot_markers array
   has been applied to the scene (its messages queued for the browsers). The lag of an
   update is that time minus the stamp of the joint_states that the markers show (the
   latest one published before the markers were built).
2. CPU: the dh_sim_panel process, with a browser page open on it (Debian's Chromium, when
   /usr/bin/chromium exists) while the node's markers go out at 30 Hz: CPU seconds per
   wall second, from /proc.
3. Latency: command -> pose latency of the node in alternating rounds with and without a
   panel (and its page) running, in the same run. Goal: with / without <= 1.1x.
"""

import bisect
import os
import sys
import time

import harness
import numpy as np

from dh_robot_sim import load_preset  # noqa: I100 - after harness, which sets the ROS domain
from latency import PUMA_LOWER, PUMA_UPPER, run_round, Target
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

CHROMIUM = '/usr/bin/chromium'
RATE = 100.0
WINDOW = 10.0  # s of each measurement


def commander():
    """Sweep joint1 and joint2 at RATE until SIGTERM: the command stream."""
    harness.stream_commands(RATE, lambda k: JointState(
        name=['joint1', 'joint2'], position=[np.sin(0.01 * k), 0.5 * np.cos(0.013 * k)]))


def measure_lag(port):
    """Return the lags (s) of the scene updates of an in-process panel under 100 Hz commands."""
    from dh_robot_sim.panel.compat import viser_server
    from dh_robot_sim.panel.node import PanelNode
    server = viser_server('127.0.0.1', port)
    driver = harness.Driver('bench_lag')
    stamps, lags = [], []
    driver.node.create_subscription(JointState, 'joint_states', lambda m: stamps.append(
        m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec), 1000)
    panel = PanelNode(server, context=driver.context)

    def scene_updated(array):
        built = array.markers[-1].header.stamp if array.markers else None
        if built is None or not stamps:
            return
        shown = bisect.bisect_right(stamps, built.sec + 1e-9 * built.nanosec) - 1
        if shown >= 0:
            lags.append(time.time() - stamps[shown])
    panel.scene_updated = scene_updated
    executor = SingleThreadedExecutor(context=driver.context)
    executor.add_node(panel)
    executor.add_node(driver.node)
    try:
        end = time.monotonic() + WINDOW
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    finally:
        executor.shutdown()
        panel.destroy_node()
        driver.close()
        server.stop()
    return lags[10:]


def open_page(url):
    """Return (playwright, browser, page) with ``url`` open, or None without Chromium."""
    if not os.path.exists(CHROMIUM):
        return None
    from playwright.sync_api import sync_playwright
    playwright = sync_playwright().start()
    browser = playwright.chromium.launch(
        executable_path=CHROMIUM, args=['--use-angle=swiftshader', '--enable-unsafe-swiftshader'])
    page = browser.new_page()
    page.goto(url)
    page.get_by_text('connected to').wait_for(timeout=60000)
    return playwright, browser, page


def close_page(opened):
    """Close what open_page opened."""
    if opened is not None:
        playwright, browser, _ = opened
        browser.close()
        playwright.stop()


def start_panel(port, with_page=True):
    """Start dh_sim_panel on ``port``, with a page open on it; return (process, page)."""
    panel = harness.Process([harness.executable('dh_sim_panel'), '--port', str(port)])
    time.sleep(2.0)
    return panel, open_page(f'http://127.0.0.1:{port}') if with_page else None


def main():
    """Print the lag, the panel's CPU and the latency ratio."""
    if sys.argv[1:] == ['--commander']:
        return commander()
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    puma = load_preset('puma560')
    simulator = harness.Process.simulator('-p', 'preset:=puma560')
    stream = harness.command_stream(__file__)
    try:
        time.sleep(3.0)
        lags = measure_lag(harness.free_port())
        panel, page = start_panel(harness.free_port())
        before = panel.cpu_seconds()
        time.sleep(WINDOW)
        cpu = (panel.cpu_seconds() - before) / WINDOW
        close_page(page)
        panel.stop()
    finally:
        stream.stop()
    driver = harness.Driver('bench_panel_latency')
    target = Target(driver, '', lambda q: puma.fk(q)[:3, 3])
    rng = np.random.default_rng(11)
    conditions = ('without a panel', 'panel, no page', 'panel and a page')
    latencies = {name: [] for name in conditions}
    try:
        driver.spin_until(lambda: target.commands.get_subscription_count() > 0, 30)
        run_round(driver, target, rng.uniform(PUMA_LOWER, PUMA_UPPER, (50, 6)))
        for k in range(rounds):
            for name in (conditions if k % 2 == 0 else conditions[::-1]):
                opened = start_panel(harness.free_port(), name == conditions[2]) \
                    if name != conditions[0] else None
                target.latencies = []
                run_round(driver, target, rng.uniform(PUMA_LOWER, PUMA_UPPER, (100, 6)))
                latencies[name].extend(target.latencies)
                if opened is not None:
                    close_page(opened[1])
                    opened[0].stop()
    finally:
        driver.close()
        simulator.stop()
    median, p90, p99, worst = (1e3 * v for v in harness.percentiles(lags))
    print(f'lag joint_states -> scene update under {RATE:.0f} Hz commands, {len(lags)} updates '
          f'in {WINDOW:.0f} s: median {median:.1f} ms, p90 {p90:.1f}, p99 {p99:.1f}, '
          f'max {worst:.1f}')
    print(f'dh_sim_panel CPU with a page open, markers at 30 Hz: {100 * cpu:.1f}% of a core'
          + ('' if os.path.exists(CHROMIUM) else ' (no browser: no Chromium here)'))
    medians = {}
    for name, values in latencies.items():
        medians[name] = harness.percentiles(values)[0]
        m, q90, q99, top = (1e3 * v for v in harness.percentiles(values))
        print(f'command -> pose, {name:>16}: median {m:.3f} ms, p90 {q90:.3f}, p99 {q99:.3f}, '
              f'{len(values)} commands')
    for name in conditions[1:]:
        print(f'ratio {name} / without: {medians[name] / medians[conditions[0]]:.2f}x '
              '(goal <= 1.1x)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""
Forward-kinematics speed of dh_robot_sim beside Corke's Robotics Toolbox, same run.

    python bench/fk.py            # beside the toolbox's, a test extra of the venv

Prints the median of repeated timings; ratios against the toolbox where it is installed.
"""

import statistics
import timeit

from dh_robot_sim import load_preset
import numpy as np


def per_call(function, number, repeat=7):
    """Return the median time of one call of ``function`` (s), over ``repeat`` runs."""
    return statistics.median(timeit.repeat(function, number=number, repeat=repeat)) / number


def main():
    puma = load_preset('puma560')
    rng = np.random.default_rng(0)
    q = puma.random(rng)
    trajectory = np.array([puma.random(rng) for _ in range(10000)])
    ours_fk = per_call(lambda: puma.fk(q), 20000)
    ours_batch = per_call(lambda: puma.fk_batch(trajectory), 5) / len(trajectory)
    print(f'dh_robot_sim fk (puma560, one configuration): {ours_fk * 1e6:8.2f} us')
    print(f'dh_robot_sim fk_batch (10000 configurations): {ours_batch * 1e9:8.1f} ns per '
          'configuration')
    try:
        import roboticstoolbox as rtb
    except ImportError:
        print('roboticstoolbox-python not installed: no baseline (pip install '
              'roboticstoolbox-python, as requirements/common.txt does)')
        return
    dh_puma = rtb.models.DH.Puma560()
    ets = dh_puma.ets()
    reference = dh_puma.fkine(q).A
    reference[2, 3] -= dh_puma.links[0].d
    assert np.allclose(reference, puma.fk(q), atol=1e-9), 'toolbox and dh_robot_sim disagree'
    toolbox_ets = per_call(lambda: ets.fkine(q), 20000)
    short = trajectory[:500]
    toolbox_dh = per_call(lambda: dh_puma.fkine(short), 3) / len(short)
    print(f'toolbox ETS.fkine (compiled, one configuration): {toolbox_ets * 1e6:8.2f} us')
    print(f'toolbox DHRobot.fkine (trajectory of 500): {toolbox_dh * 1e9:8.1f} ns per '
          'configuration')
    print(f'ratio fk / ETS.fkine: {ours_fk / toolbox_ets:.2f} (goal <= 1)')
    print(f'speed-up fk_batch vs DHRobot.fkine: {toolbox_dh / ours_batch:.0f}x (goal >= 100x)')


if __name__ == '__main__':
    main()

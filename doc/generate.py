"""
Write the generated files: config/<preset>.yaml and the parameter table of doc/interface.md.

    python doc/generate.py        (make params runs it)

Their sources are config/robots/<preset>.yaml and dh_robot_sim/parameters.PARAMETERS;
tests fail while a generated file differs from its source.
"""

import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, ROOT)

from dh_robot_sim.parameters import parameters_markdown  # noqa: E402
from dh_robot_sim.presets import write_explicit_params_files  # noqa: E402

INTERFACE = os.path.join('doc', 'interface.md')  # the page that holds the parameter table
TABLE = re.compile(r'\| name \| type \| default \| meaning \|\n(?:\|.*\|\n)+')


def main():
    """Rewrite config/<preset>.yaml and the parameter table of doc/interface.md; return 0."""
    write_explicit_params_files(os.path.join(ROOT, 'config'))
    path = os.path.join(ROOT, INTERFACE)
    with open(path, encoding='utf-8') as stream:
        page = stream.read()
    updated, count = TABLE.subn(lambda _: parameters_markdown(), page)
    if count != 1:
        raise SystemExit(f'{INTERFACE}: expected one parameter table')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(updated)
    return 0


if __name__ == '__main__':
    sys.exit(main())

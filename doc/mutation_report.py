"""
Score mutmut's run of the pure core, and list the survivors not yet explained.

    mutmut results --all true > mutants/results.txt && python doc/mutation_report.py

Prints per module the mutants killed (a timeout counts as killed), survived, and untested
(no test of the selection calls the function), and the score: killed / all three.
doc/mutants-equivalent.txt lists the survivors judged equivalent: a line
``<mutant name>: <why it changes nothing that matters>``, then the change itself, indented,
one ``- removed`` / ``+ added`` line each. Mutant numbers shift whenever the code does, so
an entry is matched by its function and its change, not by its number; ``--update``
rewrites the file with this run's names, keeping every reason whose change survived again.
Exit code 1 while a survivor or an untested mutant is not listed there.
"""

import ast
import collections
import difflib
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EQUIVALENT = os.path.join(HERE, 'mutants-equivalent.txt')
RESULT = re.compile(r'^\s*(dh_robot_sim\.[\w.]+?)\.x\S*: (.+)$')
MISSED = ('survived', 'no tests')  # 'no tests': no test of the selection calls the function
MUTANT = re.compile(r'^(?P<module>dh_robot_sim(?:\.\w+)+?)\.(?P<function>x\S+?)__mutmut_'
                    r'(?P<number>\d+)$')
HEADER = """\
# Surviving mutants of `make mutants` judged equivalent: a change that alters nothing
# that matters. Each entry is "<mutant>: <why>", then the change, indented. Mutant numbers
# shift with the code, so `python doc/mutation_report.py --update mutants/results.txt`
# matches entries by function and change and renames them; doc/mutation_report.py fails on
# any survivor not listed here.
"""


def read_results(path):
    """Return {mutant name: status} from ``mutmut results --all true`` output."""
    results = {}
    with open(path, encoding='utf-8') as stream:
        for line in stream:
            match = RESULT.match(line)
            if match:
                results[line.split(':')[0].strip()] = match.group(2).strip()
    return results


def read_equivalent(path=EQUIVALENT):
    """Return {mutant name: (reason, change lines)} from the equivalents file."""
    listed = {}
    name = None
    with open(path, encoding='utf-8') as stream:
        for line in stream:
            if not line.strip() or line.startswith('#'):
                continue
            if line[0].isspace() and name is not None:
                listed[name][1].append(line.strip())
            else:
                name, _, reason = line.partition(': ')
                name = name.strip()
                listed[name] = (reason.strip(), [])
    return listed


def _function_sources(module_path):
    """Return {function name: its source lines} for every def in a mutated module."""
    with open(module_path, encoding='utf-8') as stream:
        text = stream.read()
    lines = text.splitlines()
    return {node.name: [lines[node.lineno - 1].replace(node.name, 'function', 1)]
            + lines[node.lineno:node.end_lineno] for node in ast.walk(ast.parse(text))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))}


def mutant_changes(names, mutants_directory='mutants'):
    """Return {mutant name: ['- removed', '+ added', ...]}, read from mutmut's copy."""
    by_module = collections.defaultdict(list)
    for name in names:
        match = MUTANT.match(name)
        if match:
            by_module[match.group('module')].append(match)
    changes = {}
    for module, matches in by_module.items():
        path = os.path.join(mutants_directory, *module.split('.')) + '.py'
        if not os.path.exists(path):
            continue
        sources = _function_sources(path)
        for match in matches:
            function = match.group('function')
            original = sources.get(f'{function}__mutmut_orig')
            mutated = sources.get(f'{function}__mutmut_{match.group("number")}')
            if original is None or mutated is None:
                continue
            changes[match.group(0)] = [
                f'{line[0]} {line[2:].strip()}' for line in
                difflib.ndiff(original, mutated) if line[:1] in '-+']
    return changes


def _key(name, change):
    """Return what identifies a mutant across runs: its function and its change."""
    match = MUTANT.match(name)
    return (match.group('module'), match.group('function')) if match else name, tuple(change)


def update(results, listed, changes, path=EQUIVALENT):
    """Rewrite the equivalents file for this run's survivors; return how many it lists."""
    reasons = {_key(name, change): reason for name, (reason, change) in listed.items()}
    entries = []
    for name in sorted(n for n, s in results.items() if s in MISSED):
        change = changes.get(name)
        reason = reasons.get(_key(name, change)) if change else None
        if reason:
            entries.append(f'{name}: {reason}\n' + ''.join(f'    {c}\n' for c in change))
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(HEADER + ''.join(entries))
    return len(entries)


def main(argv):
    """Print the scores and the unexplained survivors; return 1 if there are any."""
    arguments = [a for a in argv if not a.startswith('--')]
    results = read_results(arguments[0] if arguments else os.path.join('mutants', 'results.txt'))
    listed = read_equivalent()
    missed = [n for n, s in results.items() if s in MISSED]
    changes = mutant_changes(missed)
    if '--update' in argv:
        update(results, listed, changes)
    reasons = {_key(name, change) for name, (_, change) in listed.items()}
    explained = {n for n in missed if n in changes and _key(n, changes[n]) in reasons}
    by_module = collections.defaultdict(collections.Counter)
    for name, status in results.items():
        module = name.split('.x')[0]
        by_module[module][status] += 1
        by_module[module]['explained'] += name in explained
    print(f"{'module':26} {'killed':>7} {'survived':>9} {'untested':>9} {'equivalent':>11} "
          f"{'score':>6}")
    everything = sum(by_module.values(), collections.Counter())
    for module, counts in sorted(by_module.items()) + [('all', everything)]:
        killed = counts['killed'] + counts['timeout']
        total = killed + counts['survived'] + counts['no tests']
        print(f"{module:26} {killed:7} {counts['survived']:9} {counts['no tests']:9} "
              f"{counts['explained']:11} {killed / max(1, total):6.1%}")
    unexplained = sorted(set(missed) - explained)
    for name in unexplained:
        print(f'unexplained {results[name]}: {name}')
    return 1 if unexplained else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))

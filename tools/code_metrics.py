# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Size and structure of the package: lines per package, longest functions, layer breaches.

    python tools/code_metrics.py [ROOT]

ROOT is a checkout (default: this one), so an older commit can be measured the same
way (``git worktree add /tmp/old <commit>``). Prints the lines of each package of
``uw_dataset/``, the ten longest functions, how often each path name of the dataset
layout is spelled outside pipeline/layout.py (path joins and file names, as
test/test_layout.py counts them), and every import that runs up the layers of
docs/development.md.
"""
from __future__ import annotations

import argparse
import ast
import sys
from collections import Counter
from pathlib import Path

# a package may import only those listed for it (and itself, errors, the top package)
ALLOWED = {
    'base': set(),
    'config': {'base'},
    'world': {'base'},
    'core': {'base', 'config'},
    'io': {'base', 'config', 'core'},
    'render': {'base', 'world', 'pipeline.layout'},
    'plot': {'base', 'config', 'core', 'io', 'pipeline.layout'},
    'pipeline': {'base', 'config', 'core', 'world', 'io', 'render', 'plot', 'pipeline'},
    'nodes': {'base', 'config', 'core', 'io', 'pipeline', 'nodes'},
    'cli': {'base', 'config', 'core', 'io', 'pipeline', 'render', 'cli', 'nodes'},
}
FOLDERS = {'scene', 'render', 'bag', 'plots', 'frames', 'report', 'worker', 'euroc', 'tum',
           'thesis', 'kalibr'}
FILES = {'scenario.resolved.yaml', 'simulation_summary.yaml', 'trajectory.csv',
         'waypoint_events.csv', 'scene.blend', 'scene.ply', 'objects.csv', 'markers.csv',
         'scene.json', 'scene_job.json', 'job.json', 'job.probe.json', 'manifest.json',
         'attempts.log', 'export.lock', 'report.md', 'mav*'}
# the modules that may spell them: the layout, and the vehicle prefix's definition
OWNERS = ('pipeline/layout.py', 'base/naming.py')


def _functions(tree: ast.AST) -> list[tuple[int, str]]:
    return [(node.end_lineno - node.lineno + 1, node.name) for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno is not None]


def spellings(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, name) of every layout name spelled in a module (test/test_layout.py uses it)."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            for side in (node.left, node.right):
                if isinstance(side, ast.Constant) and side.value in FOLDERS:
                    found.append((node.lineno, f'/ {side.value}'))
        elif isinstance(node, ast.Constant) and node.value in FILES:
            found.append((node.lineno, str(node.value)))
        elif isinstance(node, ast.JoinedStr) and len(node.values) > 1 and \
                isinstance(node.values[0], ast.Constant) and \
                str(node.values[0].value).endswith('mav'):
            found.append((node.lineno, "f'mav{...}'"))
    return found


def _imports(tree: ast.AST) -> list[str]:
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
        elif isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
    return [n for n in names if n.startswith('uw_dataset.')]


def _breach(package: str, target: str) -> bool:
    parts = target.split('.')
    if len(parts) < 2 or parts[1] in ('errors', package) or package not in ALLOWED:
        return False
    allowed = ALLOWED[package]
    return parts[1] not in allowed and '.'.join(parts[1:3]) not in allowed


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('root', type=Path, nargs='?', default=Path(__file__).parents[1])
    args = parser.parse_args(argv)
    pkg = args.root / 'uw_dataset'
    lines: Counter = Counter()
    functions: list[tuple[int, str]] = []
    spelled: Counter = Counter()
    breaches: list[str] = []
    for path in sorted(pkg.rglob('*.py')):
        rel = path.relative_to(pkg)
        package = rel.parts[0] if len(rel.parts) > 1 else '(top)'
        text = path.read_text()
        tree = ast.parse(text)
        lines[package] += len(text.splitlines())
        functions += [(n, f'{rel}:{name}') for n, name in _functions(tree)]
        if rel.as_posix() not in OWNERS:
            spelled.update(name for _, name in spellings(tree))
        breaches += [f'{rel} -> {t}' for t in _imports(tree) if _breach(package, t)]
    out = sys.stdout
    out.write('lines per package: ' + ', '.join(f'{k} {v}' for k, v in sorted(lines.items()))
              + f' (total {sum(lines.values())})\n')
    out.write('longest functions: ' + ', '.join(f'{name} {n}' for n, name in
                                                sorted(functions, reverse=True)[:10]) + '\n')
    out.write(f'layout names spelled outside the layout: {sum(spelled.values())} ('
              + ', '.join(f'{k} {v}' for k, v in spelled.most_common()) + ')\n')
    out.write(f'imports up the layers: {len(breaches)}\n')
    for line in breaches:
        out.write(f'    {line}\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())

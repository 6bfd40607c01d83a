# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Compare two dataset folders byte for byte: did a change alter what users get.

    python tools/compare_outputs.py OUT_A OUT_B [--group NAME ...]

Groups (default all): ``trajectory`` (the top-level CSVs and the simulation summary),
``euroc`` (every ``mav*/`` file: CSVs, sensor.yaml, Kalibr, every exported image),
``tum``, ``thesis``, ``bag`` (the bag's files; where an MCAP differs, its messages are
compared too, to tell content from container), ``frames`` (the render worker's
images and ground-truth arrays, and the thesis-named links). Left out: what records
*how* a run went rather than what it made (completion records with their seconds,
job files with their absolute paths, logs, plots, the report).

Prints one line per group and the first differing files; exit 0 when everything
compared is identical, 1 otherwise. The bag's metadata names the dataset folder, so
compare folders with the same name (``/tmp/a/demo`` vs ``/tmp/b/demo``).
"""
from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

GROUPS = {
    'trajectory': ('trajectory*.csv', 'waypoint_events*.csv', 'simulation_summary*',
                   'scenario.resolved*'),
    'euroc': ('mav*/**/*',),
    'tum': ('tum/*',),
    'thesis': ('thesis/*',),
    'bag': ('bag/*',),
    'frames': ('render/worker/*/*.png', 'render/worker/*/*.exr', 'render/worker/*/*.npy',
               'frames/*'),
}


def _files(root: Path, patterns: tuple[str, ...]) -> dict[str, Path]:
    out = {}
    for pattern in patterns:
        for path in root.glob(pattern):
            if path.is_file() and not path.name.startswith('.'):
                out[str(path.relative_to(root))] = path
    return out


def _digest(path: Path) -> str:
    sha = hashlib.sha256()
    with open(path, 'rb') as stream:
        for block in iter(lambda: stream.read(1 << 20), b''):
            sha.update(block)
    return sha.hexdigest()


def _mcap_messages_equal(a: Path, b: Path) -> bool:
    from mcap.reader import make_reader

    def messages(path: Path) -> list[tuple[str, int, bytes]]:
        with open(path, 'rb') as stream:
            return [(channel.topic, message.log_time, message.data)
                    for _, channel, message in make_reader(stream).iter_messages()]
    return messages(a) == messages(b)


def compare_group(a: Path, b: Path, name: str) -> tuple[int, list[str]]:
    """Files compared and the differences (one text line each) of one group."""
    files_a, files_b = _files(a, GROUPS[name]), _files(b, GROUPS[name])
    problems = [f'only in {a}: {k}' for k in sorted(set(files_a) - set(files_b))]
    problems += [f'only in {b}: {k}' for k in sorted(set(files_b) - set(files_a))]
    common = sorted(set(files_a) & set(files_b))
    for key in common:
        if _digest(files_a[key]) != _digest(files_b[key]):
            note = ''
            if key.endswith('.mcap'):
                same = _mcap_messages_equal(files_a[key], files_b[key])
                note = ' (messages identical: container only)' if same else ' (messages differ)'
            problems.append(f'differs: {key}{note}')
    return len(common), problems


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('a', type=Path)
    parser.add_argument('b', type=Path)
    parser.add_argument('--group', nargs='+', choices=tuple(GROUPS), default=list(GROUPS))
    parser.add_argument('--show', type=int, default=10, help='differences listed per group')
    args = parser.parse_args(argv)
    for folder in (args.a, args.b):
        if not folder.is_dir():
            parser.error(f'{folder}: not a folder')
    failed = False
    for name in args.group:
        count, problems = compare_group(args.a, args.b, name)
        verdict = ('EMPTY' if not count else
                   f'{len(problems)} DIFFER' if problems else 'identical')
        sys.stdout.write(f'{name:11s} {count:6d} files  {verdict}\n')
        for line in problems[:args.show]:
            sys.stdout.write(f'    {line}\n')
        failed |= bool(problems) or not count
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())

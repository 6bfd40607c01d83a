# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Fuzzing (issue 22 item 1): generated scenarios, mutated bags and mutated EuRoC folders
give exit 0 or one error line, never a traceback, a hang or a file outside the destination.

Each test tries a fixed number of seeded cases, so a run is reproducible;
``UW_FUZZ_SCALE=N`` multiplies them (the campaign in docs/reliability.md).
"""
from __future__ import annotations

import copy
import os
import random
import shutil
import signal
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

import pytest
import yaml

from uw_dataset.cli.main import main

hypothesis = pytest.importorskip('hypothesis')
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEMO = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
SCALE = int(os.environ.get('UW_FUZZ_SCALE', '1'))
SCENARIOS = 200 * SCALE
BAGS = 20 * SCALE
FOLDERS = 20 * SCALE
CALL_LIMIT_S = 60


class Hang(Exception):
    """A command ran past CALL_LIMIT_S."""


@contextmanager
def _deadline(seconds: int = CALL_LIMIT_S) -> Iterator[None]:
    def expired(*_: Any) -> None:
        raise Hang(f'no answer within {seconds} s')
    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _one_line_or_success(code: int, err: str, source: str | None = None) -> None:
    lines = [line for line in err.strip().splitlines() if line]
    if code == 0:
        return
    assert code in (1, 2) and len(lines) == 1, (code, err)
    assert lines[0].startswith('uw-dataset: error: '), lines
    if source is not None and code == 2:
        assert source in lines[0] or lines[0].startswith('uw-dataset: error: --'), lines


# -- generated scenarios ---------------------------------------------------------------------
_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10 ** 12, 10 ** 12),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.lists(st.one_of(st.integers(-5, 5), st.floats(-1e3, 1e3), st.text(max_size=3)),
             max_size=7),
    st.dictionaries(st.text(max_size=6), st.integers(-3, 3), max_size=3))


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path of a document (into mappings and lists)."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, value in node.items():
            out += _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            out += _paths(value, prefix + (index,))
    return out


def _mutate(doc: dict, path: tuple, action: str, value: Any) -> dict:
    doc = copy.deepcopy(doc)
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    if action == 'delete':
        del parent[last]
    elif action == 'add' and isinstance(parent, dict):
        parent[f'{last}_x'] = value
    else:
        parent[last] = value
    return doc


_RICH = {**DEMO, 'scene': {'marine_snow': {'density_per_m3': 50},
                           'growth': {'on': ['pipe']},
                           'vegetation': [{'kind': 'seagrass', 'patches': 2}],
                           'water': {'field': {'layer': {'density': 0.1},
                                               'clouds': [{'center_m': [0, 0, 0],
                                                           'radius_m': 1, 'density': 1}]}}}}
_DOC_PATHS = _paths(_RICH)


@settings(max_examples=SCENARIOS, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture,
                                 HealthCheck.too_slow])
@given(index=st.integers(0, len(_DOC_PATHS) - 1),
       action=st.sampled_from(['set', 'delete', 'add']), value=_VALUES,
       again=st.integers(0, len(_DOC_PATHS) - 1), second=_VALUES)
def test_generated_scenarios_give_exit_0_or_one_line(tmp_path_factory, capsys, index, action,
                                                     value, again, second):
    """A mutated scenario (one or two keys of a rich demo) through ``check``."""
    doc = _mutate(_RICH, _DOC_PATHS[index], action, value)
    try:
        doc = _mutate(doc, _DOC_PATHS[again], 'set', second)
    except (KeyError, IndexError, TypeError):
        pass                                  # the first mutation removed that path
    path = tmp_path_factory.mktemp('s') / 'fuzz.yaml'
    path.write_text(yaml.safe_dump(doc))
    capsys.readouterr()
    with _deadline():
        code = main(['check', str(path)])
    _one_line_or_success(code, capsys.readouterr().err, 'fuzz.yaml')


# -- mutated bags ----------------------------------------------------------------------------
@pytest.fixture(scope='module')
def small_dataset(tmp_path_factory) -> Path:
    doc = copy.deepcopy(DEMO)
    doc['sequence'].update(duration_s=2.0, end_at_last_waypoint=False)
    root = tmp_path_factory.mktemp('fuzz')
    (root / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(root / 'ds')]) == 0
    assert main(['-q', 'bag', str(root / 'ds')]) == 0
    return root / 'ds'


def _mutated_copy(src: Path, dst: Path, rng: random.Random) -> str:
    """Copy a folder and damage one of its files at random; returns what was done."""
    shutil.copytree(src, dst)
    files = sorted(p for p in dst.rglob('*') if p.is_file())
    target = rng.choice(files)
    data = bytearray(target.read_bytes())
    how = rng.choice(['truncate', 'flip', 'garbage', 'delete', 'empty', 'lines'])
    if how == 'truncate' and data:
        data = data[:rng.randrange(len(data))]
    elif how == 'flip' and data:
        for _ in range(rng.randint(1, 20)):
            data[rng.randrange(len(data))] = rng.randrange(256)
    elif how == 'garbage':
        data = bytearray(rng.randbytes(rng.randint(0, 2000)))
    elif how == 'lines':
        lines = data.split(b'\n')
        for _ in range(rng.randint(1, 5)):
            lines[rng.randrange(len(lines))] = rng.choice(
                [b'', b'nan,nan', b'1,2,3', b'../../x.png', b'-1,' + b'9' * 30, b'#'])
        data = bytearray(b'\n'.join(lines))
    if how == 'delete':
        target.unlink()
    else:
        target.write_bytes(bytes(data) if how != 'empty' else b'')
    return f'{how} {target.relative_to(dst)}'


def _outside(root: Path, before: set[str], inside: Path) -> list[str]:
    now = {str(p) for p in root.rglob('*')}
    return sorted(p for p in now - before if not p.startswith(str(inside)))


def _try_mutations(tmp_path: Path, capsys: Any, cases: int, seed: int, copy_of: Any,
                   commands: Any) -> None:
    """``cases`` damaged copies (``copy_of(case, rng)`` -> (source, what)) through
    ``commands(source, dst)``: exit 0 or one line, nothing written outside ``dst``."""
    rng = random.Random(seed)
    for case in range(cases):
        source, what = copy_of(case, rng)
        dst = tmp_path / f'dst{case}'
        before = {str(p) for p in tmp_path.rglob('*')}
        for args in commands(source, dst):
            capsys.readouterr()
            with _deadline():
                code = main(args)
            try:
                _one_line_or_success(code, capsys.readouterr().err)
            except AssertionError as exc:
                raise AssertionError(f'{what}: {args[0]}: {exc}') from None
        assert _outside(tmp_path, before, dst) == [], what
        shutil.rmtree(source)
        shutil.rmtree(dst, ignore_errors=True)


def test_mutated_bags_give_one_line_and_write_only_into_the_destination(small_dataset,
                                                                        tmp_path, capsys):
    def copy_of(case: int, rng: random.Random) -> tuple[Path, str]:
        bag = tmp_path / f'bag{case}'
        return bag, _mutated_copy(small_dataset / 'bag', bag, rng)
    _try_mutations(tmp_path, capsys, BAGS, 22, copy_of, lambda bag, dst: (
        ['info', str(bag)], ['convert', str(bag), str(dst), '--to', 'euroc']))


def test_mutated_euroc_folders_give_one_line_and_write_only_into_the_destination(
        small_dataset, tmp_path, capsys):
    def copy_of(case: int, rng: random.Random) -> tuple[Path, str]:
        folder = tmp_path / f'euroc{case}'
        return folder, _mutated_copy(small_dataset / 'mav0', folder / 'mav0', rng)
    _try_mutations(tmp_path, capsys, FOLDERS, 23, copy_of, lambda folder, dst: (
        ['convert', str(folder), str(dst), '--to', 'bag'],))

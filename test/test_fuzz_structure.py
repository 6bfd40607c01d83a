# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Structural fuzzing (issue 35): damage the shape of every file a user hands us, not only
its values, and get exit 0 or one error line, never a traceback, a hang or a file outside
the destination.

Mutations: lists and mappings nested past (and within) the depth limit at every key path,
long lists, many keys, long keys and strings, a list or a number where a mapping belongs,
alias bombs and recursive aliases, binary junk, and truncation at every byte of a small
valid file. Surfaces: the scenario (``check``), a pilot file, ``--set`` values, the
``--slurm`` file, a render job and its frame records, a foreign EuRoC folder's sensor.yaml
and data.csv (``convert --to bag``), a PLY terrain mesh (``check``; through Blender's
importer with ``scene``) and a ``--scene-blend`` (``render``). Seeded; ``UW_FUZZ_SCALE=N``
multiplies the cases (the campaign in docs/reliability.md).
"""
from __future__ import annotations

import copy
import random
import shutil
import time
from pathlib import Path
from typing import Any, Iterator

import pytest
import yaml

from test_fuzz import DEMO, SCALE, _deadline, _one_line_or_success, _outside, small_dataset
from uw_dataset.cli.main import main
from uw_dataset.core.pilot import PILOT_HEADER
from uw_dataset.render.job import FrameRecord, JobError, RenderJob, is_done

__all__ = ['small_dataset']           # the module fixture, shared with test_fuzz

SENTINEL = 'ZZ_FUZZ_ZZ'
SMALL_SCENARIO = ('sequence: {id: "01", duration_s: 2}\n'
                  'waypoints:\n  poses:\n    - [0, 0, 2, 0, 0, 0]\n'
                  '    - {pose: [1, 0, 2, 0, 0, 0.5], threshold: 0.1}\n'
                  'sensors:\n  cameras: [{name: cam0, resolution: [32, 18]}]\nseed: 3\n')


# -- the mutations: (what, text) pairs, pure functions of the random generator ------------
def _nested(kind: str, depth: int) -> str:
    return ('[' * depth + ']' * depth) if kind == 'list' else \
        ('{a: ' * depth + '1' + '}' * depth)


def _bomb(levels: int = 9) -> tuple[str, str]:
    """Lines defining an exponential alias chain, and the alias that expands it."""
    lines = ['zbomb0: &b0 [x, x, x, x, x, x, x, x, x]']
    lines += [f'zbomb{i}: &b{i} [' + ', '.join([f'*b{i - 1}'] * 9) + ']'
              for i in range(1, levels)]
    return '\n'.join(lines) + '\n', f'*b{levels - 1}'


def _structures(rng: random.Random) -> list[tuple[str, str, str]]:
    """(what, flow text for one value, text before the document) of every kind."""
    bomb_lines, bomb = _bomb()
    depth = rng.choice([65, 200, 3000, 20_000])
    out = [(f'deep list {depth}', _nested('list', depth), ''),
           (f'deep map {depth}', _nested('map', depth), ''),
           ('nested 40 (within the limit)', _nested(rng.choice(['list', 'map']), 40), ''),
           ('long list', '[' + ', '.join(['0'] * rng.choice([5000, 50_000])) + ']', ''),
           ('many keys', '{' + ', '.join(f'k{i}: {i}' for i in range(20_000)) + '}', ''),
           ('long key', '{' + 'k' * rng.choice([257, 5000]) + ': 1}', ''),
           ('long string', '"' + 'x' * rng.choice([65_537, 300_000]) + '"', ''),
           ('key of 200 characters', '{' + 'q' * 200 + ': 1}', ''),
           ('mixed types', rng.choice(['[1, a, {x: 1}, [2], null]', '7', '"a string"',
                                       '[[1, 2], {b: [3]}]', '{0: 1, 1.5: 2}']), ''),
           ('alias bomb', bomb, bomb_lines),
           ('recursive alias', '&r [1, *r]', ''),
           ('huge integer', '9' * 5000, ''),
           ('bad date', '2001-13-45', '')]
    return out


def _at_paths(doc: dict, rng: random.Random, cases: int) -> Iterator[tuple[str, str]]:
    """Texts of ``doc`` with one key path's value replaced by a damaging structure."""
    from test_fuzz import _paths
    paths = _paths(doc)
    for _ in range(cases):
        path = rng.choice(paths)
        what, value, before = rng.choice(_structures(rng))
        mutated = copy.deepcopy(doc)
        parent = mutated
        for key in path[:-1]:
            parent = parent[key]
        parent[path[-1]] = SENTINEL
        text = yaml.safe_dump(mutated, width=10 ** 9).replace(SENTINEL, value, 1)
        yield f'{what} at {".".join(map(str, path))}', before + text


def _junk_and_truncations(valid: str, rng: random.Random,
                          every: int) -> Iterator[tuple[str, str | bytes]]:
    for size in (0, 1, 100, 5000):
        yield f'{size} random bytes', rng.randbytes(size)
    yield 'random printable', ''.join(rng.choice('[]{}:,-&*!|>\'"#%@` \n\tab1')
                                      for _ in range(3000))
    for cut in range(0, len(valid), every):
        yield f'truncated at byte {cut}', valid[:cut]


def _write(path: Path, text: str | bytes) -> Path:
    path.write_bytes(text if isinstance(text, bytes) else text.encode('utf-8'))
    return path


def _run(args: list[str], capsys: Any, what: str, source: str | None = None) -> int:
    capsys.readouterr()
    start = time.monotonic()
    with _deadline():
        code = main(args)
    err = capsys.readouterr().err
    try:
        _one_line_or_success(code, err, source)
    except AssertionError as exc:
        raise AssertionError(f'{what}: {exc}') from None
    assert time.monotonic() - start < 30, f'{what}: {time.monotonic() - start:.1f} s'
    return code


# -- the must-show file ---------------------------------------------------------------------
def test_a_scenario_nested_3000_deep_is_one_line_exit_2_at_once(tmp_path, capsys):
    path = _write(tmp_path / 'deep.yaml', 'sequence: {id: x, duration_s: 2}\nwaypoints: '
                  + '[' * 3000 + ']' * 3000 + '\n')
    capsys.readouterr()
    start = time.monotonic()
    assert main(['check', str(path)]) == 2
    elapsed = time.monotonic() - start
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f'uw-dataset: error: {path}: '), lines
    assert 'nest' in lines[0], lines
    assert elapsed < 1.0, elapsed          # a RecursionError's 3 000 frames took seconds


def test_alias_bombs_and_cycles_are_refused_by_the_limits(tmp_path, capsys):
    before, bomb = _bomb()
    for name, text in (('bomb', f'{before}sequence: {{id: "01", duration_s: 2}}\n'
                                f'waypoints: {{poses: {bomb}}}\n'),
                       ('cycle', 'sequence: &s {id: "01", duration_s: 2, again: *s}\n')):
        path = _write(tmp_path / f'{name}.yaml', text)
        capsys.readouterr()
        assert main(['check', str(path)]) == 2
        err = capsys.readouterr().err
        assert 'past the input limits' in err and ('values' in err or 'recursive' in err), err


def test_limits_leave_a_valid_scenario_and_its_anchors_alone(tmp_path, capsys):
    path = _write(tmp_path / 'ok.yaml', SMALL_SCENARIO.replace(
        '    - [0, 0, 2, 0, 0, 0]\n', '    - &start [0, 0, 2, 0, 0, 0]\n').replace(
        'threshold: 0.1}\n', 'threshold: 0.1}\n    - *start\n'))
    assert main(['check', str(path)]) == 0
    assert capsys.readouterr().out.count('- pose: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]') == 2


# -- scenarios ------------------------------------------------------------------------------
def test_structurally_damaged_scenarios_give_one_line(tmp_path, capsys):
    rng = random.Random(35)
    rich = {**DEMO, 'scene': {'marine_snow': {'density_per_m3': 50},
                              'water': {'field': {'layer': {'density': 0.1}}}}}
    cases = list(_at_paths(rich, rng, 25 * SCALE))
    cases += list(_junk_and_truncations(SMALL_SCENARIO, rng, max(1, 7 // SCALE)))
    for i, (what, text) in enumerate(cases):
        path = _write(tmp_path / f's{i}.yaml', text)
        _run(['check', str(path)], capsys, what, f's{i}.yaml')


def test_damaged_pilot_files_give_one_line(tmp_path, capsys):
    rng = random.Random(36)
    valid = PILOT_HEADER + '\n0,0.1,0,0,0,0,0\n5000000,0,0,0,0,0,0.2\n'
    scenario = _write(tmp_path / 's.yaml', yaml.safe_dump(
        {'sequence': {'id': '01', 'duration_s': 2}, 'vehicle': {'model': 'fossen'},
         'reference': {'kind': 'velocity', 'file': 'pilot.csv'},
         'waypoints': {'poses': [[0, 0, 0, 0, 0, 0]]}}))
    cases = list(_junk_and_truncations(valid, rng, max(1, 4 // SCALE)))
    cases += [('a line of 1 MB', PILOT_HEADER + '\n0,' + '1' * 2 ** 20 + ',0,0,0,0,0\n'),
              ('10 000 columns', PILOT_HEADER + '\n' + ','.join(['0'] * 10_000) + '\n'),
              ('100 000 rows', PILOT_HEADER + '\n' + ''.join(
                  f'{k * 1_000_000},0,0,0,0,0,0\n' for k in range(100_000))),
              ('a stamp of 5000 digits', PILOT_HEADER + '\n' + '9' * 5000 + ',0,0,0,0,0,0\n'),
              ('a folder', None)]
    for what, text in cases:
        pilot = tmp_path / 'pilot.csv'
        shutil.rmtree(pilot, ignore_errors=True)
        pilot.unlink(missing_ok=True)
        if text is None:
            pilot.mkdir()
        else:
            _write(pilot, text)
        _run(['check', str(scenario)], capsys, what)


# -- options and files of the render --------------------------------------------------------
def test_damaged_set_values_give_one_line(tmp_path, capsys):
    rng = random.Random(37)
    values = [('deep', '[' * 5000), ('deep object', '{"a":' * 3000), ('long string',
              '"' + 'x' * (2 ** 20 + 1) + '"'), ('many values', '[' + '0,' * 300_000 + '0]'),
              ('junk', rng.randbytes(200).decode('latin-1')), ('nested ok', '[[[1]]]'),
              ('object', '{"volume_bounces": {"x": [1, 2]}}'), ('NaN', 'NaN')]
    for what, value in values:
        for name in ('uniform_samples', 'cycles', 'view_transform'):
            _run(['render', str(tmp_path / 'none'), '--set', f'{name}={value}'], capsys, what)


def test_damaged_slurm_files_give_one_line(tmp_path):
    from uw_dataset.pipeline.cluster_file import read_slurm_options
    from uw_dataset.render.dask_render import ClusterError
    rng = random.Random(38)
    valid = {'workers': 2, 'queue': 'gpu', 'cores': 8, 'memory': '32GB',
             'job_extra_directives': ['--gres=gpu:1']}
    cases = list(_at_paths(valid, rng, 12 * SCALE))
    cases += list(_junk_and_truncations(yaml.safe_dump(valid), rng, max(1, 5 // SCALE)))
    cases += [('a list', '[1, 2]'), ('workers true', 'workers: true'),
              ('workers a mapping', 'workers: {a: 1}'), ('a number as a key', '1: 2')]
    for i, (what, text) in enumerate(cases):
        path = _write(tmp_path / f'slurm{i}.yaml', text)
        with _deadline():
            try:
                count, options = read_slurm_options(path)
            except ClusterError as exc:
                assert '\n' not in str(exc) and str(path) in str(exc), (what, str(exc)[:300])
                continue
        assert isinstance(count, int) and isinstance(options, dict), what


def _job_text() -> str:
    from test_render_job import _job
    return _job(uniform_samples=4).to_json()


def test_damaged_render_jobs_and_frame_records_are_refused_or_ignored(tmp_path):
    rng = random.Random(39)
    valid = _job_text()
    cases = list(_junk_and_truncations(valid, rng, max(1, 11 // SCALE)))
    cases += [('deep', '[' * 100_000), ('deep in a key', valid.replace(
                  '"frames": [', '"frames": [' + '[' * 5000, 1)),
              ('long string', '{"scene_blend": "' + 'x' * (2 ** 20 + 10) + '"}'),
              ('a list', '[1, 2, 3]'), ('escaped quotes', '{"a\\"": "\\\\"}')]
    for i, (what, text) in enumerate(cases):
        path = _write(tmp_path / f'job{i}.json', text)
        with _deadline():
            try:
                RenderJob.load(path)
            except JobError as exc:
                assert '\n' not in str(exc).rstrip() and str(path) in str(exc), (what, exc)
            assert FrameRecord.read(path) is None, what          # never a record
            assert is_done({'done': path}) in (True, False)


# -- a foreign EuRoC folder -----------------------------------------------------------------
def _folder_cases(small: Path, rng: random.Random) -> Iterator[tuple[str, str, str | bytes]]:
    """(what, file in mav0, new text) of sensor.yaml and data.csv damaged in shape."""
    imu_yaml = (small / 'mav0' / 'imu0' / 'sensor.yaml').read_text()
    doc = yaml.safe_load(imu_yaml.split('\n', 1)[1])
    for what, text in _at_paths(doc, rng, 5 * SCALE):
        yield what, 'imu0/sensor.yaml', '%YAML:1.0\n' + text
    for what, text in _junk_and_truncations(imu_yaml, rng, max(1, 211 // SCALE)):
        yield what, 'imu0/sensor.yaml', text
    data = (small / 'mav0' / 'imu0' / 'data.csv').read_text()
    header = data.split('\n', 1)[0]
    for what, text in _junk_and_truncations(data, rng, max(1, len(data) // (3 * SCALE))):
        yield what, 'imu0/data.csv', text
    yield 'a line of 4 MB', 'imu0/data.csv', header + '\n1,' + '2' * 2 ** 22 + '\n'
    yield '5000 columns', 'imu0/data.csv', header + '\n' + ','.join(['1'] * 5000) + '\n'
    yield 'camera names 5000 long', 'cam0/data.csv', '#timestamp [ns],filename\n1,' \
        + 'a' * 5000 + '.png\n'


def test_structurally_damaged_euroc_folders_give_one_line(small_dataset, tmp_path, capsys):
    rng = random.Random(40)
    for i, (what, name, text) in enumerate(_folder_cases(small_dataset, rng)):
        folder = tmp_path / f'e{i}'
        shutil.copytree(small_dataset / 'mav0', folder / 'mav0')
        _write(folder / 'mav0' / name, text)
        dst = tmp_path / f'dst{i}'
        before = {str(p) for p in tmp_path.rglob('*')}
        _run(['convert', str(folder), str(dst), '--to', 'bag'], capsys, f'{name}: {what}')
        assert _outside(tmp_path, before, dst) == [], what
        shutil.rmtree(folder)
        shutil.rmtree(dst, ignore_errors=True)


# -- meshes and .blend files ----------------------------------------------------------------
PLY = ('ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n'
       'property float z\nelement face 1\nproperty list uchar int vertex_indices\n'
       'end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n')


def _mesh_cases(rng: random.Random) -> Iterator[tuple[str, str | bytes]]:
    yield from _junk_and_truncations(PLY, rng, max(1, 5 // SCALE))
    for count in ('9999999999999', '2147483648', '-1', '1e9', '', '3 3'):
        yield f'vertex count {count!r}', PLY.replace('element vertex 3', f'element vertex {count}')
    yield 'unknown type', PLY.replace('property float y', 'property quaternion y')
    yield 'unknown format', PLY.replace('format ascii 1.0', 'format xml 2.0')
    yield 'binary claiming 10^9 faces', PLY.replace('ascii', 'binary_little_endian').replace(
        'element face 1', 'element face 1000000000')
    yield 'a header of 2 MB', 'ply\n' + 'comment ' + 'x' * 2 ** 21 + '\nend_header\n'
    yield 'non-ASCII header', 'ply\nformat ascii 1.0\ncomment \u00e9\u00e9\nend_header\n'


def _mesh_scenario(tmp_path: Path, mesh: Path) -> Path:
    doc = yaml.safe_load(SMALL_SCENARIO)
    doc['scene'] = {'terrain': {'kind': 'mesh', 'mesh': {'path': mesh.name}}}
    return _write(tmp_path / 'mesh.yaml', yaml.safe_dump(doc))


def test_damaged_ply_meshes_are_refused_by_check(tmp_path, capsys):
    rng = random.Random(41)
    for what, text in _mesh_cases(rng):
        mesh = _write(tmp_path / 'm.ply', text)
        _run(['check', str(_mesh_scenario(tmp_path, mesh))], capsys, what)


def _damaged(valid: bytes, rng: random.Random, cases: int) -> Iterator[tuple[str, bytes]]:
    yield 'random bytes', rng.randbytes(3000)
    for _ in range(cases - 1):
        cut = rng.randrange(len(valid))
        yield f'truncated at {cut}', valid[:cut]


def test_damaged_meshes_through_blender_give_one_line(tmp_path, capsys):
    """Past our header check, into Blender's importers (the campaign tries more)."""
    pytest.importorskip('bpy', reason='bpy (Blender as a module) not installed')
    rng = random.Random(42)
    cases = [('ply: ' + w, '.ply', t) for w, t in _damaged(PLY.encode(), rng, SCALE)]
    obj = b'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
    cases += [('obj: ' + w, '.obj', t) for w, t in _damaged(obj, rng, SCALE)]
    cases += [('gltf: deep JSON', '.gltf', '[' * 100_000)] if SCALE > 1 else []
    for i, (what, suffix, text) in enumerate(cases):
        mesh = _write(tmp_path / f'm{i}{suffix}', text)
        out = tmp_path / f'o{i}'
        _run(['-q', 'scene', str(_mesh_scenario(tmp_path, mesh)), '-o', str(out)], capsys, what)


def test_damaged_scene_blends_give_one_line(small_dataset, tmp_path, capsys):
    pytest.importorskip('bpy', reason='bpy (Blender as a module) not installed')
    rng = random.Random(43)
    out = tmp_path / 'ds'
    shutil.copytree(small_dataset, out, ignore=shutil.ignore_patterns('bag'))
    valid = b'BLENDER-v500' + rng.randbytes(4000)
    for i, (what, text) in enumerate(_damaged(valid, rng, SCALE)):
        blend = _write(tmp_path / f'b{i}.blend', text)
        code = _run(['-q', 'render', str(out), '--scene-blend', str(blend), '--samples', '1',
                     '--overwrite'], capsys, what)
        assert code == 2, what

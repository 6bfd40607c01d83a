# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset reconstruct``: the scoring is exact on a known model; COLMAP runs end to end."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.cli.main import main
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.reconstruct import ReconstructOptions, _scores, similarity

ROOT = Path(__file__).resolve().parents[1]


class _Rigid:
    def __init__(self, rotation: np.ndarray, translation: np.ndarray) -> None:
        self.rotation = SimpleNamespace(matrix=lambda: rotation)
        self.translation = translation


def _model(cameras: dict[int, tuple[np.ndarray, np.ndarray]]) -> SimpleNamespace:
    """A stand-in for a pycolmap Reconstruction holding the given world <- camera poses."""
    images = {i: SimpleNamespace(name=f'{stamp}.png', has_pose=True,
                                 cam_from_world=lambda r=r, c=c: _Rigid(r.T, -r.T @ c))
              for i, (stamp, (r, c)) in enumerate(cameras.items())}
    return SimpleNamespace(images=images, points3D={}, num_points3D=lambda: 0)


def test_similarity_recovers_a_known_transform_even_for_a_straight_pass():
    rng = np.random.default_rng(5)
    centres = np.column_stack([np.linspace(0, 3, 20), np.zeros(20), np.zeros(20)])   # a line
    rotations = [euler_xyz_matrix(rng.normal(0, 0.2, 3)) for _ in centres]
    r, t, s = euler_xyz_matrix(np.array([0.3, -0.2, 1.1])), np.array([4.0, -1.0, 2.0]), 0.37
    est = ((centres - t) @ r) / s                        # the model's frame: ref = s R est + t
    est_rot = [r.T @ q for q in rotations]
    rotation, translation, scale = similarity(est, centres, est_rot, rotations)
    assert np.allclose(rotation, r, atol=1e-12) and scale == pytest.approx(s, rel=1e-12)
    assert np.allclose(translation, t, atol=1e-12)


def test_scores_of_a_perfect_model_are_zero(tmp_path):
    assert main(['-q', 'simulate', str(ROOT / 'config' / 'demo.yaml'), '-o',
                 str(tmp_path / 'demo')]) == 0
    layout = DatasetLayout(tmp_path / 'demo')
    from uw_dataset.io.euroc import read_camera_ground_truth
    stamps, rot, pos = read_camera_ground_truth(layout.mav('0') / 'cam0')
    r, t, s = euler_xyz_matrix(np.array([0.1, 0.2, -0.4])), np.array([1.0, 2.0, 3.0]), 2.0
    model = {int(stamp): (r.T @ q, r.T @ (p - t) / s)
             for stamp, q, p in list(zip(stamps, rot, pos))[:-2]}      # two not registered
    record = _scores(layout, _model(model), ReconstructOptions(), [int(x) for x in stamps])
    assert record['registered'] == len(stamps) - 2
    assert record['unregistered_stamps'] == [int(x) for x in stamps[-2:]]
    assert record['camera_ate']['max_m'] < 1e-9
    assert record['rotation_error_deg']['max'] < 1e-5
    assert record['similarity']['scale'] == pytest.approx(s)


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(['-q', 'simulate', str(ROOT / 'config' / 'demo.yaml'), '-o',
                 str(tmp_path / 'demo')]) == 0
    for args, expect in ((['--images', 'C'], '--images C: expected A or B'),
                         (['--camera', 'cam5'], '--camera cam5: no such camera'),
                         (['--min-track', '1'], '--min-track 1: must be >= 2'),
                         (['--overlap', '-1'], '--overlap -1: must be >= 0'),
                         ([], 'render the dataset first')):
        capsys.readouterr()
        code = main(['reconstruct', str(tmp_path / 'demo'), *args])
        err = capsys.readouterr().err.strip().splitlines()
        if importlib.util.find_spec('pycolmap') is None:
            assert code == 2 and 'pip install "uw_dataset[benchmark]"' in err[0]
            return
        assert code == 2 and len(err) == 1 and expect in err[0], err


@pytest.fixture(scope='module')
def rendered(tmp_path_factory) -> Path:
    """The bundled survey (config/survey.yaml) at 384x216: 31 frames beside a pipe (bpy).

    Without its lamps: the test reconstructs the uniformly lit B images, which the lamps
    do not light, and the lamps' shadow mask (E) would be half of every frame's time.
    """
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    pytest.importorskip('pycolmap')
    import yaml
    root = tmp_path_factory.mktemp('reconstruct')
    doc = yaml.safe_load((ROOT / 'config' / 'survey.yaml').read_text())
    doc['sensors']['cameras'][0]['resolution'] = [384, 216]
    doc['sensors']['lights'] = []
    (root / 'survey.yaml').write_text(yaml.safe_dump(doc))
    assert main(['-q', 'generate', str(root / 'survey.yaml'), '-o', str(root / 'out'),
                 '--preset', 'fast', '--samples', '4']) == 0
    return root / 'out'


def test_colmap_reconstructs_the_pass_accurately_with_our_intrinsics(rendered):
    import json
    assert main(['-q', 'reconstruct', str(rendered), '--min-track', '6']) == 0
    record = json.loads((rendered / 'reconstruction' / 'cam0_B.json').read_text())
    sparse = rendered / 'reconstruction' / 'cam0_B' / 'sparse'
    assert record['render_settings'] == {'preset': 'fast', 'samples': 4, 'lamps': []}
    assert record['images'] == 31 and record['registered_fraction'] >= 0.8, record
    # measured 0.27 % / 0.07 deg / 1.6 cm (262 points; docs/benchmarking.md)
    assert record['camera_ate']['rmse_of_extent'] <= 0.01, record['camera_ate']
    assert record['rotation_error_deg']['median'] <= 0.5, record
    surface = record['surface']                          # ETH3D-style, against the truth
    assert surface['point_to_mesh_median_m'] <= 0.02, surface
    assert surface['accuracy']['10cm'] >= 0.7 and record['points'] > 200, surface
    assert surface['observed_points'] > 10000 and set(surface['completeness']) == \
        {'1cm', '2cm', '5cm', '10cm'}
    from uw_dataset.io.ply import read_point_cloud
    mine, mine_counts = read_point_cloud(rendered / 'reconstruction' / 'cam0_B' / 'observed.ply')
    whole, counts = read_point_cloud(DatasetLayout(rendered).observed_surface)   # every frame
    assert len(whole) == len(mine) == surface['observed_points'] and counts.max() <= 31
    assert np.array_equal(counts, mine_counts)           # --frames 1: the same 31 frames
    camera = [line for line in (sparse / 'cameras.txt').read_text().splitlines()
              if not line.startswith('#')][0].split()
    fu = 3.4 / 6.624 * 384                               # eely500 optics at 384 px
    assert camera[1] == 'PINHOLE' and [float(v) for v in camera[4:]] == pytest.approx(
        [fu, fu, 192.0, 108.0])                          # (191.5, 107.5) + COLMAP's 0.5 px
    tracks = [len(line.split()[8:]) // 2 for line in (sparse / 'points3D.txt').read_text()
              .splitlines() if not line.startswith('#')]
    assert min(tracks) >= 6                              # --min-track 6


def test_variants_table_and_a_rerun_is_identical(rendered, capsys):
    """A variant of the same images (hard links) gives the same model: one thread, one seed.

    Every second frame (``--frames 2``, 16 of 31): the rerun's identity, not the accuracy.
    """
    import json
    import os
    base_sparse = rendered / 'reconstruction' / 'cam0_B' / 'sparse' / 'points3D.txt'
    if not base_sparse.is_file():
        assert main(['-q', 'reconstruct', str(rendered)]) == 0
    twin = DatasetLayout(rendered).variant('same')
    twin.mkdir(parents=True, exist_ok=True)              # its start time: the resolved file
    os.link(DatasetLayout(rendered).resolved, DatasetLayout(twin).resolved)
    for src in [p for top in ('mav0', 'scene', 'render') for p in (rendered / top).rglob('*')]:
        dst = twin / src.relative_to(rendered)
        if src.is_dir():
            dst.mkdir(parents=True, exist_ok=True)
        else:
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.link(src, dst)
    empty = DatasetLayout(rendered).variant('unrendered')
    (empty / 'mav0' / 'cam0').mkdir(parents=True)
    (empty / 'mav0' / 'cam0' / 'sensor.yaml').write_bytes(
        (rendered / 'mav0' / 'cam0' / 'sensor.yaml').read_bytes())
    capsys.readouterr()
    assert main(['-q', 'reconstruct', str(rendered), '--variants', '--frames', '2']) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith('| variant | registered |') and len(table) == 5, table
    rows = {line.split(' | ')[0].strip('| '): line for line in table[2:]}
    assert 'not rendered' in rows['unrendered'] and '| 16/16 |' in rows['same']
    assert rows['base'].split(' | ')[1:] == rows['same'].split(' | ')[1:]
    assert (twin / 'reconstruction' / 'cam0_B' / 'sparse' / 'points3D.txt').read_bytes() == \
        base_sparse.read_bytes()
    summary = json.loads((rendered / 'reconstruction' / 'variants_cam0_B.json').read_text())
    assert summary['unrendered'] is None and summary['same']['registered'] == 16


def test_match_consistency_tells_matches_that_follow_the_scene(rendered):
    """tools/match_consistency.py: B's SIFT matches land where the ground truth moves the
    scene; with one pose 0.3 m off, almost none do."""
    import sys

    import cv2
    sys.path.insert(0, str(ROOT / 'tools'))
    import match_consistency as mc
    from uw_dataset.io.euroc import read_camera_ground_truth
    root = rendered / 'mav0'
    stamps, rotations, positions = read_camera_ground_truth(root / 'cam0')
    frames = {'stamps': [int(s) for s in stamps], 'r': rotations, 'p': positions,
              'k': mc._intrinsics(root / 'cam0')}
    sift = cv2.SIFT_create()
    shares = [mc.pair_share(root, 'cam0', 'B', i, i + 2, sift, 2.0, frames)['share']
              for i in range(0, 24, 4)]
    assert np.median(shares) > 0.6, shares
    frames['p'] = positions.copy()
    frames['p'][14] += [0.0, 0.3, 0.0]
    wrong = mc.pair_share(root, 'cam0', 'B', 12, 14, sift, 2.0, frames)
    assert wrong['matches'] > 10 and wrong['share'] < 0.2, wrong


def test_a_preview_render_is_named_and_recorded(rendered, caplog):
    """The fixture's 4-sample A images are a preview: `reconstruct --images A` warns, and
    every record says how the images were rendered."""
    import logging

    from uw_dataset.pipeline.reconstruct import MIN_A_SAMPLES, _warn_if_preview, render_settings
    settings = render_settings(DatasetLayout(rendered))
    assert settings == {'preset': 'fast', 'samples': 4, 'lamps': []}
    with caplog.at_level(logging.WARNING):
        _warn_if_preview('cam0_A', settings)
        _warn_if_preview('cam0_A', {**settings, 'samples': MIN_A_SAMPLES})
    warnings = [r.getMessage() for r in caplog.records]
    assert len(warnings) == 1 and 'rendered with 4 samples (preset fast), a preview' in warnings[0]


def test_sequential_matching_pairs_frames_by_time_only(rendered):
    """``--overlap N`` (A's default 10): COLMAP matches each frame with the next N only, and
    the record says so; B's default stays every pair."""
    import json

    import pycolmap
    from uw_dataset.pipeline.reconstruct import OVERLAP, ReconstructOptions
    assert ReconstructOptions(images='A').pairing_overlap() == OVERLAP['A'] == 10
    assert ReconstructOptions(images='B').pairing_overlap() == 0
    assert main(['-q', 'reconstruct', str(rendered), '--frames', '2', '--overlap', '3']) == 0
    record = json.loads((rendered / 'reconstruction' / 'cam0_B.json').read_text())
    assert record['colmap_settings']['pairing'] == {'matcher': 'sequential', 'overlap': 3,
                                                    'quadratic_overlap': False}
    assert record['registered'] == 16 and record['camera_ate']['rmse_of_extent'] <= 0.01
    handle = pycolmap.Database.open(str(rendered / 'reconstruction' / 'cam0_B' / 'database.db'))
    try:
        pair_ids, _ = handle.read_two_view_geometries()
    finally:
        handle.close()
    gaps = {abs(b - a) for a, b in (pycolmap.pair_id_to_image_pair(p) for p in pair_ids)}
    assert gaps == {1, 2, 3}                     # every pair matched, and none farther apart


def test_the_water_ladder_varies_the_water_only_and_tabulates_every_seed(tmp_path, monkeypatch):
    """tools/water_ladder.py: each rung is the survey with another water (and its snow),
    in the order of the water's density; its table and plot take every seed's record."""
    import sys

    from uw_dataset.config.scenario import parse_scenario
    sys.path.insert(0, str(ROOT / 'tools'))
    import water_ladder as wl
    scenarios = {w: parse_scenario(wl.ladder_scenario(w, [640, 360]), w) for w in wl.WATERS}
    densities = [s.scene.water.density for s in scenarios.values()]
    assert densities == sorted(densities) and len(set(densities)) == 4
    assert [w for w, s in scenarios.items() if s.scene.marine_snow] == ['snowfall', 'murky']
    first = scenarios['clear']
    for water, s in scenarios.items():
        assert s.vehicles[0].sensors.cameras[0].resolution == (640, 360)
        assert s.vehicles[0].sensors.lights == first.vehicles[0].sensors.lights
        assert s.scene.terrain == first.scene.terrain and s.seed == first.seed
    good = {'registered': 31, 'images': 31, 'camera_ate': {'rmse_of_extent': 0.0005},
            'rotation_error_deg': {'median': 0.04}, 'points': 2113,
            'surface': {'point_to_mesh_median_m': 0.034}}
    rows = {'clear': {'render_s': (34.9, 60.2), 'records': [good, good]},
            'turbid': {'render_s': None, 'records': [{'registered': 2, 'images': 31}]}}
    lines = wl.table(rows).splitlines()
    assert lines[2] == ('| clear | 31/31, 31/31 | 0.05 %, 0.05 % | 0.04°, 0.04° | 2113, 2113 '
                        '| 3.4 cm, 3.4 cm | 34.9 (60.2) |')
    assert lines[3] == '| turbid | 2/31 | – | – | – | – | – |'
    wl.plot(rows, tmp_path / 'ladder.png')
    assert (tmp_path / 'ladder.png').stat().st_size > 1000
    # a row kept from an earlier run with the same settings is taken as it is; other
    # settings (or --rescore) render and reconstruct again
    settings = {'resolution': [640, 360], 'preset': 'fast', 'seeds': 2}
    (tmp_path / 'clear.ladder.json').write_text(json.dumps({'settings': settings,
                                                            **rows['clear']}))
    assert wl.rung(tmp_path, 'clear', settings)['records'] == [good, good]
    rendered = []

    def render(out, water, *args):
        rendered.append(water)
        raise RuntimeError('rendered')
    monkeypatch.setattr(wl, '_render', render)
    for other, rescore in (({**settings, 'seeds': 3}, False), (settings, True)):
        with pytest.raises(RuntimeError, match='rendered'):
            wl.rung(tmp_path, 'clear', other, rescore)
    assert rendered == ['clear', 'clear']

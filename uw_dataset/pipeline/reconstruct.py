# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``reconstruct``: COLMAP (pycolmap) on a camera's images, scored against the truth.

Runs COLMAP's SIFT extraction, matching (every pair for B; for A each frame with the
next 10, :func:`_match`) and incremental mapper on one camera's images (A: with water
and lamps, B: uniformly lit without water) with a
single PINHOLE camera fixed to the exported intrinsics. COLMAP puts the centre of
the top-left pixel at (0.5, 0.5), OpenCV (our sensor.yaml, Kalibr) at (0, 0), so
its principal point is ours + 0.5 px. The images are imported in name order before
feature extraction runs on every core (so their ids do not depend on which thread
finished first); matching (its RANSAC draws) and the mapper run on one thread with a
fixed seed, so a rerun gives the same model.

COLMAP's defaults are made for photographs; rendered frames are exact pinhole
images of low-contrast surfaces, so (:data:`COLMAP_SETTINGS`, docs/benchmarking.md
for the measurements) SIFT keeps weaker peaks, matching is guided by the two-view
geometry, and the mapper keeps only points within 1 px of every observation and
triangulated over at least 4 degrees. Before scoring, points seen in fewer than
``min_track`` images are removed (two-view points carry no redundancy: on our
sequences their median distance to the mesh is 2-3 times the others'). The mapper
runs twice, from COLMAP's initial pair and from ours (:func:`_initial_pair`), and
the model with the most support is kept (:func:`_support`); the images are named by
their zero-padded stamps so that COLMAP's ids follow time.

The best-supported model is written in COLMAP's text format to
``OUT/reconstruction/<camera>_<A|B>/sparse/`` and aligned to the ground-truth cameras
by a similarity (:func:`similarity`); the record
``OUT/reconstruction/<camera>_<A|B>.json`` holds the registered fraction (and which
frames are missing, and the sizes of every model COLMAP found), the camera position
error (ATE) and rotation error after that alignment, and, with trimesh installed,
the distance of the reconstructed points to the scene mesh and the ETH3D-style
accuracy, completeness and F-score at 1, 2, 5, 10 cm.
"""
from __future__ import annotations

import importlib.util
import logging
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.base.rotations import rotation_angle_rad
from uw_dataset.errors import ConfigError, DatasetError, UwDatasetError
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['ReconstructOptions', 'reconstruct', 'similarity', 'THRESHOLDS_M',
           'COLMAP_SETTINGS', 'OVERLAP', 'reconstruct_variants', 'variants_table']

LOG = logging.getLogger(__name__)
THRESHOLDS_M = (0.01, 0.02, 0.05, 0.10)
COLMAP_SETTINGS: dict[str, dict[str, Any]] = {   # option group -> attribute -> value
    'sift': {'peak_threshold': 0.001},                     # COLMAP: 0.0067
    'matching': {'guided_matching': True},
    'mapper': {'filter_max_reproj_error': 1.0,             # px; COLMAP: 4
               'filter_min_tri_angle': 4.0},               # deg; COLMAP: 1.5
}
IMAGES = {'A': '', 'B': '_uniform'}         # image kind -> folder suffix after camK
# matching by image kind: A pairs each frame with the next 10 only (COLMAP's sequential
# matcher), B every pair; measured in docs/benchmarking.md, "The A images"
OVERLAP = {'A': 10, 'B': 0}
SEQUENTIAL = {'quadratic_overlap': False}   # COLMAP's True also pairs frames 2, 4, 8, ... apart
# below this many samples the A images are a preview (docs/benchmarking.md, "The A images")
MIN_A_SAMPLES = 20


class NoImagesError(ConfigError):
    """The camera has fewer than 3 images (not rendered): a variant is listed as such."""


@dataclass
class ReconstructOptions:
    """What to reconstruct from."""

    camera: str = 'cam0'
    images: str = 'B'
    frames: int = 1                         # every N-th image
    vehicle: str = '0'
    seed: int = 0
    min_track: int = 3                      # drop points seen in fewer images
    overlap: int | None = None              # match each image with the next N (0: all pairs)

    def pairing_overlap(self) -> int:
        """Return the overlap of this run: given, or by image kind (:data:`OVERLAP`)."""
        return OVERLAP[self.images] if self.overlap is None else self.overlap


def _inputs(layout: DatasetLayout, options: ReconstructOptions) -> tuple[Path, list[int]]:
    if importlib.util.find_spec('pycolmap') is None:
        raise ConfigError('reconstruct needs COLMAP: pip install "uw_dataset[benchmark]" '
                          '(pycolmap, trimesh)')
    if options.images not in IMAGES:
        raise ConfigError(f'--images {options.images}: expected A or B')
    if options.frames < 1:
        raise ConfigError(f'--frames {options.frames}: must be >= 1')
    if options.overlap is not None and options.overlap < 0:
        raise ConfigError(f'--overlap {options.overlap}: must be >= 0 (0: every pair)')
    if options.min_track < 2:
        raise ConfigError(f'--min-track {options.min_track}: must be >= 2')
    folder = layout.mav(options.vehicle) / f'{options.camera}{IMAGES[options.images]}'
    data = folder / 'data'
    if not (layout.mav(options.vehicle) / options.camera / 'sensor.yaml').is_file():
        raise ConfigError(f'--camera {options.camera}: no such camera in '
                          f'{layout.mav(options.vehicle)}')
    stamps = [int(p.stem) for p in sorted(data.glob('*.png'), key=lambda p: int(p.stem))] \
        if data.is_dir() else []
    if len(stamps) < 3:
        raise NoImagesError(f'{data}: {len(stamps)} images; render the dataset first '
                            '(uw-dataset render)')
    return data, stamps[::options.frames]


def _apply(target: Any, values: dict[str, Any]) -> None:
    for name, value in values.items():
        setattr(target, name, value)


def _run_colmap(work: Path, data: Path, stamps: list[int], intrinsics: list[float],
                lens: tuple[str, tuple[float, ...]], options: ReconstructOptions
                ) -> tuple[Any, list[int]]:
    """Extract, match, map; return the best-supported model (or None), every model's size."""
    import pycolmap
    pycolmap.logging.minloglevel = 0 if LOG.isEnabledFor(logging.DEBUG) else 3
    if work.exists():
        shutil.rmtree(work)
    images = work / 'images'
    images.mkdir(parents=True)
    for stamp in stamps:                # zero-padded: name order (the ids) is time order
        os.link(data / f'{stamp}.png', images / f'{stamp:020d}.png')
    fu, fv, cu, cv = intrinsics
    reader = pycolmap.ImageReaderOptions()
    reader.camera_model = 'PINHOLE'
    reader.camera_params = f'{fu},{fv},{cu + 0.5},{cv + 0.5}'      # COLMAP's pixel centres
    if any(lens[1]):                    # OpenCV's models, the same coefficients
        reader.camera_model = 'OPENCV' if lens[0] == 'radtan' else 'OPENCV_FISHEYE'
        reader.camera_params += ''.join(f',{c!r}' for c in lens[1])
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.num_threads = -1     # all cores; the images' ids fixed by importing first
    _apply(extraction.sift, COLMAP_SETTINGS['sift'])
    database = work / 'database.db'
    pycolmap.Database.open(str(database)).close()                   # creates it
    pycolmap.import_images(database, images, pycolmap.CameraMode.SINGLE, options=reader)
    pycolmap.extract_features(database, images, camera_mode=pycolmap.CameraMode.SINGLE,
                              reader_options=reader, extraction_options=extraction,
                              device=pycolmap.Device.cpu)
    matching = pycolmap.FeatureMatchingOptions()
    matching.num_threads = 1                    # RANSAC draws: one thread, one sequence
    _apply(matching, COLMAP_SETTINGS['matching'])
    _match(database, matching, options.pairing_overlap())
    best, sizes = _map(database, images, work / 'models', options)
    if best is not None:
        for point_id in [i for i, p in best.points3D.items()
                         if p.track.length() < options.min_track]:
            best.delete_point3D(point_id)
        sparse = work / 'sparse'
        sparse.mkdir()
        best.write_text(str(sparse))
    return best, sizes


def _match(database: Path, matching: Any, overlap: int) -> None:
    """Match every pair (``overlap`` 0) or each image with the next ``overlap`` (a video).

    Along a pipeline the joints, flanges and supports repeat every few metres; where the
    background that tells them apart is dark (A: outside the lamps' beams), two frames a
    joint apart pass the two-view check and the mapper joins the sequence at the wrong
    joint (docs/benchmarking.md, "The A images"). COLMAP's sequential matcher pairs
    frames by time only, as for video, with no loop detection.
    """
    import pycolmap
    if overlap == 0:
        pycolmap.match_exhaustive(database, matching_options=matching,
                                  device=pycolmap.Device.cpu)
        return
    pairing = pycolmap.SequentialPairingOptions()
    _apply(pairing, {'overlap': overlap, **SEQUENTIAL})
    pycolmap.match_sequential(database, matching_options=matching, pairing_options=pairing,
                              device=pycolmap.Device.cpu)


def _map(database: Path, images: Path, models: Path, options: ReconstructOptions
         ) -> tuple[Any, list[int]]:
    """Run the mapper from COLMAP's initial pair and from ours; keep the best-supported."""
    import pycolmap
    mapping = pycolmap.IncrementalPipelineOptions()
    mapping.ba_refine_focal_length = False
    mapping.ba_refine_principal_point = False
    mapping.ba_refine_extra_params = False
    mapping.num_threads = 1
    mapping.random_seed = options.seed
    _apply(mapping.mapper, COLMAP_SETTINGS['mapper'])
    best, sizes = None, []
    pair = _initial_pair(database)
    for start in [None] + ([pair] if pair else []):     # COLMAP's choice, then ours
        mapping.init_image_id1, mapping.init_image_id2 = start or (-1, -1)
        models.mkdir()
        found = pycolmap.incremental_mapping(database, images, models, options=mapping)
        shutil.rmtree(models)
        model = max(found.values(), key=_support) if found else None
        if model is not None and (best is None or _support(model) > _support(best)):
            best, sizes = model, sorted((r.num_reg_images() for r in found.values()),
                                        reverse=True)
    return best, sizes


def _support(model: Any) -> tuple[int, int]:
    """Rank models: registered images, then observations (the sum of the track lengths)."""
    return model.num_reg_images(), model.compute_num_observations()


def _initial_pair(database: Path) -> tuple[int, int] | None:
    """Return the image pair the mapper also starts from (None: no candidate).

    COLMAP's own choice prefers the pairs with the most matches; over a flat seafloor
    these are the ones a homography explains as well (PLANAR_OR_PANORAMIC), whose
    decomposition is ambiguous: on a forward pass along the pipeline the model then
    collapsed (cameras moving a tenth of the path). Here: among the pairs whose
    geometry COLMAP classified as CALIBRATED (an essential matrix with parallax) and
    that have at least half the inliers of the best of them, the two frames farthest
    apart in time (the widest baseline a sequence offers with enough support).
    """
    import pycolmap
    handle = pycolmap.Database.open(str(database))
    try:
        pair_ids, geometries = handle.read_two_view_geometries()
        stamps = {image.image_id: int(Path(image.name).stem) for image in handle.read_all_images()}
    finally:
        handle.close()
    calibrated = [(len(g.inlier_matches), pycolmap.pair_id_to_image_pair(p))
                  for p, g in zip(pair_ids, geometries)
                  if g.config == pycolmap.TwoViewGeometryConfiguration.CALIBRATED]
    if not calibrated:
        return None
    enough = max(n for n, _ in calibrated) / 2
    _, first, second = max((abs(stamps[b] - stamps[a]), -a, -b) for n, (a, b) in calibrated
                           if n >= enough)
    return int(-first), int(-second)


def _camera_poses(model: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Stamp -> (rotation world <- camera, camera centre) of every registered image."""
    out = {}
    for image in model.images.values():
        if not image.has_pose:
            continue
        cam_from_world = image.cam_from_world()
        rotation = np.asarray(cam_from_world.rotation.matrix())
        translation = np.asarray(cam_from_world.translation)
        out[int(Path(image.name).stem)] = (rotation.T, -rotation.T @ translation)
    return out


def similarity(est: np.ndarray, ref: np.ndarray, est_rot: list[np.ndarray],
               ref_rot: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, float]:
    """Similarity (R, t, s) taking the model's cameras onto the ground truth's.

    The rotation from the cameras' orientations (the chordal mean of R_ref R_est^T,
    projected onto SO(3)): the centres of a straight pass are collinear and leave the
    rotation about that line free, the orientations do not. Then scale and
    translation from the centres by least squares.
    """
    u, _, vt = np.linalg.svd(sum(r @ e.T for r, e in zip(ref_rot, est_rot)))
    rotation = u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
    mu_e, mu_r = est.mean(axis=0), ref.mean(axis=0)
    turned = (est - mu_e) @ rotation.T
    denominator = float(np.sum(turned ** 2))
    scale = float(np.sum(turned * (ref - mu_r)) / denominator) if denominator else 1.0
    return rotation, mu_r - scale * rotation @ mu_e, scale


def _scores(layout: DatasetLayout, model: Any, options: ReconstructOptions,
            stamps: list[int], observed: np.ndarray | None = None) -> dict[str, Any]:
    from uw_dataset.io.euroc import read_camera_ground_truth
    gt_stamps, gt_rot, gt_pos = read_camera_ground_truth(layout.mav(options.vehicle)
                                                         / options.camera)
    truth = {int(s): (r, p) for s, r, p in zip(gt_stamps, gt_rot, gt_pos)}
    poses = _camera_poses(model) if model is not None else {}
    registered = sorted(s for s in poses if s in truth)
    record: dict[str, Any] = {
        'images': len(stamps), 'registered': len(registered),
        'registered_fraction': len(registered) / len(stamps),
        'unregistered_stamps': [s for s in stamps if s not in poses]}
    if len(registered) < 3:
        return record
    est = np.array([poses[s][1] for s in registered])
    ref = np.array([truth[s][1] for s in registered])
    rotation, translation, scale = similarity(est, ref, [poses[s][0] for s in registered],
                                              [truth[s][0] for s in registered])
    aligned = (scale * (rotation @ est.T)).T + translation
    errors = np.linalg.norm(aligned - ref, axis=1)
    angles = np.degrees(rotation_angle_rad(np.array([truth[s][0] for s in registered]),
                                           rotation @ np.array([poses[s][0] for s in registered])))
    extent = float(np.linalg.norm(np.ptp(ref, axis=0)))
    record.update({
        'similarity': {'rotation': rotation.tolist(), 'translation_m': translation.tolist(),
                       'scale': float(scale)},
        'camera_ate': {'rmse_m': float(np.sqrt(np.mean(errors ** 2))),
                       'max_m': float(errors.max()),
                       'rmse_of_extent': float(np.sqrt(np.mean(errors ** 2)) / extent)
                       if extent else None},
        'rotation_error_deg': {'median': float(np.median(angles)), 'max': float(angles.max())},
        'points': model.num_points3D(), 'path_extent_m': extent})
    record['surface'] = _surface(layout, model, rotation, translation, scale, observed)
    return record


def _surface(layout: DatasetLayout, model: Any, rotation: np.ndarray, translation: np.ndarray,
             scale: float, observed: np.ndarray | None) -> dict[str, Any] | None:
    """ETH3D-style scores of the aligned points (trimesh for the mesh distances).

    Accuracy: the share of reconstructed points within t of the scene mesh;
    completeness: the share of the observed surface within t of a reconstructed
    point; F-score: their harmonic mean. None without trimesh or a scene mesh.
    """
    if importlib.util.find_spec('trimesh') is None or not layout.scene_mesh.is_file():
        return None
    import trimesh
    from scipy.spatial import cKDTree
    points = np.array([p.xyz for p in model.points3D.values()])
    if not len(points):
        return None
    world = (scale * (rotation @ points.T)).T + translation
    mesh = trimesh.load(layout.scene_mesh, force='mesh')
    _, distance, _ = trimesh.proximity.closest_point(mesh, world)
    out: dict[str, Any] = {
        'point_to_mesh_median_m': float(np.median(distance)),
        'accuracy': {f'{t * 100:g}cm': float(np.mean(distance <= t)) for t in THRESHOLDS_M}}
    if observed is not None and len(observed):
        gaps, _ = cKDTree(world).query(observed)
        out['observed_points'] = int(len(observed))
        out['completeness'] = {f'{t * 100:g}cm': float(np.mean(gaps <= t))
                               for t in THRESHOLDS_M}
        out['f_score'] = {k: (2 * a * c / (a + c) if a + c else 0.0) for k, a, c in
                          ((k, out['accuracy'][k], out['completeness'][k])
                           for k in out['accuracy'])}
    return out


def _observed(layout: DatasetLayout, options: ReconstructOptions, stamps: list[int],
              work: Path) -> tuple[np.ndarray | None, list[tuple[str, int]]]:
    """Return the surface the frames saw (written to work/observed.ply) and the frames."""
    from uw_dataset.config.scenario import resolved_start_ns
    from uw_dataset.pipeline.layout import render_key
    from uw_dataset.pipeline.observed import write_observed
    from uw_dataset.render.job import frame_files
    key = render_key(options.vehicle, options.camera)
    start = resolved_start_ns(layout.resolved)         # the render's frames are in sim time
    frames = [(key, s - start) for s in stamps
              if frame_files(layout.frames_raw, key, s - start)['positions.npy'].is_file()]
    if len(frames) < len(stamps):
        return None, []                 # rendered elsewhere: no exact positions here
    points, _ = write_observed(layout, frames, work / 'observed.ply')
    return points, frames


def _sequence_observed(layout: DatasetLayout, frames: list[tuple[str, int]], work: Path) -> None:
    """Write OUT/scene/observed.ply (all cameras' frames) if missing or older than the job."""
    from uw_dataset.pipeline.observed import write_sequence_observed
    target = layout.observed_surface
    if not target.is_file() or (layout.render_job.is_file() and
                                target.stat().st_mtime < layout.render_job.stat().st_mtime):
        write_sequence_observed(layout, computed=(frames, work / 'observed.ply')
                                if frames else None)


def reconstruct(out: Path, options: ReconstructOptions | None = None) -> dict[str, Any]:
    """Reconstruct, score, write the record; returns it."""
    from uw_dataset.io.euroc import camera_lens
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    from uw_dataset.io.output import atomic_write_json
    options = options or ReconstructOptions()
    layout = DatasetLayout(out)
    if not layout.mav(options.vehicle).is_dir():
        raise DatasetError(f'{out}: no {layout.mav(options.vehicle).name}/ (not a dataset)')
    data, stamps = _inputs(layout, options)
    camera_yaml = layout.mav(options.vehicle) / options.camera / 'sensor.yaml'
    doc = read_opencv_yaml(camera_yaml)
    intrinsics = [float(v) for v in doc['intrinsics']]
    lens = camera_lens(doc, camera_yaml)
    name = f'{options.camera}_{options.images}'
    work = layout.reconstruction(name)
    model, sizes = _run_colmap(work, data, stamps, intrinsics, lens, options)
    observed, frames = _observed(layout, options, stamps, work)
    _sequence_observed(layout, frames, work)
    render = render_settings(layout, options.vehicle)
    if options.images == 'A':
        _warn_if_preview(name, render)
    record = {'camera': options.camera, 'images_kind': options.images,
              'frames_step': options.frames, 'seed': options.seed,
              'min_track': options.min_track, 'colmap_settings': _settings(options),
              'render_settings': render,
              'models': sizes, **_scores(layout, model, options, stamps, observed)}
    atomic_write_json(work.with_suffix('.json'), record)
    LOG.info('reconstruct %s: %s -> %s', name, _summary(record), work)
    if record['unregistered_stamps']:
        missing = record['unregistered_stamps']
        LOG.warning('reconstruct %s: %d frames not registered (stamps %s%s); COLMAP found '
                    '%d model(s) of %s images', name, len(missing),
                    ', '.join(str(s) for s in missing[:5]), ', ...' if len(missing) > 5 else '',
                    len(sizes), ', '.join(str(n) for n in sizes) or 'no')
    return record


def _settings(options: ReconstructOptions) -> dict[str, dict[str, Any]]:
    """Return COLMAP's settings of this run (the pairing only where not every pair)."""
    overlap = options.pairing_overlap()
    if overlap == 0:
        return COLMAP_SETTINGS
    return {**COLMAP_SETTINGS, 'pairing': {'matcher': 'sequential', 'overlap': overlap,
                                           **SEQUENTIAL}}


def render_settings(layout: DatasetLayout, vehicle: str = '0') -> dict[str, Any] | None:
    """Return how the images were rendered (preset, the A samples, the lamps' beams), if known.

    Read from ``OUT/render/job.json`` and the resolved scenario; None for a dataset
    rendered elsewhere.
    """
    from uw_dataset.config.scenario import load_resolved_scenario
    from uw_dataset.config.sensors import light_beam
    from uw_dataset.render.job import JobError, RenderJob
    from uw_dataset.render.presets import PRESETS
    try:
        job = RenderJob.load(layout.render_job)
        scenario = load_resolved_scenario(layout.resolved)
    except (OSError, ValueError, JobError, UwDatasetError):
        return None
    preset = job.settings.preset
    lamps = [{'power_w': light.power_w, **light_beam(light),
              'translation_m': [float(v) for v in light.mount.matrix[:3, 3]]}
             for spec in scenario.vehicles if spec.id == vehicle
             for light in spec.sensors.lights]
    return {'preset': preset, 'samples': job.settings.samples or
            PRESETS.get(preset, {}).get('samples'), 'lamps': lamps}


def _warn_if_preview(name: str, render: dict[str, Any] | None) -> None:
    """Warn when the A images were rendered as a preview (too few samples to benchmark)."""
    if render is None or render['samples'] is None or render['samples'] >= MIN_A_SAMPLES:
        return
    LOG.warning('reconstruct %s: the A images were rendered with %d samples (preset %s), a '
                'preview: below %d samples their denoised surfaces are painted smooth and '
                'COLMAP fails on them even in clear water (docs/benchmarking.md, "The A '
                'images"); render with the defaults (balanced) for a benchmark', name,
                render['samples'], render['preset'], MIN_A_SAMPLES)


def _summary(record: dict[str, Any]) -> str:
    text = f'{record["registered"]} of {record["images"]} images registered'
    if 'camera_ate' in record:
        text += (f', camera ATE {record["camera_ate"]["rmse_m"]:.4f} m '
                 f'({100 * (record["camera_ate"]["rmse_of_extent"] or 0):.2f} % of the path), '
                 f'rotation {record["rotation_error_deg"]["median"]:.2f} deg (median)')
        median = (record.get('surface') or {}).get('point_to_mesh_median_m')
        if median is not None:
            text += f', {record["points"]} points, {100 * median:.1f} cm from the mesh (median)'
    return text


def reconstruct_variants(out: Path, options: ReconstructOptions | None = None
                         ) -> list[tuple[str, dict[str, Any] | None]]:
    """Reconstruct OUT (``base``) and every condition variant; None where not rendered.

    Writes OUT/reconstruction/variants_<camera>_<A|B>.json with every record.
    """
    from uw_dataset.io.output import atomic_write_json
    from uw_dataset.pipeline.variants import variant_folders
    options = options or ReconstructOptions()
    rows: list[tuple[str, dict[str, Any] | None]] = []
    for name, folder in variant_folders(out):
        try:
            rows.append((name, reconstruct(folder, options)))
        except NoImagesError:
            rows.append((name, None))
    if all(record is None for _, record in rows):
        raise ConfigError(f'{out}: no rendered images in OUT or any variant')
    atomic_write_json(DatasetLayout(out).reconstruction(
        f'variants_{options.camera}_{options.images}').with_suffix('.json'), dict(rows))
    return rows


def variants_table(rows: list[tuple[str, dict[str, Any] | None]]) -> str:
    """Return the robustness table (Markdown) of :func:`reconstruct_variants`."""
    lines = ['| variant | registered | camera ATE % of path | rotation median deg | points '
             '| point-to-mesh median cm | F-score 5 cm |', '|---|---|---|---|---|---|---|']
    for name, r in rows:
        if r is None:
            lines.append(f'| {name} | not rendered | | | | | |')
            continue
        cells = [f'{r["registered"]}/{r["images"]}']
        if 'camera_ate' in r:
            surface = r.get('surface') or {}
            median = surface.get('point_to_mesh_median_m')
            f_score = (surface.get('f_score') or {}).get('5cm')
            cells += [f'{100 * (r["camera_ate"]["rmse_of_extent"] or 0):.2f}',
                      f'{r["rotation_error_deg"]["median"]:.2f}', str(r['points']),
                      f'{100 * median:.1f}' if median is not None else '',
                      f'{f_score:.3f}' if f_score is not None else '']
        else:
            cells += ['', '', '', '', '']
        lines.append(f'| {name} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines) + '\n'

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``reconstruct``: COLMAP (pycolmap) on a camera's images, scored against the truth.

Runs COLMAP's SIFT extraction, exhaustive matching and incremental mapper on one
camera's images (A: with water and lamps, B: uniformly lit without water) with a
single PINHOLE camera fixed to the exported intrinsics. COLMAP puts the centre of
the top-left pixel at (0.5, 0.5), OpenCV (our sensor.yaml, Kalibr) at (0, 0), so
its principal point is ours + 0.5 px. Extraction, matching and mapping run on one
thread with a fixed seed, so a rerun gives the same model.

The largest model is written in COLMAP's text format to
``OUT/reconstruction/<camera>_<A|B>/sparse/`` and aligned to the ground-truth cameras
by a similarity (:func:`similarity`); the record
``OUT/reconstruction/<camera>_<A|B>.json`` holds the registered fraction (and which
frames are missing), the camera position error (ATE) and rotation error after that
alignment, and, with trimesh installed, the distance of the reconstructed points to
the scene mesh and the ETH3D-style accuracy (the share within 1, 2, 5, 10 cm).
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
from uw_dataset.errors import ConfigError, DatasetError
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['ReconstructOptions', 'reconstruct', 'similarity', 'THRESHOLDS_M']

LOG = logging.getLogger(__name__)
THRESHOLDS_M = (0.01, 0.02, 0.05, 0.10)
IMAGES = {'A': '', 'B': '_uniform'}         # image kind -> folder suffix after camK


@dataclass
class ReconstructOptions:
    """What to reconstruct from."""

    camera: str = 'cam0'
    images: str = 'B'
    frames: int = 1                         # every N-th image
    vehicle: str = '0'
    seed: int = 0


def _inputs(layout: DatasetLayout, options: ReconstructOptions) -> tuple[Path, list[int]]:
    if importlib.util.find_spec('pycolmap') is None:
        raise ConfigError('reconstruct needs COLMAP: pip install "uw_dataset[benchmark]" '
                          '(pycolmap, trimesh)')
    if options.images not in IMAGES:
        raise ConfigError(f'--images {options.images}: expected A or B')
    if options.frames < 1:
        raise ConfigError(f'--frames {options.frames}: must be >= 1')
    folder = layout.mav(options.vehicle) / f'{options.camera}{IMAGES[options.images]}'
    data = folder / 'data'
    if not (layout.mav(options.vehicle) / options.camera / 'sensor.yaml').is_file():
        raise ConfigError(f'--camera {options.camera}: no such camera in '
                          f'{layout.mav(options.vehicle)}')
    stamps = [int(p.stem) for p in sorted(data.glob('*.png'), key=lambda p: int(p.stem))] \
        if data.is_dir() else []
    if len(stamps) < 3:
        raise ConfigError(f'{data}: {len(stamps)} images; render the dataset first '
                          '(uw-dataset render)')
    return data, stamps[::options.frames]


def _run_colmap(work: Path, data: Path, stamps: list[int], intrinsics: list[float],
                seed: int) -> Any:
    """Extract, match, map; returns the largest reconstruction or None."""
    import pycolmap
    if work.exists():
        shutil.rmtree(work)
    images = work / 'images'
    images.mkdir(parents=True)
    for stamp in stamps:
        os.link(data / f'{stamp}.png', images / f'{stamp}.png')
    fu, fv, cu, cv = intrinsics
    reader = pycolmap.ImageReaderOptions()
    reader.camera_model = 'PINHOLE'
    reader.camera_params = f'{fu},{fv},{cu + 0.5},{cv + 0.5}'      # COLMAP's pixel centres
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.num_threads = 1
    database = work / 'database.db'
    pycolmap.extract_features(database, images, camera_mode=pycolmap.CameraMode.SINGLE,
                              reader_options=reader, extraction_options=extraction,
                              device=pycolmap.Device.cpu)
    matching = pycolmap.FeatureMatchingOptions()
    matching.num_threads = 1
    pycolmap.match_exhaustive(database, matching_options=matching, device=pycolmap.Device.cpu)
    mapping = pycolmap.IncrementalPipelineOptions()
    mapping.ba_refine_focal_length = False
    mapping.ba_refine_principal_point = False
    mapping.ba_refine_extra_params = False
    mapping.num_threads = 1
    mapping.random_seed = seed
    models = work / 'models'
    models.mkdir()
    found = pycolmap.incremental_mapping(database, images, models, options=mapping)
    best = max(found.values(), key=lambda r: r.num_reg_images()) if found else None
    if best is not None:
        sparse = work / 'sparse'
        sparse.mkdir()
        best.write_text(str(sparse))
    shutil.rmtree(models)
    return best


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
              work: Path) -> np.ndarray | None:
    """Return the surface the frames saw (written to work/observed.ply), or None."""
    from uw_dataset.pipeline.layout import render_key
    from uw_dataset.pipeline.observed import write_observed
    from uw_dataset.render.job import frame_files
    key = render_key(options.vehicle, options.camera)
    frames = [(key, s) for s in stamps
              if frame_files(layout.frames_raw, key, s)['positions.npy'].is_file()]
    if len(frames) < len(stamps):
        return None                     # rendered elsewhere: no exact positions here
    points, _ = write_observed(layout, frames, work / 'observed.ply')
    return points


def reconstruct(out: Path, options: ReconstructOptions | None = None) -> dict[str, Any]:
    """Reconstruct, score, write the record; returns it."""
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    from uw_dataset.io.output import atomic_write_json
    options = options or ReconstructOptions()
    layout = DatasetLayout(out)
    if not layout.mav(options.vehicle).is_dir():
        raise DatasetError(f'{out}: no {layout.mav(options.vehicle).name}/ (not a dataset)')
    data, stamps = _inputs(layout, options)
    intrinsics = [float(v) for v in read_opencv_yaml(
        layout.mav(options.vehicle) / options.camera / 'sensor.yaml')['intrinsics']]
    name = f'{options.camera}_{options.images}'
    work = layout.reconstruction(name)
    model = _run_colmap(work, data, stamps, intrinsics, options.seed)
    observed = _observed(layout, options, stamps, work)
    record = {'camera': options.camera, 'images_kind': options.images,
              'frames_step': options.frames, 'seed': options.seed,
              **_scores(layout, model, options, stamps, observed)}
    atomic_write_json(work.with_suffix('.json'), record)
    LOG.info('reconstruct %s: %d of %d images registered%s -> %s', name,
             record['registered'], record['images'],
             f', camera ATE {record["camera_ate"]["rmse_m"]:.4f} m' if 'camera_ate' in record
             else '', work)
    return record

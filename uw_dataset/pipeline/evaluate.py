# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``evaluate``: score a trajectory estimate against the dataset's ground truth.

The estimate (TUM, EuRoC or KITTI; io/estimates.py) may be of the body frame B
(= imu0, the frame of the EuRoC ground truth), of base_link or of any sensor of the
vehicle: it is moved to B through that sensor's mount (``T_BS`` of its sensor.yaml),
so a camera-frame estimate scores exactly as the same motion given in B. Time
association, SE(3)/Sim(3) alignment, the APE and the RPE pair selection are evo's
(``evo.core.sync``, ``PosePath3D.align``, ``evo.core.metrics``; the rotation APE and
the RPE errors are evo's definitions evaluated for all poses at once, checked against
evo's own classes in test_evaluate.py); ``posyaw`` is the
4-DOF alignment of visual-inertial odometry (gravity makes roll and pitch
observable, so only yaw and translation are free), which evo does not have: the
closed-form yaw of the 2-D Procrustes problem on the centred positions, as in
Zhang and Scaramuzza's rpg_trajectory_evaluation, applied through evo's transform.

Writes ``OUT/evaluation/<name>.json`` and ``<name>.png`` (trajectories overlaid, error
over time).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.base.rotations import rotation_angle_rad
from uw_dataset.errors import ConfigError, DatasetError
from uw_dataset.io.estimates import Poses, quaternion_matrices, read_estimate
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['ALIGNMENTS', 'EvaluationOptions', 'evaluate', 'evaluate_variants',
           'variants_table', 'posyaw_alignment', 'rotation_errors_deg', 'relative_errors']

LOG = logging.getLogger(__name__)
ALIGNMENTS = ('se3', 'sim3', 'posyaw', 'none')


@dataclass
class EvaluationOptions:
    """How to read and score an estimate."""

    fmt: str = 'tum'
    frame: str = 'body'                 # body (= imu0), base_link or a sensor name
    align: str = 'se3'
    vehicle: str = '0'
    name: str | None = None             # default: the estimate file's stem
    max_diff_s: float = 0.01            # association tolerance
    rpe_delta_m: float = 1.0
    rpe_delta_s: float = 1.0


def _ground_truth(layout: DatasetLayout, vehicle: str) -> Any:
    """Return the ground truth of B as an evo trajectory."""
    from uw_dataset.io.euroc import GROUND_TRUTH_FOLDER, GT_HEADER, read_stamped_table
    stamps, table = read_stamped_table(layout.mav(vehicle) / GROUND_TRUTH_FOLDER / 'data.csv',
                                       GT_HEADER)
    return _trajectory(quaternion_matrices(table[:, 4:8]), table[:, 1:4], stamps)


def _trajectory(rotation: np.ndarray, position: np.ndarray, stamps_ns: np.ndarray) -> Any:
    """Return an evo trajectory of (N, 3, 3) rotations and (N, 3) positions (vectorised)."""
    from evo.core.trajectory import PoseTrajectory3D
    poses = np.tile(np.eye(4), (len(position), 1, 1))
    poses[:, :3, :3], poses[:, :3, 3] = rotation, position
    return PoseTrajectory3D(poses_se3=list(poses), timestamps=stamps_ns / 1e9)


def _in_body(poses: Poses, t_b_s: np.ndarray) -> Any:
    """Return the estimate of frame S as one of B: T_WB = T_WS inv(T_BS), as an evo trajectory."""
    t_s_b = np.linalg.inv(t_b_s)
    rotation = np.einsum('nij,jk->nik', poses.rotation, t_s_b[:3, :3])
    position = poses.position_m + np.einsum('nij,j->ni', poses.rotation, t_s_b[:3, 3])
    return _trajectory(rotation, position, poses.stamps_ns)


def _t_body_frame(layout: DatasetLayout, vehicle: str, frame: str) -> np.ndarray:
    """Pose of ``frame`` in B (4x4): identity for body, from sensor.yaml otherwise."""
    from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml
    if frame in ('body', 'B'):
        return np.eye(4)
    mav = layout.mav(vehicle)
    if frame == 'base_link':
        return np.linalg.inv(node_matrix(read_opencv_yaml(mav / 'imu0' / 'sensor.yaml')
                                         ['T_base_link_S']))
    yaml_path = mav / frame / 'sensor.yaml'
    if not yaml_path.is_file() or frame.startswith('.'):
        known = sorted(p.name for p in mav.iterdir() if (p / 'sensor.yaml').is_file()
                       and '_' not in p.name)
        raise ConfigError(f'--frame {frame}: no such sensor in {mav} (body, base_link, '
                          f'{", ".join(known)})')
    return node_matrix(read_opencv_yaml(yaml_path)['T_BS'])


def _camera_stamps(layout: DatasetLayout, vehicle: str, frame: str) -> np.ndarray | None:
    from uw_dataset.io.euroc import CAM_HEADER
    listing = layout.mav(vehicle) / frame / 'data.csv'
    lines = listing.read_text().splitlines() if listing.is_file() else []
    if lines[:1] != [CAM_HEADER]:
        return None
    return np.array([int(line.split(',')[0]) for line in lines[1:] if line.strip()],
                    dtype=np.int64)


def posyaw_alignment(ref_xyz: np.ndarray, est_xyz: np.ndarray) -> np.ndarray:
    """4x4 rotation about z and translation moving ``est`` onto ``ref`` (least squares)."""
    mu_r, mu_e = ref_xyz.mean(axis=0), est_xyz.mean(axis=0)
    r, e = ref_xyz - mu_r, est_xyz - mu_e
    yaw = np.arctan2(np.sum(e[:, 0] * r[:, 1] - e[:, 1] * r[:, 0]),
                     np.sum(e[:, 0] * r[:, 0] + e[:, 1] * r[:, 1]))
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.eye(4)
    out[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    out[:3, 3] = mu_r - out[:3, :3] @ mu_e
    return out


def _align(ref: Any, est: Any, method: str) -> dict[str, Any]:
    if method in ('se3', 'sim3'):
        rotation, translation, scale = est.align(ref, correct_scale=method == 'sim3')
    elif method == 'posyaw':
        transform = posyaw_alignment(ref.positions_xyz, est.positions_xyz)
        est.transform(transform)
        rotation, translation, scale = transform[:3, :3], transform[:3, 3], 1.0
    else:
        rotation, translation, scale = np.eye(3), np.zeros(3), 1.0
    return {'method': method, 'rotation': np.asarray(rotation).tolist(),
            'translation_m': np.asarray(translation).tolist(), 'scale': float(scale)}


def rotation_errors_deg(ref: Any, est: Any) -> dict[str, float]:
    """Return statistics of the angle of R_ref^T R_est per pose, in degrees.

    What evo's APE(rotation_angle_deg) computes, vectorised (evo takes a matrix
    logarithm per pose: 25 s for a 10-minute 200 Hz trajectory; test_evaluate.py
    checks the two agree).
    """
    r_ref = np.asarray(ref.poses_se3)[:, :3, :3]
    r_est = np.asarray(est.poses_se3)[:, :3, :3]
    return _summary(np.degrees(rotation_angle_rad(r_ref, r_est)), 'deg')


def _statistics(metric: Any, unit: str) -> dict[str, float]:
    stats = metric.get_all_statistics()
    return {f'{k}_{unit}': float(stats[k]) for k in ('rmse', 'mean', 'median', 'std', 'min',
                                                     'max')}


def relative_errors(ref: Any, est: Any, pairs: list[tuple[int, int]]
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Return translation (m) and rotation (deg) errors of the relative poses of ``pairs``.

    evo's RPE error E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) (Q: reference, P: estimate),
    computed for all pairs at once (test_evaluate.py checks it equals evo's RPE).
    """
    q, p = ref.poses_se3, est.poses_se3

    def stack(poses: list, ids: list[int]) -> np.ndarray:
        return np.array([poses[k] for k in ids])
    i, j = [a for a, _ in pairs], [b for _, b in pairs]
    rel_q = np.linalg.inv(stack(q, i)) @ stack(q, j)
    rel_p = np.linalg.inv(stack(p, i)) @ stack(p, j)
    error = np.linalg.inv(rel_q) @ rel_p
    return (np.linalg.norm(error[:, :3, 3], axis=1),
            np.degrees(rotation_angle_rad(np.eye(3), error[:, :3, :3])))


def _summary(values: np.ndarray, unit: str) -> dict[str, float]:
    return {f'rmse_{unit}': float(np.sqrt(np.mean(values ** 2))),
            f'mean_{unit}': float(values.mean()), f'median_{unit}': float(np.median(values)),
            f'std_{unit}': float(values.std()), f'min_{unit}': float(values.min()),
            f'max_{unit}': float(values.max())}


def _rpe(ref: Any, est: Any, delta: float, unit: Any) -> dict[str, Any] | None:
    """RPE over consecutive pairs ``delta`` apart (evo's pair selection), or None."""
    from evo.core import metrics
    from evo.core.filters import FilterException
    try:
        pairs = metrics.id_pairs_from_delta(est.poses_se3, delta, unit, all_pairs=False)
    except FilterException:
        return None
    if not pairs:
        return None                     # the path is shorter than the delta
    translation, rotation = relative_errors(ref, est, pairs)
    return {'translation': _summary(translation, 'm'), 'rotation': _summary(rotation, 'deg'),
            'pairs': len(pairs)}


def _associate(layout: DatasetLayout, estimate: Path, options: EvaluationOptions
               ) -> tuple[Any, Any]:
    from evo.core import sync
    ref_traj = _ground_truth(layout, options.vehicle)
    t_b_s = _t_body_frame(layout, options.vehicle, options.frame)
    est = read_estimate(estimate, options.fmt,
                        _camera_stamps(layout, options.vehicle, options.frame))
    est_traj = _in_body(est, t_b_s)
    try:
        ref, out = sync.associate_trajectories(ref_traj, est_traj, max_diff=options.max_diff_s)
    except sync.SyncException:
        ref, out = None, None
    if ref is None or ref.num_poses < 3:
        count = 0 if ref is None else ref.num_poses
        raise ConfigError(f'{estimate}: {count} of its {len(est.stamps_ns)} poses are within '
                          f'{options.max_diff_s:g} s of a ground-truth stamp '
                          f'({ref_traj.timestamps[0]:.3f}..{ref_traj.timestamps[-1]:.3f} s); '
                          'at least 3 are needed (are the stamps in seconds / ns as the '
                          'format says?)')
    return ref, out


def evaluate(out: Path, estimate: Path, options: EvaluationOptions | None = None
             ) -> dict[str, Any]:
    """Score ``estimate``; writes and returns the evaluation record."""
    from evo.core import metrics
    from evo.core.units import Unit

    from uw_dataset.io.output import atomic_write_json
    options = options or EvaluationOptions()
    if options.align not in ALIGNMENTS:
        raise ConfigError(f'--align {options.align}: unknown (known: {", ".join(ALIGNMENTS)})')
    layout = DatasetLayout(out)
    if not layout.mav(options.vehicle).is_dir():
        raise DatasetError(f'{out}: no {layout.mav(options.vehicle).name}/ (not a dataset, or '
                           f'no vehicle {options.vehicle})')
    ref, est = _associate(layout, Path(estimate), options)
    alignment = _align(ref, est, options.align)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est))
    step_s = float(np.median(np.diff(ref.timestamps)))
    frames = max(1, int(round(options.rpe_delta_s / step_s))) if step_s > 0 else 1
    record: dict[str, Any] = {
        'estimate': str(Path(estimate).resolve()), 'format': options.fmt,
        'frame': options.frame, 'vehicle': options.vehicle, 'alignment': alignment,
        'associated_poses': int(ref.num_poses), 'max_diff_s': options.max_diff_s,
        'ate': _statistics(ape, 'm'), 'ate_rotation': rotation_errors_deg(ref, est),
        'rpe': {f'per_{options.rpe_delta_m:g}m': _rpe(ref, est, options.rpe_delta_m,
                                                      Unit.meters),
                f'per_{options.rpe_delta_s:g}s': _rpe(ref, est, frames, Unit.frames)},
        'path_length_m': float(ref.path_length),
    }
    name = options.name or Path(estimate).stem
    layout.evaluation(name).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(layout.evaluation(name), record)
    _plot(layout.evaluation(name).with_suffix('.png'), ref, est, ape.error, name)
    LOG.info('evaluate: %s: ATE rmse %.4f m (%d poses, %s alignment) -> %s', name,
             record['ate']['rmse_m'], record['associated_poses'], options.align,
             layout.evaluation(name))
    return record


def evaluate_variants(out: Path, pattern: str, options: EvaluationOptions | None = None
                      ) -> list[tuple[str, dict[str, Any] | None]]:
    """Score one estimate per condition variant: ``{variant}`` in ``pattern`` is its name.

    ``base`` is OUT itself, the others are the folders of OUT/variants/; a variant
    without an estimate file is listed as such. Writes OUT/evaluation/variants.json.
    """
    from uw_dataset.io.output import atomic_write_json
    options = options or EvaluationOptions()
    if '{variant}' not in pattern:
        raise ConfigError(f'--estimate {pattern}: with --variants it must name the variant as '
                          '{variant} (base: OUT itself), e.g. runs/{variant}.tum')
    from uw_dataset.pipeline.variants import variant_folders
    layout = DatasetLayout(out)
    rows: list[tuple[str, dict[str, Any] | None]] = []
    folders = variant_folders(out)
    for name, folder in folders:
        estimate = Path(pattern.replace('{variant}', name))
        rows.append((name, evaluate(folder, estimate, options) if estimate.is_file() else None))
    if all(record is None for _, record in rows):
        raise ConfigError(f'--estimate {pattern}: no such file for any variant '
                          f'({", ".join(name for name, _ in folders)})')
    layout.evaluation('variants').parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(layout.evaluation('variants'), dict(rows))
    return rows


def variants_table(rows: list[tuple[str, dict[str, Any] | None]]) -> str:
    """Return the robustness table (Markdown) of :func:`evaluate_variants`."""
    lines = ['| variant | poses | ATE rmse m | ATE max m | RPE/1m rmse m | RPE/1m rmse deg |',
             '|---|---|---|---|---|---|']
    for name, record in rows:
        if record is None:
            lines.append(f'| {name} | no estimate | | | | |')
            continue
        rpe = record['rpe'].get('per_1m') or {}
        trans = rpe.get('translation', {}).get('rmse_m')
        rot = rpe.get('rotation', {}).get('rmse_deg')
        lines.append(f'| {name} | {record["associated_poses"]} | {record["ate"]["rmse_m"]:.4f} '
                     f'| {record["ate"]["max_m"]:.4f} | '
                     f'{"-" if trans is None else f"{trans:.4f}"} | '
                     f'{"-" if rot is None else f"{rot:.3f}"} |')
    return '\n'.join(lines) + '\n'


def _plot(path: Path, ref: Any, est: Any, error: np.ndarray, name: str) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 8), height_ratios=(3, 1))
    k = max(1, len(error) // 4000)          # at most ~4000 points a line: the figure's detail
    top.plot(ref.positions_xyz[::k, 0], ref.positions_xyz[::k, 1], label='ground truth', lw=1.2)
    top.plot(est.positions_xyz[::k, 0], est.positions_xyz[::k, 1], label=f'{name} (aligned)',
             lw=0.9)
    top.set_xlabel('x [m]')
    top.set_ylabel('y [m]')
    top.set_aspect('equal', adjustable='datalim')
    top.legend(loc='best', fontsize=8)
    t = ref.timestamps - ref.timestamps[0]
    bottom.plot(t[::k], error[::k], lw=0.8, color='C3')
    bottom.set_xlabel('t [s]')
    bottom.set_ylabel('position error [m]')
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)

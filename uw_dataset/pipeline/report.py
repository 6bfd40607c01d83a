# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``OUT/report/``: a Markdown dataset report with a preview mosaic.

``report.md`` holds the sequence, the sensors of every vehicle (rates, counts,
intrinsics, noise), the scene, the render (preset, seconds per frame), the bag
(topics and message counts), the validation checks and links to the plots;
``mosaic.png`` shows evenly spaced frames of every camera, one row per frame,
one column per thesis image type (A to G) that exists.
"""
from __future__ import annotations

import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.config.scenario import Scenario, VehicleSpec
from uw_dataset.io.output import atomic_write, atomic_write_text
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.pipeline.validate import Check

__all__ = ['write_report', 'mosaic']

_TILE_WIDTH = 240
# (folder suffix, thesis type, label)
_COLUMNS = (('_exposed', 'A', 'A: water + lamps (exposed)'), ('_uniform', 'B', 'B: uniform light'),
            ('_normal', 'C', 'C: normals'), ('_depth_exr', 'D', 'D: depth'),
            ('_shadow', 'E', 'E: shadow mask'), ('_voldirect', 'F', 'F: volume direct'),
            ('_volindirect', 'G', 'G: volume indirect'))


def _tile(path: Path, kind: str) -> np.ndarray | None:
    import cv2
    pixels = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if pixels is None:
        return None
    if kind == 'D':                       # metres -> turbo colour map, 0-10 m
        valid = np.isfinite(pixels)
        scaled = np.clip(np.nan_to_num(pixels) / 10.0 * 255.0, 0, 255).astype(np.uint8)
        pixels = cv2.applyColorMap(scaled, cv2.COLORMAP_TURBO)
        pixels[~valid] = 0
    elif kind in ('F', 'G'):              # scene-linear light: scale to the 99th percentile
        rgb = np.nan_to_num(pixels[:, :, :3].astype(np.float64))
        top = max(float(np.percentile(rgb, 99)), 1e-9)
        pixels = (np.clip(rgb / top, 0, 1) ** (1 / 2.2) * 255).astype(np.uint8)
    elif pixels.dtype == np.uint16:
        pixels = np.right_shift(pixels, 8).astype(np.uint8)
    if pixels.ndim == 2:
        pixels = cv2.cvtColor(pixels, cv2.COLOR_GRAY2BGR)
    pixels = pixels[:, :, :3]
    height = int(round(pixels.shape[0] * _TILE_WIDTH / pixels.shape[1]))
    return cv2.resize(pixels, (_TILE_WIDTH, height), interpolation=cv2.INTER_AREA)


def mosaic(mav: Path, camera: str, stamps: list[int], rows: int = 4) -> np.ndarray | None:
    """BGR mosaic: ``rows`` evenly spaced frames x the image types present."""
    import cv2
    if not stamps:
        return None
    picks = sorted({stamps[int(round(i))] for i in np.linspace(0, len(stamps) - 1, rows)})
    columns = [(s, k, label) for s, k, label in _COLUMNS
               if (mav / f'{camera}{s}' / 'data').is_dir()]
    lines = []
    for stamp in picks:
        tiles = []
        for suffix, kind, _ in columns:
            folder = mav / f'{camera}{suffix}' / 'data'
            found = sorted(folder.glob(f'{stamp}.*'))
            tile = _tile(found[0], kind) if found else None
            tiles.append(tile)
        shape = next((t.shape for t in tiles if t is not None), None)
        if shape is None:
            continue
        lines.append(np.hstack([t if t is not None else np.zeros(shape, np.uint8)
                                for t in tiles]))
    if not lines:
        return None
    header = np.full((24, lines[0].shape[1], 3), 255, np.uint8)
    for i, (_, _, label) in enumerate(columns):
        cv2.putText(header, label, (i * _TILE_WIDTH + 4, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([header, *lines])


# worker stage names -> the thesis image types they make
_STAGES = {'A_F_G': 'A (with F, G)', 'E': 'E', 'B': 'B', 'C_D': 'C/D'}


def _render_summary(layout: DatasetLayout) -> dict[str, Any] | None:
    from uw_dataset.pipeline.estimate import done_records
    if not layout.render_job.exists():
        return None
    job = json.loads(layout.render_job.read_text())
    records = done_records(layout)
    stages = {}
    for key, label in _STAGES.items():
        values = [r.stage_seconds[key] for r in records if key in r.stage_seconds]
        if values:
            stages[label] = statistics.median(values)
    return {'settings': job.get('settings', {}), 'frames': len(job.get('frames', [])),
            'rendered': len(records), 'seconds': [r.seconds for r in records],
            'stage_medians': stages}


def _bag_summary(layout: DatasetLayout) -> list[tuple[str, str, int]]:
    import yaml
    if not layout.bag_metadata.exists():
        return []
    info = yaml.safe_load(layout.bag_metadata.read_text())['rosbag2_bagfile_information']
    return [(t['topic_metadata']['name'], t['topic_metadata']['type'], t['message_count'])
            for t in info['topics_with_message_count']]


def _simulated(layout: DatasetLayout, seq: Any) -> str:
    """'73.25 s simulated (ended at the last waypoint; sequence.duration_s 90)'."""
    import yaml
    try:
        summary = yaml.safe_load(layout.summary.read_text())
        duration = float(summary['duration_s'])
        reasons = sorted({str(v.get('end_reason')) for v in summary.get('vehicles', [])})
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError):
        return f'up to {seq.duration_s:g} s simulated (no {layout.summary.name})'
    why = {'last_waypoint': 'ended at the last waypoint', 'duration': 'ended at the duration'}
    ended = ', '.join(why.get(r, r) for r in reasons)
    return f'{duration:g} s simulated ({ended}; sequence.duration_s {seq.duration_s:g})'


def _vehicle_section(layout: DatasetLayout, spec: VehicleSpec) -> list[str]:
    import cv2
    mav = layout.mav(spec.id)
    lines = [f'## Vehicle {spec.id} (`{mav.name}/`)', '',
             '| sensor | rate | samples | details |', '|---|---|---|---|']
    for imu in spec.sensors.imus:
        n = _rows(mav / imu.name / 'data.csv')
        lines.append(f'| {imu.name} (IMU) | {imu.rate_hz:g} Hz | {n} | noise '
                     f'{imu.noise.profile}: gyro {imu.noise.gyroscope_noise_density:.3g} '
                     f'rad/s/√Hz, accel {imu.noise.accelerometer_noise_density:.3g} '
                     'm/s²/√Hz |')
    for p in spec.sensors.pressures:
        lines.append(f'| {p.name} (pressure) | {p.rate_hz:g} Hz | '
                     f'{_rows(mav / p.name / "data.csv")} | noise {p.noise_pa:g} Pa |')
    for cam in spec.sensors.cameras:
        fu, fv, cu, cv = cam.intrinsics
        lines.append(f'| {cam.name} (camera {cam.type}{cam.number}) | {cam.rate_hz:g} Hz | '
                     f'{_rows(mav / cam.name / "data.csv")} | {cam.resolution[0]}×'
                     f'{cam.resolution[1]}, f = {fu:.2f} px, c = ({cu:g}, {cv:g}) |')
    lines.append('')
    for cam in spec.sensors.cameras:
        stamps = [int(r.split(',')[0]) for r in
                  (mav / cam.name / 'data.csv').read_text().splitlines()[1:] if r]
        image = mosaic(mav, cam.name, stamps)
        if image is None:
            continue
        name = f'mosaic_{mav.name}_{cam.name}.png'
        ok, encoded = cv2.imencode('.png', image)
        if ok:
            data = encoded.tobytes()
            atomic_write(layout.report / name, lambda stream: stream.write(data))
            lines += [f'![{cam.name} preview]({name})', '']
    return lines


def _scene_section(layout: DatasetLayout) -> list[str]:
    if not layout.scene_record.exists():
        return []
    record = json.loads(layout.scene_record.read_text())
    mesh = layout.scene_mesh.relative_to(layout.root)
    return ['## Scene', '', f'{record.get("objects", "?")} objects, '
            f'{record.get("triangles", "?")} triangles (`{mesh}`), built in '
            f'{record.get("total_s", "?")} s; layout seed {record.get("seed")}.', '']


def _render_section(layout: DatasetLayout) -> list[str]:
    render = _render_summary(layout)
    lines: list[str] = []
    if render is not None:
        s = render['settings']
        secs = render['seconds']
        timing = (f'median {statistics.median(secs):.2f} s per frame (all image types), '
                  f'{sum(secs):.0f} s in all' if secs else 'no timing records')
        if render['stage_medians']:
            timing += ' (median s by image type: ' + ', '.join(
                f'{label} {value:.2f}' for label, value in render['stage_medians'].items()) + ')'
        extra = ''.join(f', {name} {s[key]}' for key, name in (
            ('uniform_samples', 'B samples'), ('denoise_guiding', 'denoise guiding'),
            ('denoise_split', 'split denoising'))
            if s.get(key) is not None)
        lines += ['## Render', '', f'{render["rendered"]} of {render["frames"]} frames; preset '
                  f'{s.get("preset")}, samples {s.get("samples") or "preset"}{extra}, device '
                  f'{s.get("device")}; {timing}.', '']
    if layout.manifest.exists():
        info = json.loads(layout.manifest.read_text())
        lines += [f'Rendered on {len(info["workers"])} Dask worker(s): '
                  f'{info["frames_per_hour"] or 0:.0f} frames/hour overall, '
                  f'{info["reruns"]} frame(s) re-run after a failure.', '',
                  '| worker | frames | busy s | frames/hour |', '|---|---|---|---|']
        lines += [f'| {name} | {w["frames"]} | {w["busy_s"]:.1f} | '
                  f'{w["frames_per_hour"] or 0:.0f} |' for name, w in info['workers'].items()]
        lines.append('')
    return lines


def write_report(out: Path, scenario: Scenario, checks: list[Check] | None = None) -> Path:
    """Write ``OUT/report/report.md`` (+ ``mosaic_<vehicle>_<camera>.png``); returns the path."""
    from uw_dataset import __version__
    from uw_dataset.base.timebase import iso_of_ns
    layout = DatasetLayout(out)
    layout.report.mkdir(exist_ok=True)
    seq = scenario.sequence
    lines = [f'# Dataset report: sequence {seq.id}', '',
             f'uw_dataset {__version__}; seed {scenario.seed}; {_simulated(layout, seq)} at '
             f'{scenario.rates.sim_hz} Hz; {len(scenario.vehicles)} vehicle(s); stamps from '
             f'{iso_of_ns(seq.start_time_ns)} ({seq.start_time_ns} ns, sequence.start_time).',
             '']
    for spec in scenario.vehicles:
        lines += _vehicle_section(layout, spec)
    lines += _scene_section(layout) + _render_section(layout)
    topics = _bag_summary(layout)
    if topics:
        lines += [f'## Bag (`{layout.bag.name}/`)', '', '| topic | type | messages |',
                  '|---|---|---|']
        lines += [f'| `{t}` | `{k}` | {n} |' for t, k, n in topics]
        lines.append('')
    if checks is not None:
        failed = [c for c in checks if not c.ok]
        lines += ['## Validation', '', f'{len(checks) - len(failed)} of {len(checks)} checks '
                  'passed (`uw-dataset validate`).', '']
        lines += [f'- FAIL {c.what}: {c.detail}' for c in failed]
        lines.append('')
    plots = sorted(layout.plots.glob('*.png')) if layout.plots.is_dir() else []
    if plots:
        lines += ['## Plots', '']
        lines += [f'![{p.stem}](../{layout.plots.name}/{p.name})' for p in plots]
        lines.append('')
    atomic_write_text(layout.report_md, '\n'.join(lines))
    return layout.report_md


def _rows(path: Path) -> int:
    try:
        return sum(1 for line in path.read_text().splitlines()[1:] if line.strip())
    except OSError:
        return 0

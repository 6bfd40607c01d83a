# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark of the scene conditions: render seconds per frame and peak memory with marine snow.

``python tools/bench_snow.py [--conditions thesis snowfall blizzard] [--frames 6]
[--preset fast] [--samples 8] [--width 320] [--memory] [--previews DIR] [--workdir DIR]``

Runs the real pipeline on config/demo.yaml (its trajectory, lamps, world and camera,
at ``--width``): simulates it once per ``scene.conditions`` preset, builds each water
preset's world once (the conditions of the same water share it by hard links) and
renders ``--frames`` frames spread over the sequence (``render --shard 0/N``) in a
fresh process, then prints a Markdown table: the worker's seconds per frame (mean,
Blender start-up excluded), the snow's share per stage, the extra time against the
snow-free condition of the same water, particles in view per frame and the render
process tree's peak resident memory.

``--memory`` also renders the snowfall conditions for a 1-minute and a 10-minute
sequence (the same number of frames, spread over each) and prints both peak
memories: the snow near a camera is all a frame holds, so memory must not grow with
the sequence. ``--previews DIR`` writes one JPEG with the first frame of every
condition side by side (docs/previews/conditions.jpg).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
_RSS = ('import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True); '
        'print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)')


def _cli(*args: str) -> None:
    subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', *args], check=True)


def _scenario(folder: Path, conditions: str, width: int, duration_s: float | None) -> Path:
    import yaml
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc.setdefault('scene', {})['conditions'] = conditions
    camera = doc['sensors']['cameras'][0]
    camera['resolution'] = [width, width * 9 // 16]
    if duration_s is not None:
        doc['sequence'].update(duration_s=duration_s, end_at_last_waypoint=False)
    path = folder / f'{conditions}_{width}_{duration_s or "demo"}.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


def _world(folder: Path, scenario: Path, out: Path, water: str) -> None:
    """Give ``out`` the world of its water preset: built once, then hard-linked."""
    from uw_dataset.pipeline.layout import DatasetLayout
    shared, mine = DatasetLayout(folder / f'world_{water}').scene, DatasetLayout(out).scene
    if not shared.is_dir():
        _cli('scene', str(scenario), '-o', str(shared.parent))
    for src in shared.rglob('*'):
        dst = mine / src.relative_to(shared)
        if src.is_dir():
            dst.mkdir(parents=True, exist_ok=True)
        elif not dst.exists():
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.link(src, dst)


def _run(folder: Path, conditions: str, args, duration_s: float | None = None) -> dict:
    """Simulate and render one condition; the per-frame record of its rendered frames."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.pipeline.layout import DatasetLayout
    scenario = _scenario(folder, conditions, args.width, duration_s)
    out = folder / scenario.stem
    if not DatasetLayout(out).render.is_dir():
        _cli('simulate', str(scenario), '-o', str(out), '--overwrite')
    _world(folder, scenario, out, load_scenario(scenario).scene.water.preset)
    frames = len((out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()) - 1
    step = max(1, frames // args.frames)
    shutil.rmtree(DatasetLayout(out).render, ignore_errors=True)   # measure, never resume
    proc = subprocess.run([sys.executable, '-c', _RSS, sys.executable, '-m',
                           'uw_dataset.cli.main', '-q', 'render', str(out), '--preset',
                           args.preset, '--samples', str(args.samples), '--shard', f'0/{step}',
                           '--overwrite'], check=True, capture_output=True, text=True)
    peak_mib = int(proc.stdout.split()[-1]) / 1024
    worker = DatasetLayout(out).frames_raw / 'mav0_cam0'
    records = [json.loads(p.read_text()) for p in sorted(worker.glob('*.done.json'))]
    return {'out': out, 'records': records, 'peak_mib': peak_mib, 'frames': frames,
            'particles': _particles_per_frame(out, records)}


def _particles_per_frame(out: Path, records: list[dict]) -> float | None:
    """Mean number of particles a frame lists (export's rule: centre in view, >= 0.5 px)."""
    from uw_dataset.pipeline.layout import DatasetLayout
    from uw_dataset.render.job import RenderJob
    from uw_dataset.render.snow import visible_particles
    layout = DatasetLayout(out)
    job = RenderJob.load(layout.render_job)
    if job.snow is None:
        return None
    frames = {f.stamp_ns: f for f in job.frames}
    camera = job.cameras['mav0_cam0']
    focal_px = camera.lens_mm / camera.sensor_width_mm * camera.width
    counts = []
    for record in records:
        frame = frames[record['stamp_ns']]
        positions = np.load(layout.frames_raw / 'mav0_cam0'
                            / f'{record["stamp_ns"]}.positions.npy')
        rotation = np.array(frame.rotation_world_optical)
        depth = ((positions - np.array(frame.position_m)) @ rotation)[:, :, 2]
        seen, _ = visible_particles(job.snow, frame.stamp_ns * 1e-9, frame.position_m, rotation,
                                    focal_px, (camera.width, camera.height), depth)
        counts.append(len(seen.ids))
    return float(np.mean(counts))


def _row(name: str, result: dict, base: dict | None) -> str:
    seconds = float(np.mean([r['seconds'] for r in result['records']]))
    snow = np.mean([r['stage_seconds'].get('snow', 0.0) + r['stage_seconds'].get('H_I', 0.0)
                    for r in result['records']])
    extra = '' if base is None else \
        f'{100 * (seconds / np.mean([r["seconds"] for r in base["records"]]) - 1):+.0f} %'
    listed = '' if result['particles'] is None else f'{result["particles"]:.0f}'
    return (f'| {name} | {len(result["records"])} | {seconds:.2f} | {snow:.2f} | {extra} | '
            f'{listed} | {result["peak_mib"]:.0f} |')


def _previews(results: dict[str, dict], folder: Path) -> None:
    import cv2

    from uw_dataset.pipeline.layout import DatasetLayout
    tiles = []
    for name, result in results.items():
        stamp = result['records'][0]['stamp_ns']
        image = cv2.imread(str(DatasetLayout(result['out']).frames_raw / 'mav0_cam0'
                               / f'{stamp}.A.png'))
        cv2.putText(image, name, (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2)
        tiles.append(image)
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / 'conditions.jpg'), np.hstack(tiles), [cv2.IMWRITE_JPEG_QUALITY, 88])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--conditions', nargs='+', default=['thesis', 'snowfall', 'blizzard'])
    parser.add_argument('--frames', type=int, default=6)
    parser.add_argument('--preset', default='fast')
    parser.add_argument('--samples', type=int, default=8)
    parser.add_argument('--width', type=int, default=320)
    parser.add_argument('--memory', action='store_true')
    parser.add_argument('--previews', type=Path)
    parser.add_argument('--workdir', type=Path)
    args = parser.parse_args()
    from uw_dataset.config.scene import CONDITIONS
    with tempfile.TemporaryDirectory(prefix='uw_bench_snow_') as tmp:
        folder = args.workdir or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        results = {name: _run(folder, name, args) for name in args.conditions}
        print(f'demo trajectory, {args.width} px, --preset {args.preset} --samples '
              f'{args.samples}, {args.frames} frames spread over the sequence\n')
        print('| conditions | frames | s / frame | snow s / frame | vs no snow | '
              'particles listed / frame | peak MiB |\n|---|---|---|---|---|---|---|')
        for name, result in results.items():
            water = CONDITIONS[name]['water']
            base = next((results[n] for n in results if CONDITIONS[n]['water'] == water
                         and not CONDITIONS[n]['marine_snow'] and n != name), None)
            print(_row(name, result, base))
        if args.memory:
            print('\n| snowfall sequence | frames rendered | peak MiB |\n|---|---|---|')
            for duration in (60.0, 600.0):
                result = _run(folder, 'snowfall', args, duration)
                print(f'| {duration / 60:.0f} min ({result["frames"]} frames) | '
                      f'{len(result["records"])} | {result["peak_mib"]:.0f} |')
        if args.previews:
            _previews(results, args.previews)
    return 0


if __name__ == '__main__':
    sys.exit(main())

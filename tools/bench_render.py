# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Render benchmark: seconds per frame (all image types) and PSNR per quality preset.

``python tools/bench_render.py [--width 1280] [--reference-samples 2048]
[--presets balanced fast thesis balanced:96] [--view pipeline] [--workdir DIR]``
(``NAME:SAMPLES`` overrides a preset's samples).

Builds the default world of config/demo.yaml (``uw-dataset scene``), then renders
one frame of one view (tools/scene_previews.py VIEWS, EELY500 optics, the two
default vehicle lamps) with the render worker once per preset -- A with the water,
the E shadow renders, B, and the exact C/D ground truth, i.e. everything a frame
costs -- and once as the reference: the thesis bounces, no denoising,
``--reference-samples`` samples. Prints a Markdown table: wall seconds per frame
(the worker's own per-frame time, Blender start-up excluded) and PSNR of the 8-bit
sRGB A image against the reference.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tools'))


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """PSNR in dB of two 8-bit images."""
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return float('inf') if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


def _job(folder: Path, blend: Path, name: str, width: int, view: str, settings: dict) -> Path:
    from scene_previews import look_at, view_pose
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.render.camera import blender_camera_matrix

    scenario = load_scenario(ROOT / 'config' / 'demo.yaml')
    spec = scenario.vehicles[0]
    cam = spec.sensors.cameras[0]
    rot, pos = look_at(*view_pose(view, blend.parent / 'objects.csv'))
    t_world_opt = np.eye(4)
    t_world_opt[:3, :3], t_world_opt[:3, 3] = rot, pos
    t_world_body = t_world_opt @ np.linalg.inv(cam.mount.matrix)
    lights, placed = {}, {}
    for light in spec.sensors.lights:
        t = t_world_body @ light.mount.matrix
        lights[light.name] = {'power_w': light.power_w, 'spot_angle_rad': light.spot_angle_rad,
                              'blend': light.blend, 'radius_m': light.radius_m,
                              'color': list(light.color)}
        placed[light.name] = blender_camera_matrix(t[:3, :3], t[:3, 3]).tolist()
    height = width * cam.resolution[1] // cam.resolution[0]
    job = {'scene_blend': str(blend), 'output_dir': str(folder / name), 'settings': settings,
           'cameras': {'cam0': {'lens_mm': cam.lens_mm, 'sensor_width_mm': cam.sensor_width_mm,
                                'width': width, 'height': height, 'f_stop': cam.f_stop,
                                'focus_distance_m': 4.0}},
           'lights': lights,
           'frames': [{'camera': 'cam0', 'stamp_ns': 0, 'rotation_world_optical': rot.tolist(),
                       'position_m': pos.tolist(), 'lights': placed}]}
    path = folder / f'{name}.json'
    path.write_text(json.dumps(job))
    return path


def _render(job: Path) -> tuple[float, np.ndarray]:
    import cv2
    out = Path(json.loads(job.read_text())['output_dir']) / 'cam0'
    if (out / '0.done.json').exists() and 'reference' in job.name:    # --workdir reuse
        return float(json.loads((out / '0.done.json').read_text())['seconds']), \
            cv2.imread(str(out / '0.A.png'))
    subprocess.run([sys.executable, '-m', 'uw_dataset.render.worker', str(job)], check=True,
                   capture_output=True)
    out = Path(json.loads(job.read_text())['output_dir']) / 'cam0'
    record = json.loads((out / '0.done.json').read_text())
    return float(record['seconds']), cv2.imread(str(out / '0.A.png'))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--width', type=int, default=1280)
    parser.add_argument('--reference-samples', type=int, default=2048)
    parser.add_argument('--presets', nargs='+', default=['balanced', 'fast', 'thesis'])
    parser.add_argument('--view', default='pipeline')
    parser.add_argument('--workdir', type=Path,
                        help='keep the scene and renders here; a reference found there is reused')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix='uw_bench_render_') as tmp:
        folder = args.workdir or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        start = time.monotonic()
        if not (folder / 'out' / 'scene' / 'scene.blend').exists():
            subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'scene',
                            str(ROOT / 'config' / 'demo.yaml'), '-o', str(folder / 'out')],
                           check=True)
        blend = folder / 'out' / 'scene' / 'scene.blend'
        print(f'scene built in {time.monotonic() - start:.1f} s', flush=True)
        ref_job = _job(folder, blend, 'reference', args.width, args.view,
                       {'preset': 'thesis', 'samples': args.reference_samples,
                        'denoise': False})
        ref_s, reference = _render(ref_job)
        print(f'reference ({args.reference_samples} samples, no denoising): {ref_s:.1f} s',
              flush=True)
        rows = []
        for spec in args.presets:           # NAME or NAME:SAMPLES
            preset, _, samples = spec.partition(':')
            settings = {'preset': preset, 'samples': int(samples) if samples else None}
            seconds, image = _render(_job(folder, blend, spec.replace(':', '_'), args.width,
                                          args.view, settings))
            preset = spec
            rows.append((preset, seconds, psnr(image, reference)))
            print(f'{preset}: {seconds:.1f} s, {rows[-1][2]:.2f} dB', flush=True)
    height = args.width * 9 // 16
    print(f'\n| preset | s / frame ({args.width}x{height}, A-E + C/D ground truth) | '
          f'PSNR of A vs {args.reference_samples}-sample reference |')
    print('|---|---|---|')
    for preset, seconds, value in rows:
        print(f'| {preset} | {seconds:.1f} | {value:.2f} dB |')
    return 0


if __name__ == '__main__':
    sys.exit(main())

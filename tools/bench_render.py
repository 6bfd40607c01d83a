# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Render benchmark: seconds per frame (all image types) and PSNR per quality preset.

``python tools/bench_render.py [--width 1280] [--reference-samples 2048]
[--reference-seeds 2] [--presets balanced fast thesis balanced:96] [--view pipeline]
[--device CPU|AUTO|CUDA|OPTIX|...] [--blender PATH] [--workdir DIR]``
(``NAME:SAMPLES`` overrides a preset's samples).

Builds the default world of config/demo.yaml (``uw-dataset scene``), then renders
one frame of one view (tools/scene_previews.py VIEWS, EELY500 optics, the two
default vehicle lamps) with the render worker once per preset -- A with the water,
the E shadow renders, B, and the exact C/D ground truth, i.e. everything a frame
costs -- and ``--reference-seeds`` times as the reference: the thesis bounces, no
denoising, ``--reference-samples`` samples, seeds 1, 2, ... (the presets render with
seed 0: a reference with the same seed shares their noise and flatters them). Prints
a Markdown table: wall seconds per frame (the worker's own per-frame time, Blender
start-up excluded) and the PSNR of A.

Quality is measured on the raw A (``A.exr``, sRGB-encoded, clipped to [0, 1], in
float: no 8-bit rounding or dither) against the mean of the references. A
reference has noise of its own, which caps every PSNR; two or more seeds measure
it and the "corrected" column subtracts the noise left in their mean, which
estimates the PSNR against the noise-free image (core/image_quality.py).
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

from uw_dataset.core.image_quality import psnr_db, ReferenceSet

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tools'))


def encoded(linear: np.ndarray) -> np.ndarray:
    """Return the display values of a raw render: sRGB-encoded, clipped to [0, 1]."""
    from uw_dataset.core.exposure import srgb_encode
    return srgb_encode(np.clip(linear.astype(np.float64), 0.0, 1.0))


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


def _render(job: Path, blender: str | None, reuse: bool = False) -> tuple[float, np.ndarray]:
    """Render a job (or reuse its finished frame); its seconds and raw A (linear RGB)."""
    from uw_dataset.cli.render_commands import run_blender
    from uw_dataset.errors import UwDatasetError
    from uw_dataset.io.render_export import read_passes
    out = Path(json.loads(job.read_text())['output_dir']) / 'cam0'
    if not (reuse and (out / '0.done.json').exists()):
        try:
            run_blender('worker', job, Path(blender) if blender else None)
        except UwDatasetError as exc:
            raise SystemExit(f'bench_render: {job.name}: {exc}') from None
    record = json.loads((out / '0.done.json').read_text())
    return float(record['seconds']), read_passes(out / '0.A.exr')['RGB']


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--width', type=int, default=1280)
    parser.add_argument('--reference-samples', type=int, default=2048)
    parser.add_argument('--reference-seeds', type=int, default=2,
                        help='independent references (>= 2 measures their noise)')
    parser.add_argument('--presets', nargs='+', default=['balanced', 'fast', 'thesis'])
    parser.add_argument('--view', default='pipeline')
    parser.add_argument('--device', default='CPU',
                        help='CPU, AUTO (the first GPU backend found), CUDA, OPTIX, HIP, '
                             'METAL, ONEAPI')
    parser.add_argument('--blender', help='a Blender binary instead of the bpy module')
    parser.add_argument('--workdir', type=Path,
                        help='keep the scene and renders here; references found there are '
                             'reused')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix='uw_bench_render_') as tmp:
        folder = args.workdir or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        start = time.monotonic()
        if not (folder / 'out' / 'scene' / 'scene.blend').exists():
            subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'scene',
                            str(ROOT / 'config' / 'demo.yaml'), '-o', str(folder / 'out')]
                           + (['--blender', args.blender] if args.blender else []), check=True)
        blend = folder / 'out' / 'scene' / 'scene.blend'
        print(f'scene built in {time.monotonic() - start:.1f} s', flush=True)
        references = []
        for seed in range(1, args.reference_seeds + 1):   # the presets render with seed 0
            name = f'reference_seed{seed}'
            seconds, image = _render(_job(folder, blend, name, args.width, args.view,
                                          {'preset': 'thesis', 'denoise': False, 'seed': seed,
                                           'samples': args.reference_samples,
                                           'device': args.device}), args.blender, reuse=True)
            references.append(encoded(image))
            print(f'reference seed {seed} ({args.reference_samples} samples, no denoising): '
                  f'{seconds:.1f} s', flush=True)
        refs = ReferenceSet(references)
        if refs.pair_mse is not None:
            print(f'one reference vs another: {psnr_db(refs.pair_mse):.2f} dB; noise left in '
                  f'their mean: {psnr_db(refs.noise_mse):.2f} dB', flush=True)
        rows = []
        for spec in args.presets:           # NAME or NAME:SAMPLES
            preset, _, samples = spec.partition(':')
            settings = {'preset': preset, 'samples': int(samples) if samples else None,
                        'device': args.device}
            seconds, image = _render(_job(folder, blend, spec.replace(':', '_'), args.width,
                                          args.view, settings), args.blender)
            value, corrected = refs.psnr_db(encoded(image))
            rows.append((spec, seconds, value, corrected))
            print(f'{spec}: {seconds:.1f} s, {rows[-1][2]:.2f} dB'
                  + (f', corrected {corrected:.2f} dB' if corrected else ''), flush=True)
    height = args.width * 9 // 16
    print(f'\n| preset | s / frame ({args.width}x{height}, A-E + C/D ground truth) | PSNR of A '
          f'vs {args.reference_seeds}x{args.reference_samples}-sample reference | corrected '
          f'for the reference\'s noise |')
    print('|---|---|---|---|')
    for spec, seconds, value, corrected in rows:
        print(f'| {spec} | {seconds:.1f} | {value:.2f} dB | '
              f'{"-" if corrected is None else f"{corrected:.2f} dB"} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Render benchmark: seconds per frame (all image types) and PSNR per quality preset.

``python tools/bench_render.py [--width 1280] [--reference-samples 2048]
[--reference-seeds 2] [--presets balanced fast thesis balanced:96] [--view pipeline]
[--water thesis|clear|coastal|turbid] [--far-m 3] [--detail-sigma-px 4]
[--device CPU|AUTO|CUDA|OPTIX|...] [--blender PATH] [--workdir DIR] [--reuse-presets]
[--exposure-ms E] [--readout-ms R] [--port flat|dome]`` (E, R, the port with
``--reference-seeds 0``: the cost of motion
blur, a rolling shutter and port glass)
(``NAME:SAMPLES`` overrides a preset's samples, ``,KEY=VALUE`` any job setting, e.g.
``balanced:64,denoise_guiding=none``).

Builds the default world of config/demo.yaml (``uw-dataset scene``), then renders
one frame of one view (tools/scene_previews.py VIEWS, EELY500 optics, the two
default vehicle lamps) with the render worker once per preset -- A with the water,
the E shadow renders, B, and the exact C/D ground truth, i.e. everything a frame
costs -- and ``--reference-seeds`` times as the reference: the thesis bounces, no
denoising, ``--reference-samples`` samples, seeds 1, 2, ... (the presets render with
seed 0: a reference with the same seed shares their noise and flatters them). Prints
a Markdown table: wall seconds per frame (the worker's own per-frame time, Blender
start-up excluded) and per image type, the PSNR of A and of B, and A's far-field
detail.

Quality is measured on the raw A (``A.exr``, sRGB-encoded, clipped to [0, 1], in
float: no 8-bit rounding or dither) against the mean of the references. A
reference has noise of its own, which caps every PSNR; two or more seeds measure
it and the "corrected" column subtracts the noise left in their mean, which
estimates the PSNR against the noise-free image (tools/image_quality.py). B is
measured the same way against the references' B. With ``thesis`` among the
presets, each other preset's corrected PSNR difference to it is printed with its
1-sigma uncertainty from the references' noise (ReferenceSet.difference_db).

PSNR cannot tell whether a denoiser keeps or invents fine texture seen through the
water, so A's detail is measured too: the band-pass (image minus its Gaussian blur,
``--detail-sigma-px``) over the pixels whose surface is at least ``--far-m`` away;
"detail gain" 1 = the references' contrast of that detail, < 1 smoothed away, > 1
exaggerated, "detail error" its noise-corrected squared error over the detail's
energy. With three or more references each one's gain against the others is
printed: their spread is the measure's own uncertainty (at 1 px the references'
noise swamps the detail of turbid water, hence the 4 px default).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.pipeline.layout import SCENE_OBJECTS, DatasetLayout

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tools'))

from image_quality import band_pass, psnr_db, ReferenceSet  # noqa: E402 (tools/)


def encoded(linear: np.ndarray) -> np.ndarray:
    """Return the display values of a raw render: sRGB-encoded, clipped to [0, 1]."""
    from uw_dataset.core.exposure import srgb_encode
    return srgb_encode(np.clip(linear.astype(np.float64), 0.0, 1.0))


# --exposure-ms / --readout-ms: the camera moves while it exposes, 0.5 m/s along its view
# and turning 0.3 rad/s about its vertical axis (keys 1 ms apart), for the cost of blur
MOVE_M_S, TURN_RAD_S = 0.5, 0.3


def _moving(rot: np.ndarray, pos: np.ndarray, placed_body: dict, shutter: Any) -> list:
    """Motion keys over the shutter interval of a camera moving at MOVE_M_S, TURN_RAD_S."""
    from scipy.spatial.transform import Rotation
    from uw_dataset.render.camera import blender_camera_matrix
    from uw_dataset.render.job import MotionKey
    keys = []
    n = max(3, int(np.ceil(shutter.interval_s * 1000)) + 1)
    for t in np.linspace(-shutter.interval_s / 2, shutter.interval_s / 2, n):
        turn = Rotation.from_rotvec([0.0, -TURN_RAD_S * t, 0.0]).as_matrix()  # optical y: down
        r = rot @ turn
        p = pos + MOVE_M_S * t * rot[:, 2]
        t_world_opt = np.eye(4)
        t_world_opt[:3, :3], t_world_opt[:3, 3] = r, p
        lights = {}
        for name, body in placed_body.items():
            m = t_world_opt @ body
            lights[name] = blender_camera_matrix(m[:3, :3], m[:3, 3]).tolist()
        keys.append(MotionKey(t_s=float(t), camera=blender_camera_matrix(r, p).tolist(),
                              lights=lights))
    return keys


def _job(folder: Path, blend: Path, name: str, width: int, view: str, settings: dict,
         exposure_s: float = 0.0, readout_s: float = 0.0, port: str | None = None) -> Path:
    from scene_previews import look_at, view_pose
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.render.camera import blender_camera_matrix
    from uw_dataset.config.camera_timing import CameraTiming
    from uw_dataset.render.job import Camera, Frame, Light, RenderJob, Settings, Shutter
    from uw_dataset.pipeline.render import port_glass
    from uw_dataset.config.camera_port import Port

    scenario = load_scenario(ROOT / 'config' / 'demo.yaml')
    spec = scenario.vehicles[0]
    cam = spec.sensors.cameras[0]
    rot, pos = look_at(*view_pose(view, blend.parent / SCENE_OBJECTS))
    t_world_opt = np.eye(4)
    t_world_opt[:3, :3], t_world_opt[:3, 3] = rot, pos
    t_world_body = t_world_opt @ np.linalg.inv(cam.mount.matrix)
    lights, placed, relative = {}, {}, {}
    for light in spec.sensors.lights:
        t = t_world_body @ light.mount.matrix
        relative[light.name] = np.linalg.inv(t_world_opt) @ t
        lights[light.name] = Light(power_w=light.power_w, spot_angle_rad=light.spot_angle_rad,
                                   blend=light.blend, radius_m=light.radius_m,
                                   color=list(light.color))
        placed[light.name] = blender_camera_matrix(t[:3, :3], t[:3, 3]).tolist()
    height = width * cam.resolution[1] // cam.resolution[0]
    shutter = None
    if exposure_s or readout_s:
        interval = CameraTiming(exposure_s=exposure_s, readout_s=readout_s).interval_s(height)
        shutter = Shutter(interval_s=interval, rolling=readout_s > 0,
                          rolling_duration=exposure_s / interval)
    job = RenderJob(scene_blend=str(blend), output_dir=str(folder / name),
                    settings=Settings(**settings),
                    cameras={'cam0': Camera(lens_mm=cam.lens_mm,
                                            sensor_width_mm=cam.sensor_width_mm, width=width,
                                            height=height, f_stop=cam.f_stop,
                                            focus_distance_m=4.0, shutter=shutter,
                                            port=port_glass(dataclasses.replace(
                                                cam, port=Port(type=port))) if port
                                            else None)},
                    lights=lights,
                    frames=[Frame(camera='cam0', stamp_ns=0, rotation_world_optical=rot.tolist(),
                                  position_m=pos.tolist(), lights=placed,
                                  motion=_moving(rot, pos, relative, shutter) if shutter
                                  else None)])
    path = folder / f'{name}.json'
    path.write_text(job.to_json())
    return path


def _render(job: Path, blender: str | None, reuse: bool = False) -> tuple[dict, Path]:
    """Render a job (or reuse its finished frame); its completion record and folder."""
    from uw_dataset.render.launch import BlenderFailed, run_blender
    out = Path(json.loads(job.read_text())['output_dir']) / 'cam0'
    if not (reuse and (out / '0.done.json').exists()):
        shutil.rmtree(out.parent, ignore_errors=True)   # else the worker resumes: no render
        try:
            run_blender('worker', job, Path(blender) if blender else None)
        except BlenderFailed as exc:
            raise SystemExit(f'bench_render: {job.name}: {exc}') from None
    return json.loads((out / '0.done.json').read_text()), out


def _raw(out: Path, kind: str = 'A') -> np.ndarray:
    """Read the raw linear RGB of image type ``kind`` (A: water and lamps, B: uniform)."""
    from uw_dataset.io.images import read_passes
    return read_passes(out / f'0.{kind}.exr')['RGB']


def surface_ranges(out: Path, job: Path) -> np.ndarray:
    """Distance of every pixel's surface from the camera (m; NaN: open water)."""
    positions = np.load(out / '0.positions.npy').astype(np.float64)
    camera = np.array(json.loads(job.read_text())['frames'][0]['position_m'])
    return np.linalg.norm(positions - camera, axis=2)


def _volume_passes(out: Path) -> tuple[np.ndarray, np.ndarray]:
    """Thesis types F and G: the A render's linear Volume Direct / Indirect passes.

    The denoised ones where the preset splits denoising (what the dataset exports).
    """
    from uw_dataset.io.images import read_passes
    from uw_dataset.render.split_denoise import DENOISED_PASSES
    passes = read_passes(out / '0.passes.exr')
    return tuple(passes.get(DENOISED_PASSES[raw], passes[raw])[:, :, :3].astype(np.float64)
                 for raw in ('Volume Direct', 'Volume Indirect'))


def preset_settings(spec: str, device: str) -> dict:
    """Job settings of a preset spec ``NAME[:SAMPLES][,KEY=VALUE...]``.

    KEY is a job setting (render/worker.py), e.g. ``balanced:64,denoise_guiding=none``
    or ``balanced,uniform_samples=8``, or ``cycles.NAME`` / ``world_cycles.NAME`` for
    any Cycles property (``balanced,cycles.volume_biased=true``); VALUE is read as
    JSON where it parses.
    """
    head, *pairs = spec.split(',')
    preset, _, samples = head.partition(':')
    settings = {'preset': preset, 'samples': int(samples) if samples else None,
                'device': device}
    for pair in pairs:
        key, sep, value = pair.partition('=')
        if not sep:
            raise SystemExit(f'bench_render: preset spec {spec!r}: {pair!r} is not KEY=VALUE')
        try:
            value = json.loads(value)
        except ValueError:
            pass
        group, dot, name = key.partition('.')     # cycles.NAME / world_cycles.NAME
        if dot:
            settings.setdefault(group, {})[name] = value
        else:
            settings[key] = value
    return settings


def _folder_name(spec: str) -> str:
    return spec.replace(':', '_').replace(',', '_').replace('=', '-')


def error_split(image: np.ndarray, references: list[np.ndarray], ranges: np.ndarray) -> str:
    """Where an image's noise-corrected squared error sits: by distance, scale, bias."""
    from scipy.ndimage import gaussian_filter
    stack = np.array(references)
    mean = stack.mean(axis=0)
    noise = stack.var(axis=0, ddof=1) / len(references)   # per pixel, in the mean
    diff = image - mean
    error = diff ** 2 - noise
    total = error.sum()
    with np.errstate(invalid='ignore'):
        bins = {'open water': np.isnan(ranges), '< 3 m': ranges < 3.0,
                '3-6 m': (ranges >= 3.0) & (ranges < 6.0), '>= 6 m': ranges >= 6.0}
    parts = [f'{name} {mask.mean():.0%} of the pixels / {error[mask].sum() / total:.0%}'
             for name, mask in bins.items() if mask.any()]
    coarse = float(np.sum(gaussian_filter(diff, (3.0, 3.0, 0.0)) ** 2) / total)
    bias = ', '.join(f'{v:+.1e}' for v in diff.mean(axis=(0, 1)))
    return (f'error by distance: {"; ".join(parts)}; left after a 3 px blur {coarse:.0%}; '
            f'mean bias RGB {bias}')


def _table(args, rows) -> None:
    height = args.width * 9 // 16
    water = args.water or 'thesis'
    print(f'\n| preset | s / frame ({args.width}x{height}, A-E + C/D ground truth) | of which A '
          f'/ E / B / C+D | PSNR of A vs {args.reference_seeds}x{args.reference_samples}-sample '
          f'reference | corrected for the reference\'s noise | far-field detail gain '
          f'({water} water, >= {args.far_m} m) | far-field detail error | PSNR of B, corrected '
          f'| F / G relative error (as exported) |')
    print('|---|---|---|---|---|---|---|---|---|')
    for spec, record, value, corrected, gain, error, uniform, volume in rows:
        print(f'| {spec} | {record["seconds"]:.1f} | {_stages(record)} | {value:.2f} dB | '
              f'{_db(corrected)} | {gain:.2f} | {error:.2f} | {_db(uniform)} | '
              f'{volume[0]:.3f} / {volume[1]:.3f} |')


def _timing_only(args, folder: Path, blend: Path) -> int:
    """``--reference-seeds 0``: seconds per frame and per image type, no quality."""
    height = args.width * 9 // 16
    lines = [f'| preset | s / frame ({args.width}x{height}, A-E + C/D ground truth) | of which '
             'A / E / B / C+D |', '|---|---|---|']
    for spec in args.presets:
        moving = f'_e{args.exposure_ms:g}_r{args.readout_ms:g}' \
            if args.exposure_ms or args.readout_ms else ''
        moving += f'_{args.port}' if args.port else ''
        record, _ = _render(_job(folder, blend, _folder_name(spec) + moving, args.width,
                                 args.view, preset_settings(spec, args.device),
                                 args.exposure_ms * 1e-3, args.readout_ms * 1e-3, args.port),
                            args.blender, reuse=args.reuse_presets)
        print(f'{spec}: {record["seconds"]:.1f} s ({_stages(record)})', flush=True)
        lines.append(f'| {spec} | {record["seconds"]:.1f} | {_stages(record)} |')
    print('\n' + '\n'.join(lines))
    return 0


def _stages(record: dict) -> str:
    """Format a frame's seconds per image type, ``A / E / B / C+D`` (``-``: none recorded)."""
    return ' / '.join(f'{v:.1f}' for v in record.get('stage_seconds', {}).values()) or '-'


def _db(value: float | None) -> str:
    return '-' if value is None else f'{value:.2f} dB'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--width', type=int, default=1280)
    parser.add_argument('--reference-samples', type=int, default=2048)
    parser.add_argument('--reference-seeds', type=int, default=2,
                        help='independent references (>= 2 measures their noise; '
                             '0: time the presets only)')
    parser.add_argument('--presets', nargs='+', default=['balanced', 'fast', 'thesis'])
    parser.add_argument('--view', default='pipeline')
    parser.add_argument('--exposure-ms', type=float, default=0.0,
                        help='with --reference-seeds 0: motion blur over this exposure (the '
                             'camera moving 0.5 m/s and turning 0.3 rad/s)')
    parser.add_argument('--readout-ms', type=float, default=0.0,
                        help='with --reference-seeds 0: a rolling shutter of this readout')
    parser.add_argument('--port', choices=('flat', 'dome'),
                        help='with --reference-seeds 0: the camera behind a housing port '
                             '(config/camera_port.py defaults)')
    parser.add_argument('--water', help='water preset (default: the demo scenario\'s, thesis); '
                                        'use a fresh --workdir per water')
    parser.add_argument('--far-m', type=float, default=3.0,
                        help='the far field of the detail measure: surfaces this far or more')
    parser.add_argument('--detail-sigma-px', type=float, default=4.0,
                        help='band-pass of the detail measure: image minus Gaussian blur')
    parser.add_argument('--reuse-presets', action='store_true',
                        help='reuse finished preset renders in --workdir (their recorded time)')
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
        if not DatasetLayout(folder / 'out').scene_blend.exists():
            scenario = ROOT / 'config' / 'demo.yaml'
            if args.water:                  # the demo scenario in another water preset
                import yaml
                doc = yaml.safe_load(scenario.read_text())
                doc['scene']['water'] = {'preset': args.water}
                scenario = folder / f'demo_{args.water}.yaml'
                scenario.write_text(yaml.safe_dump(doc))
            subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'scene',
                            str(scenario), '-o', str(folder / 'out')]
                           + (['--blender', args.blender] if args.blender else []), check=True)
        blend = DatasetLayout(folder / 'out').scene_blend
        print(f'scene built in {time.monotonic() - start:.1f} s', flush=True)
        if args.reference_seeds == 0:
            return _timing_only(args, folder, blend)
        references, uniform, volume, reference_job = [], [], [], None
        for seed in range(1, args.reference_seeds + 1):   # the presets render with seed 0
            name = f'reference_seed{seed}'
            job = _job(folder, blend, name, args.width, args.view,
                       {'preset': 'thesis', 'denoise': False, 'seed': seed,
                        'samples': args.reference_samples, 'device': args.device})
            record, out = _render(job, args.blender, reuse=True)
            references.append(encoded(_raw(out)))
            uniform.append(encoded(_raw(out, 'B')))
            volume.append(_volume_passes(out))
            reference_job = reference_job or (job, out)
            print(f'reference seed {seed} ({args.reference_samples} samples, no denoising): '
                  f'{record["seconds"]:.1f} s', flush=True)
        refs, uniform_refs = ReferenceSet(references), ReferenceSet(uniform)
        volume_refs = [ReferenceSet([v[k] for v in volume]) for k in range(2)]
        if refs.pair_mse is not None:
            print(f'one reference vs another: {psnr_db(refs.pair_mse):.2f} dB; noise left in '
                  f'their mean: {psnr_db(refs.noise_mse):.2f} dB', flush=True)
        ranges = surface_ranges(reference_job[1], reference_job[0])
        with np.errstate(invalid='ignore'):
            far = ranges >= args.far_m          # the hazed far field; NaN (no surface): no
        reference_details = [band_pass(r, args.detail_sigma_px) for r in references]
        details = ReferenceSet(reference_details, mask=far)
        print(f'far field (surface >= {args.far_m} m away): {far.mean():.1%} of the pixels',
              flush=True)
        if len(references) >= 3:            # the detail measure's own spread
            gains = [ReferenceSet([r for j, r in enumerate(reference_details) if j != k],
                                  mask=far).gain(reference_details[k])
                     for k in range(len(reference_details))]
            print('far-field detail gain of each reference against the others (1 on average; '
                  'the spread is the measure\'s uncertainty): '
                  + ', '.join(f'{g:.2f}' for g in gains), flush=True)
        rows, images = [], {}
        for spec in args.presets:           # NAME[:SAMPLES][,KEY=VALUE...]
            record, out = _render(_job(folder, blend, _folder_name(spec), args.width,
                                       args.view, preset_settings(spec, args.device)),
                                  args.blender, reuse=args.reuse_presets)
            image = images[spec] = encoded(_raw(out))
            detail = band_pass(image, args.detail_sigma_px)
            rows.append((spec, record, *refs.psnr_db(image), details.gain(detail),
                         details.relative_error(detail),
                         uniform_refs.psnr_db(encoded(_raw(out, 'B')))[-1],
                         [r.relative_error(v) for r, v in zip(volume_refs,
                                                              _volume_passes(out))]))
            print(f'{spec}: {record["seconds"]:.1f} s, {rows[-1][2]:.2f} dB'
                  + (f', corrected {rows[-1][3]:.2f} dB' if rows[-1][3] else '')
                  + f', far-field detail gain {rows[-1][4]:.2f}', flush=True)
            if len(references) >= 2:
                print(f'  {error_split(image, references, ranges)}', flush=True)
        if 'thesis' in images and len(references) >= 2:
            for spec, image in images.items():
                if spec != 'thesis':
                    diff, sigma = refs.difference_db(image, images['thesis'])
                    print(f'{spec} vs thesis: {diff:+.2f} dB, 1 sigma {sigma:.2f} dB (what the '
                          'references\' noise leaves in the difference)', flush=True)
    _table(args, rows)
    return 0


if __name__ == '__main__':
    sys.exit(main())

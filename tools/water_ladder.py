#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The water ladder: the bundled survey under each water, COLMAP on its A images.

    python tools/water_ladder.py ROOT [--waters clear,thesis,snowfall,coastal,turbid,murky]
        [--resolution 640 360] [--preset fast] [--seeds 3] [--plot PNG] [--rescore]

For each water, ``ROOT/<water>/`` is generated from config/survey.yaml at the given
resolution (``scene.water.preset``, or ``scene.conditions`` for murky, snowfall and
blizzard: their water and marine snow) with ``uw-dataset generate --preset P`` (a rerun
resumes every render where it stopped), then reconstructed from its A images
(``uw-dataset reconstruct --images A --seed N``, the A defaults) for each seed. Prints the
markdown table of docs/benchmarking.md ("The water ladder"), writes ``ROOT/ladder.json``
(every record) and, with ``--plot``, a figure of camera ATE and registered frames per
water. Each water's row is kept in ``ROOT/<water>.ladder.json`` once scored: a later run
with the same resolution, preset and seeds takes it from there instead of reconstructing
again (``--rescore`` does), so rungs rendered in separate runs tabulate and plot together.
Rendering takes about 30 min a water at 640x360 on a 2-core machine.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

import yaml

from uw_dataset.pipeline.estimate import done_records
from uw_dataset.pipeline.layout import DatasetLayout

ROOT = Path(__file__).resolve().parents[1]
CONDITIONS = ('murky', 'snowfall', 'blizzard')        # scene.conditions, not a water preset
# in the order of the water's density (snowfall: thesis water and snow; murky: turbid and snow)
WATERS = ('clear', 'thesis', 'snowfall', 'coastal', 'turbid', 'murky')


def ladder_scenario(water: str, resolution: list[int]) -> dict[str, Any]:
    """Return the survey under ``water`` with its camera at ``resolution``."""
    doc = yaml.safe_load((ROOT / 'config' / 'survey.yaml').read_text())
    doc['sensors']['cameras'][0]['resolution'] = list(resolution)
    if water in CONDITIONS:
        doc['scene']['conditions'] = water
    else:
        doc['scene']['water'] = {'preset': water}
    return doc


def _render(out: Path, water: str, resolution: list[int], preset: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    scenario = out.parent / f'{water}.yaml'
    scenario.write_text(yaml.safe_dump(ladder_scenario(water, resolution), sort_keys=False))
    subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'generate',
                    str(scenario), '-o', str(out), '--preset', preset], check=True)


def render_seconds(out: Path) -> tuple[float, float] | None:
    """Median seconds a frame of the A images and of all images took (the worker's records)."""
    done = done_records(DatasetLayout(out))
    if not done:
        return None
    return (statistics.median(r.stage_seconds.get('A_F_G', 0.0) for r in done),
            statistics.median(r.seconds for r in done))


def _reconstruct(out: Path, seed: int) -> dict[str, Any]:
    subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'reconstruct', str(out),
                    '--images', 'A', '--seed', str(seed)], check=True)
    path = DatasetLayout(out).reconstruction('cam0_A').with_suffix('.json')
    record: dict[str, Any] = json.loads(path.read_text())
    return record


def _cells(records: list[dict[str, Any]]) -> list[str]:
    def each(fmt: Any) -> str:
        return ', '.join(fmt(r) for r in records)
    cells = [each(lambda r: f'{r["registered"]}/{r["images"]}')]
    if not all('camera_ate' in r for r in records):
        return cells + ['–'] * 4
    return cells + [each(lambda r: f'{100 * r["camera_ate"]["rmse_of_extent"]:.2f} %'),
                    each(lambda r: f'{r["rotation_error_deg"]["median"]:.2f}°'),
                    each(lambda r: str(r['points'])),
                    each(lambda r: f'{100 * _mesh_median_m(r):.1f} cm')]


def _mesh_median_m(record: dict[str, Any]) -> float:
    return float((record.get('surface') or {}).get('point_to_mesh_median_m', float('nan')))


def table(rows: dict[str, dict[str, Any]]) -> str:
    """Return the markdown table of the ladder (one row a water, each seed in a cell)."""
    lines = ['| water | registered | camera ATE (% of the extent) | rotation (median) | points '
             '| point-to-mesh median | render s/frame: A (all images) |',
             '|---|---|---|---|---|---|---|']
    for water, row in rows.items():
        seconds = row['render_s']
        timing = f'{seconds[0]:.1f} ({seconds[1]:.1f})' if seconds else '–'
        lines.append('| ' + ' | '.join([water, *_cells(row['records']), timing]) + ' |')
    return '\n'.join(lines) + '\n'


def plot(rows: dict[str, dict[str, Any]], path: Path) -> None:
    """Draw camera ATE (median over the seeds, log scale) and registered share per water."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    waters = list(rows)
    ate = [statistics.median(100 * r['camera_ate']['rmse_of_extent'] if 'camera_ate' in r
                             else float('nan') for r in rows[w]['records']) for w in waters]
    registered = [statistics.median(r['registered'] / max(r['images'], 1)
                                    for r in rows[w]['records']) for w in waters]
    fig, left = plt.subplots(figsize=(7, 3.5))
    left.semilogy(waters, ate, 'o-', color='tab:red')
    left.axhline(1.0, color='tab:red', linestyle=':', linewidth=1)
    left.set_ylabel('camera ATE, % of the extent', color='tab:red')
    right = left.twinx()
    right.bar(waters, registered, alpha=0.25, color='tab:blue')
    right.set_ylim(0, 1.05)
    right.set_ylabel('frames registered', color='tab:blue')
    left.set_title('COLMAP on the A images of the survey, by water')
    left.set_zorder(right.get_zorder() + 1)           # the line in front of the bars
    left.patch.set_visible(False)
    left.text(0.0, 1.0, ' 1 %: the bound in clear water', color='tab:red', fontsize=8,
              va='bottom', transform=left.get_yaxis_transform())
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def rung(root: Path, water: str, settings: dict[str, Any], rescore: bool = False
         ) -> dict[str, Any]:
    """Return a water's row: kept from an earlier run with ``settings``, else made and kept."""
    kept = root / f'{water}.ladder.json'
    if kept.is_file() and not rescore:
        row: dict[str, Any] = json.loads(kept.read_text())
        if row.get('settings') == settings:
            return row
    out = root / water
    _render(out, water, settings['resolution'], settings['preset'])
    row = {'settings': settings, 'render_s': render_seconds(out),
           'records': [_reconstruct(out, seed) for seed in range(settings['seeds'])]}
    kept.write_text(json.dumps(row, indent=1))
    return row


def main() -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('root', type=Path)
    parser.add_argument('--waters', default=','.join(WATERS))
    parser.add_argument('--resolution', type=int, nargs=2, default=[640, 360])
    parser.add_argument('--preset', default='fast')
    parser.add_argument('--seeds', type=int, default=3)
    parser.add_argument('--plot', type=Path)
    parser.add_argument('--rescore', action='store_true',
                        help='reconstruct again even where a row is kept')
    args = parser.parse_args()
    settings = {'resolution': list(args.resolution), 'preset': args.preset, 'seeds': args.seeds}
    rows: dict[str, dict[str, Any]] = {}
    for water in args.waters.split(','):
        rows[water] = rung(args.root, water, settings, args.rescore)
        print(f'{water}: {", ".join(_cells(rows[water]["records"]))}', flush=True)
    (args.root / 'ladder.json').write_text(json.dumps(rows, indent=1))
    sys.stdout.write(table(rows))
    if args.plot:
        plot(rows, args.plot)
    return 0


if __name__ == '__main__':
    sys.exit(main())

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark the ROS 2 node suite (``uw-dataset live``) against the offline CLI.

    python tools/bench_live.py [--scenario config/demo.yaml] [--paced-s 60]
                               [--short-s 20] [--workdir /tmp/bench_live]

1. offline ``simulate`` + ``bag`` of the scenario (the reference);
2. the six nodes in lockstep as fast as possible: wall time, real-time factor,
   and lost messages (per topic of the offline bag: offline count - live count);
3. the same in lockstep on the scenario cut to ``--short-s`` seconds: the steady rate
   is the slope between the two runs (simulated seconds per wall second), the fixed
   cost their wall time not explained by it (0 skips this case);
4. the scenario cut to ``--paced-s`` seconds at real_time_factor 1: lost
   messages and the vehicle's lateness behind the wall clock (median, p99, max);
5. each node's CPU time in every case (from its log: forked nodes do not count what
   ``uw-dataset live`` imported for them before the fork), and the CPU of the whole
   command with every node, which other load on the machine skews far less than the
   wall times.

Wall times include starting the six node processes.
Needs rclpy (pip install -e '.[ros]').
"""
from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

from uw_dataset.pipeline.layout import DatasetLayout

ROOT = Path(__file__).resolve().parents[1]


def _counts(bag: Path) -> dict[str, int]:
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return {t['topic_metadata']['name']: t['message_count']
            for t in info['topics_with_message_count']}


def _run(args: list[str], env: dict) -> tuple[float, str, float]:
    """(wall s, stderr, CPU s of the command and every process it waited for)."""
    start = time.monotonic()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', *args],
                          capture_output=True, text=True, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f'{" ".join(args)}: exit {done.returncode}: {done.stderr[-2000:]}')
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return time.monotonic() - start, done.stderr, cpu


def _cpu_s(logs: Path) -> dict[str, float]:
    """Each node's CPU time (user + system) from the last line its log has of it."""
    out = {}
    for log in sorted(logs.glob('*.log')):
        found = re.findall(r'cpu time: ([\d.]+) s user, ([\d.]+) s system', log.read_text())
        if found:
            out[log.stem] = float(found[-1][0]) + float(found[-1][1])
    return out


def _lost(offline: dict[str, int], live: dict[str, int]) -> int:
    return sum(abs(n - live.get(topic, 0)) for topic, n in offline.items())


def _case(name: str, scenario: Path, work: Path, rtf: float, env: dict) -> dict:
    out = work / name
    _run(['-q', 'simulate', str(scenario), '-o', str(out / 'offline')], env)
    _run(['-q', 'bag', str(out / 'offline')], env)
    _, err, total_cpu = _run(['live', str(scenario), '-o', str(out / 'live'),
                              '--real-time-factor', str(rtf)], env)
    line = next(x for x in err.splitlines() if x.startswith('live: '))
    sim_s = float(re.search(r'live: ([\d.]+) s simulated', line)[1])
    suite_s = float(re.search(r'in ([\d.]+) s wall', line)[1])
    vehicle_log = (out / 'live' / 'logs' / 'vehicle_simulator.log').read_text()
    late = re.search(r'median ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms', vehicle_log)
    ran = re.search(r'simulated in ([\d.]+) s \(([\d.]+)x real time\)', vehicle_log)
    return {'case': name, 'rtf_asked': rtf, 'sim_s': sim_s, 'wall_s': suite_s,
            'rtf': sim_s / suite_s, 'run_s': float(ran[1]), 'run_rtf': float(ran[2]),
            'lost': _lost(_counts(DatasetLayout(out / 'offline').bag),
                          _counts(DatasetLayout(out / 'live').bag)),
            'lateness_ms': late.groups() if late else None, 'cpu_s': _cpu_s(out / 'live' / 'logs'),
            'total_cpu_s': total_cpu}


def _cut(scenario: Path, duration_s: float, work: Path) -> Path:
    """Write the scenario cut to ``duration_s`` (held at its last waypoint if it gets there)."""
    data = yaml.safe_load(scenario.read_text())
    data['sequence'].update({'duration_s': duration_s, 'end_at_last_waypoint': False})
    path = work / f'cut_{duration_s:g}s.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def main() -> int:
    """Run the benchmark and print one row per case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', type=Path, default=ROOT / 'config' / 'demo.yaml')
    parser.add_argument('--paced-s', type=float, default=60.0)
    parser.add_argument('--short-s', type=float, default=20.0)
    parser.add_argument('--workdir', type=Path, default=Path('/tmp/bench_live'))
    args = parser.parse_args()
    shutil.rmtree(args.workdir, ignore_errors=True)
    args.workdir.mkdir(parents=True)
    env = {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    env.setdefault('ROS_DOMAIN_ID', '91')
    rows = [_case('lockstep', args.scenario, args.workdir, 0.0, env)]
    if args.short_s:
        rows.append(_case('short', _cut(args.scenario, args.short_s, args.workdir), args.workdir,
                          0.0, env))
    rows.append(_case('paced', _cut(args.scenario, args.paced_s, args.workdir), args.workdir,
                      1.0, env))
    print(f'{"case":<9} {"rtf asked":>9} {"sim s":>7} {"suite s":>8} {"x rt":>6} '
          f'{"run s":>7} {"x rt":>6} {"lost":>5}  lateness median / p99 / max (ms)')
    for r in rows:
        late = ' / '.join(r['lateness_ms']) if r['lateness_ms'] else '-'
        print(f'{r["case"]:<9} {r["rtf_asked"]:>9g} {r["sim_s"]:>7.2f} {r["wall_s"]:>8.2f} '
              f'{r["rtf"]:>6.2f} {r["run_s"]:>7.2f} {r["run_rtf"]:>6.2f} {r["lost"]:>5}  {late}')
    print('suite s: the whole `uw-dataset live` (starting six processes included); run s: '
          'the vehicle from its first step to its last')
    if args.short_s:
        full, short = rows[0], rows[1]
        steady = (full['sim_s'] - short['sim_s']) / (full['wall_s'] - short['wall_s'])
        print(f'lockstep steady rate {steady:.1f}x real time, fixed cost '
              f'{short["wall_s"] - short["sim_s"] / steady:.2f} s (from the {short["sim_s"]:g} s '
              f'and {full["sim_s"]:g} s runs)')
    for r in rows:      # CPU seconds: what load on the machine does not change much
        cpu = r['cpu_s']
        print(f'{r["case"]} CPU s: ' + ', '.join(f'{k} {v:.2f}' for k, v in cpu.items())
              + f'; all nodes {sum(cpu.values()):.2f}; with `uw-dataset live` itself '
              f'{r["total_cpu_s"]:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

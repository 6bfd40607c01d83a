#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark the bag writer: throughput against a raw MCAP write, memory vs length.

A sequence of --minutes (default 10) with 1280x720 rgb8 images at 10 Hz and IMU
at 200 Hz is written twice, uncompressed, in fresh subprocesses:
  ours: message building (ros_messages) + rosbags CDR serialisation + BagWriter
        (rosbag2 layout, CRCs, metadata.yaml, atomic rename);
  raw:  mcap's Writer adding the same pre-serialised bytes (one image and one IMU
        payload, reused), the floor for writing these bytes with this library.
Images come from memory (a few random frames, cycled), so PNG decoding is not
measured. Then the same for 1 minute, to compare peak memory. Prints MB/s,
the ratio, and peak RSS of each run.

Usage: python tools/bench_bag.py [--minutes 10] [--short-minutes 1] [--dir /tmp]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

WIDTH, HEIGHT, CAM_HZ, IMU_HZ = 1280, 720, 10, 200


def _run(mode: str, minutes: float, folder: Path) -> dict:
    from uw_dataset.io.bag import messages as rm
    from uw_dataset.io.bag.writer import BagWriter

    f = rm.RosbagsFactory()
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8) for _ in range(4)]
    n_imu = int(minutes * 60 * IMU_HZ)
    step = IMU_HZ // CAM_HZ
    cov = np.zeros(9)
    path = folder / f'{mode}_{minutes:g}'
    t0 = time.perf_counter()
    total = 0
    if mode == 'ours':
        with BagWriter(path, f.typestore, compression='none') as bag:
            bag.add_topic('/imu0', 'sensor_msgs/msg/Imu')
            bag.add_topic('/cam0/image_raw', 'sensor_msgs/msg/Image')
            for k in range(n_imu):
                stamp = k * 5_000_000
                msg = rm.imu_msg(f, stamp, 'imu0', np.ones(3), np.ones(3), cov, cov)
                bag.write('/imu0', stamp, msg)
                if k % step == 0:
                    img = rm.image_msg(f, stamp, 'cam0_optical', frames[(k // step) % 4])
                    bag.write('/cam0/image_raw', stamp, img)
                    total += WIDTH * HEIGHT * 3
    else:
        from mcap.writer import CompressionType, Writer
        imu_msg = rm.imu_msg(f, 0, 'imu0', np.ones(3), np.ones(3), cov, cov)
        imu_bytes = bytes(f.serialize(imu_msg))
        img_bytes = bytes(f.serialize(rm.image_msg(f, 0, 'cam0_optical', frames[0])))
        path.mkdir()
        with open(path / 'raw.mcap', 'wb') as stream:
            writer = Writer(stream, compression=CompressionType.NONE,
                            chunk_size=4 * 1024 * 1024)
            writer.start(profile='ros2', library='bench')
            s1 = writer.register_schema('sensor_msgs/msg/Imu', 'ros2msg', b'')
            s2 = writer.register_schema('sensor_msgs/msg/Image', 'ros2msg', b'')
            c1 = writer.register_channel('/imu0', 'cdr', s1)
            c2 = writer.register_channel('/cam0/image_raw', 'cdr', s2)
            for k in range(n_imu):
                stamp = k * 5_000_000
                writer.add_message(c1, stamp, imu_bytes, stamp)
                if k % step == 0:
                    writer.add_message(c2, stamp, img_bytes, stamp)
                    total += WIDTH * HEIGHT * 3
            writer.finish()
            stream.flush()
            os.fsync(stream.fileno())
    seconds = time.perf_counter() - t0
    size = sum(p.stat().st_size for p in path.rglob('*') if p.is_file())
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    import shutil
    shutil.rmtree(path)
    return {'mode': mode, 'minutes': minutes, 'seconds': seconds, 'bytes': size,
            'mb_s': size / 1e6 / seconds, 'peak_rss_mib': rss}


def main() -> int:
    """Run the four measurements in subprocesses and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--short-minutes', type=float, default=1.0)
    parser.add_argument('--dir', type=Path, default=Path(tempfile.gettempdir()))
    parser.add_argument('--child', nargs=2, metavar=('MODE', 'MINUTES'), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
            print(json.dumps(_run(args.child[0], float(args.child[1]), Path(tmp))))
        return 0
    results = []
    for minutes in (args.short_minutes, args.minutes):
        for mode in ('raw', 'ours'):
            proc = subprocess.run([sys.executable, __file__, '--dir', str(args.dir), '--child',
                                   mode, str(minutes)], capture_output=True, text=True,
                                  check=True)
            results.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    print('| run | minutes | MB written | seconds | MB/s | peak RSS MiB |')
    print('|---|---|---|---|---|---|')
    for r in results:
        print(f'| {r["mode"]} | {r["minutes"]:g} | {r["bytes"] / 1e6:.0f} | '
              f'{r["seconds"]:.1f} | {r["mb_s"]:.0f} | {r["peak_rss_mib"]:.0f} |')
    by = {(r['mode'], r['minutes']): r for r in results}
    ratio = by[('ours', args.minutes)]['mb_s'] / by[('raw', args.minutes)]['mb_s']
    growth = by[('ours', args.minutes)]['peak_rss_mib'] / by[('ours', args.short_minutes)][
        'peak_rss_mib'] - 1.0
    print(f'throughput ours / raw ({args.minutes:g} min): {ratio:.1%}')
    print(f'peak memory {args.minutes:g} min vs {args.short_minutes:g} min: {growth:+.1%}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

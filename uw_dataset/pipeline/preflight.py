# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Pre-flight checks: what a run will write and hold, against what the machine has.

Before ``simulate``, ``generate`` or ``render`` start, the run's size is estimated from
the scenario alone (no simulation) and compared with the free disk under OUT and the
available memory; a run that cannot fit is refused with one line (what, how much, how
much is free) unless ``--force``. The estimates are upper bounds made of per-sample
costs measured on our own outputs (docs/reliability.md):

* simulation: 700 bytes of files and 2 kB of memory per simulation step and vehicle
  (trajectory.csv, the ground truth, TUM and thesis copies; the state arrays), 520
  bytes per IMU sample, 300 per pressure sample and per camera frame's rows, plus
  150 MB of memory for the interpreter and libraries;
* rendering: 110 bytes per pixel of every frame for the worker's images and ground
  truth (the balanced preset's float passes are the most), 160 with the bag and the
  reconstruction of ``generate`` (the EuRoC and thesis image folders are hard links).
"""
from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path
from typing import Any

from uw_dataset.errors import OutputError

__all__ = ['Estimate', 'estimate_simulation', 'estimate_render', 'check_fits',
           'available_memory_bytes']

SIM_STEP_DISK_B = 700
SIM_STEP_MEMORY_B = 2000
IMU_SAMPLE_DISK_B = 520
ROW_DISK_B = 300
BASE_MEMORY_B = 150 * 2 ** 20
RENDER_PIXEL_DISK_B = 110
GENERATE_PIXEL_DISK_B = 160


@dataclasses.dataclass
class Estimate:
    """What a run writes and holds at most; ``what`` says how it was counted."""

    disk_bytes: float
    memory_bytes: float
    what: str

    def __add__(self, other: 'Estimate') -> 'Estimate':
        return Estimate(self.disk_bytes + other.disk_bytes,
                        max(self.memory_bytes, other.memory_bytes),
                        f'{self.what}; {other.what}')


def _size(value: float) -> str:
    for unit, scale in (('TB', 1e12), ('GB', 1e9), ('MB', 1e6)):
        if value >= scale:
            return f'{value / scale:.1f} {unit}'
    return f'{value / 1e3:.0f} kB'


def estimate_simulation(scenario: Any) -> Estimate:
    """Upper bound of the files and memory of simulating ``scenario``."""
    duration = float(scenario.sequence.duration_s)
    steps = duration * scenario.rates.sim_hz
    disk = memory = 0.0
    for vehicle in scenario.vehicles:
        sensors = vehicle.sensors
        disk += steps * SIM_STEP_DISK_B
        memory += steps * SIM_STEP_MEMORY_B
        disk += sum(duration * imu.rate_hz for imu in sensors.imus) * IMU_SAMPLE_DISK_B
        disk += sum(duration * p.rate_hz for p in sensors.pressures) * ROW_DISK_B
        disk += sum(duration * c.rate_hz for c in sensors.cameras) * ROW_DISK_B
    return Estimate(disk, memory + BASE_MEMORY_B,
                    f'{duration:g} s x {scenario.rates.sim_hz} Hz x '
                    f'{len(scenario.vehicles)} vehicle(s)')


def estimate_render(scenario: Any, *, export: bool) -> Estimate:
    """Upper bound of the files of rendering every camera frame (``export``: generate's)."""
    duration = float(scenario.sequence.duration_s)
    pixels = frames = 0.0
    for vehicle in scenario.vehicles:
        for camera in vehicle.sensors.cameras:
            count = duration * camera.rate_hz + 1
            frames += count
            pixels += count * camera.resolution[0] * camera.resolution[1]
    per_pixel = GENERATE_PIXEL_DISK_B if export else RENDER_PIXEL_DISK_B
    return Estimate(pixels * per_pixel, 0.0, f'{frames:.0f} frames, {pixels / 1e6:.3g} Mpx')


def available_memory_bytes() -> float:
    """Return the available memory: /proc/meminfo's MemAvailable (Linux), else all of it."""
    try:
        for line in Path('/proc/meminfo').read_text().splitlines():
            if line.startswith('MemAvailable:'):
                return float(line.split()[1]) * 1024
    except OSError:
        pass
    return float(os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES'))


def _free_disk_bytes(out: Path) -> float:
    """Free space under OUT, counting what OUT holds already (a rerun keeps or replaces it)."""
    probe = Path(out).absolute()
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    held = 0
    if Path(out).is_dir():
        for folder, _, names in os.walk(out):
            for name in names:
                try:
                    held += os.lstat(os.path.join(folder, name)).st_size
                except OSError:
                    pass
    return float(shutil.disk_usage(probe).free + held)


def check_fits(estimate: Estimate, out: Path, command: str, *, force: bool) -> None:
    """Refuse (OutputError, one line) a run that does not fit the disk or memory."""
    if force:
        return
    free = _free_disk_bytes(out)
    if estimate.disk_bytes > free:
        raise OutputError(f'{command}: needs up to {_size(estimate.disk_bytes)} under {out} '
                          f'({estimate.what}), {_size(free)} free; --force runs it anyway')
    memory = available_memory_bytes()
    if estimate.memory_bytes > memory:
        raise OutputError(f'{command}: needs up to {_size(estimate.memory_bytes)} of memory '
                          f'({estimate.what}), {_size(memory)} available; --force runs it '
                          'anyway')

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Kill ``uw-dataset render`` five times at random moments; the result equals an uninterrupted run.

With the default preset (guided OpenImageDenoise, light tree, adaptive sampling):
once the render timings Blender writes into every file are zeroed
(render/metadata.py), reruns give identical bytes (see render/presets.py).
"""
from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from helpers import scenario
from test_render_worker import BUILD_SCENE
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')


def _files(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob('*')) if p.is_file() and 'render/job.json' not in str(p)
            and not p.name.endswith('.done.json')}


def test_killed_renders_resume_to_the_same_output(tmp_path):
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.9,
                  extra={'sensors': {'cameras': [{'resolution': [64, 36]}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    outs = {}
    for name in ('straight', 'killed'):
        outs[name] = tmp_path / name
        assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(outs[name])]) == 0
    cmd = ['-q', 'render', str(outs['killed']), '--scene-blend', str(tmp_path / 'scene.blend'),
           '--preset', 'balanced', '--samples', '4']
    assert main(['-q', 'render', str(outs['straight']), *cmd[3:]]) == 0
    rng = np.random.default_rng(4)
    for _ in range(5):
        proc = subprocess.Popen([sys.executable, '-m', 'uw_dataset.cli.main', *cmd],
                                start_new_session=True)
        time.sleep(float(rng.uniform(0.5, 4.0)))
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        # never a truncated file under a final name: every final file is complete (a
        # killed writer's hidden .<name>.tmp-<host>-<pid> file may be, and is never used)
        for array in (outs['killed'] / 'render' / 'worker').rglob('*.npy'):
            if not array.name.startswith('.'):
                np.load(array)
    assert main(cmd) == 0
    straight, killed = _files(outs['straight']), _files(outs['killed'])
    assert sorted(straight) == sorted(killed)
    assert not [k for k in killed if '.tmp' in k]
    different = [k for k in straight if straight[k] != killed[k]]
    kinds = sorted({k.rsplit('.', 1)[-1] + ':' + k.split('/')[1] for k in different})
    assert different == [], kinds
    shutil.rmtree(tmp_path / 'straight')


def test_shards_in_separate_processes_give_the_serial_output(tmp_path):
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.5,
                  extra={'sensors': {'cameras': [{'resolution': [64, 36]}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    outs = {name: tmp_path / name for name in ('serial', 'sharded')}
    for out in outs.values():
        assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(out)]) == 0
    opts = ['--scene-blend', str(tmp_path / 'scene.blend'), '--samples', '2']
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    procs = [subprocess.Popen([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'render',
                               str(outs['sharded']), *opts, '--shard', f'{k}/3'])
             for k in range(3)]                     # three tasks of a job array, at once
    assert [p.wait() for p in procs] == [0, 0, 0]
    serial, sharded = _files(outs['serial']), _files(outs['sharded'])
    serial = {k: v for k, v in serial.items() if 'job.shard' not in k and 'lock' not in k}
    sharded = {k: v for k, v in sharded.items() if 'job.shard' not in k and 'lock' not in k}
    assert sorted(serial) == sorted(sharded)
    assert [k for k in serial if serial[k] != sharded[k]] == []
    for bad in ('3/3', '1', 'a/b', '-1/2'):
        assert main(['-q', 'render', str(outs['serial']), *opts, f'--shard={bad}']) == 2

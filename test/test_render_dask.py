# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Rendering on a Dask cluster (issue 7): same output as serial, survives a dead worker."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from helpers import scenario
from test_render_resume import _files
from test_render_worker import BUILD_SCENE
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
pytest.importorskip('distributed', reason='dask.distributed not installed')

_BOOKKEEPING = ('job.', 'lock', 'manifest.json', 'attempts.log')


def _outputs(root):
    return {k: v for k, v in _files(root).items() if not any(b in k for b in _BOOKKEEPING)}


def _setup(tmp_path, names, resolution=(64, 36), duration_s=0.5):
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=duration_s,
                  extra={'sensors': {'cameras': [{'resolution': list(resolution)}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    outs = {name: tmp_path / name for name in names}
    for out in outs.values():
        assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(out)]) == 0
    return outs, ['--scene-blend', str(tmp_path / 'scene.blend'), '--samples', '2']


def test_two_local_workers_give_the_serial_output(tmp_path):
    outs, opts = _setup(tmp_path, ('serial', 'dask'))
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    assert main(['-q', 'render', str(outs['dask']), *opts, '--workers', '2']) == 0
    serial, dask = _outputs(outs['serial']), _outputs(outs['dask'])
    assert sorted(serial) == sorted(dask)
    assert [k for k in serial if serial[k] != dask[k]] == []
    manifest = json.loads((outs['dask'] / 'render' / 'manifest.json').read_text())
    assert manifest['frames_rendered'] == 6 == len(manifest['frames'])
    assert sum(w['frames'] for w in manifest['workers'].values()) == 6
    assert all(f['attempts'] == 1 and f['seconds'] > 0 for f in manifest['frames'].values())
    assert manifest['frames_per_hour'] > 0


def _serve_children(pid: int) -> list[int]:
    found = subprocess.run(['pgrep', '-P', str(pid), '-f', 'worker --serve'],
                           capture_output=True, text=True).stdout.split()
    return [int(p) for p in found]


def test_a_render_process_killed_mid_frame_is_rerun_elsewhere(tmp_path):
    outs, opts = _setup(tmp_path, ('serial', 'dask'), resolution=(160, 90), duration_s=0.9)
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    proc = subprocess.Popen([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'render',
                             str(outs['dask']), *opts, '--workers', '2'])
    log = outs['dask'] / 'render' / 'attempts.log'
    killed = None
    deadline = time.monotonic() + 120
    while killed is None and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
        if not log.exists():
            continue
        entries = [json.loads(line) for line in log.read_text().splitlines() if line]
        done = {p.name.split('.')[0] for p in (outs['dask'] / 'render' / 'worker').rglob(
            '*.done.json')}
        for entry in entries[1:]:          # a frame in flight (not the first: warm-up)
            children = _serve_children(entry['pid'])
            if children and len(done) < 9:
                time.sleep(0.3)
                os.kill(children[0], signal.SIGKILL)
                killed = entry
                break
    assert killed is not None, 'no frame in flight to interrupt'
    assert proc.wait(timeout=300) == 0
    serial, dask = _outputs(outs['serial']), _outputs(outs['dask'])
    assert sorted(serial) == sorted(dask)                      # no frame missing or extra
    assert [k for k in serial if serial[k] != dask[k]] == []
    assert not [k for k in _files(outs['dask']) if '.tmp' in k]
    manifest = json.loads((outs['dask'] / 'render' / 'manifest.json').read_text())
    assert manifest['frames_rendered'] == 10
    assert manifest['reruns'] >= 1                             # the interrupted frame
    assert any(f['attempts'] > 1 for f in manifest['frames'].values())


class _InodeWatch(threading.Thread):
    """Record every inode seen under each final name: two means written twice."""

    def __init__(self, folder):
        super().__init__(daemon=True)
        self.folder, self.seen, self.stop = folder, {}, threading.Event()

    def run(self):
        while not self.stop.is_set():
            for path in self.folder.rglob('*'):
                if path.name.startswith('.'):
                    continue                         # temporary names and locks
                try:
                    self.seen.setdefault(path.name, set()).add(path.stat().st_ino)
                except FileNotFoundError:
                    pass
            time.sleep(0.02)


def test_a_dask_worker_killed_mid_frame_loses_nothing_and_writes_nothing_twice(tmp_path):
    outs, opts = _setup(tmp_path, ('serial', 'dask'), resolution=(160, 90), duration_s=0.9)
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    render = outs['dask'] / 'render'
    proc = subprocess.Popen([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'render',
                             str(outs['dask']), *opts, '--workers', '2'])
    watch = _InodeWatch(render / 'worker')
    watch.start()
    killed = orphan = None
    deadline = time.monotonic() + 120
    while killed is None and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
        if not (render / 'attempts.log').exists():
            continue
        entries = [json.loads(line) for line in (render / 'attempts.log').read_text()
                   .splitlines() if line]
        latest = {e['pid']: e for e in entries}              # per Dask worker process
        frames = json.loads((render / 'job.json').read_text())['frames']
        for pid, entry in latest.items():
            frame = frames[entry['index']]
            record = render / 'worker' / frame['camera'] / f'{frame["stamp_ns"]}.done.json'
            children = _serve_children(pid)
            warm = sum(e['pid'] == pid for e in entries) > 1   # scene loaded, frame running
            if children and warm and not record.exists():
                time.sleep(0.3)
                # the worst case, made certain: the Dask worker dies, and its orphaned render
                # process (paused) is still mid-frame when the retried task starts elsewhere
                os.kill(children[0], signal.SIGSTOP)
                os.kill(pid, signal.SIGKILL)                  # the Dask worker, not Blender
                killed, orphan = entry, children[0]
                break
    assert killed is not None, 'no frame in flight to interrupt'
    while time.monotonic() < deadline and proc.poll() is None and sum(
            json.loads(line)['index'] == killed['index']
            for line in (render / 'attempts.log').read_text().splitlines() if line) < 2:
        time.sleep(0.05)
    time.sleep(2.0)                                   # the retry is under way
    os.kill(orphan, signal.SIGCONT)
    assert proc.wait(timeout=300) == 0
    watch.stop.set()
    watch.join()
    twice = {name: inodes for name, inodes in watch.seen.items() if len(inodes) > 1}
    assert twice == {}, f'final names written more than once: {sorted(twice)}'
    serial, dask = _outputs(outs['serial']), _outputs(outs['dask'])
    assert sorted(serial) == sorted(dask)                      # no frame missing or extra
    assert [k for k in serial if serial[k] != dask[k]] == []
    assert not [p for p in (render / 'worker').rglob('.*')]  # no temporaries, no locks left
    manifest = json.loads((render / 'manifest.json').read_text())
    assert manifest['frames_rendered'] == 10 == len(manifest['frames'])
    frame = json.loads((render / 'job.json').read_text())['frames'][killed['index']]
    entry = manifest['frames'][f'{frame["camera"]}/{frame["stamp_ns"]}']
    assert entry['attempts'] >= 2 and killed['worker'] in entry['attempted_by']
    assert entry['worker'] == killed['worker']      # the orphan finished it; the retry skipped
    for _ in range(100):                             # and the orphan went away after it
        if not os.path.exists(f'/proc/{orphan}') or \
                open(f'/proc/{orphan}/stat').read().split()[2] == 'Z':
            break
        time.sleep(0.1)
    else:
        pytest.fail(f'orphaned render process {orphan} still running')


def test_cluster_options_fail_with_one_line(tmp_path, capsys):
    outs, opts = _setup(tmp_path, ('out',))
    out = str(outs['out'])
    assert main(['render', out, *opts, '--scheduler', 'tcp://127.0.0.1:9']) == 2
    assert 'cannot reach the Dask scheduler' in capsys.readouterr().err
    (tmp_path / 'slurm.yaml').write_text('queue: gpu\n')
    with pytest.MonkeyPatch.context() as patch:
        patch.setitem(sys.modules, 'dask_jobqueue', None)      # as if not installed
        assert main(['render', out, *opts, '--slurm', str(tmp_path / 'slurm.yaml')]) == 2
    assert 'needs dask-jobqueue' in capsys.readouterr().err
    assert main(['render', out, *opts, '--workers', '0']) == 2
    assert '--workers: must be >= 1' in capsys.readouterr().err


def test_dry_run_estimates_from_a_measured_frame(tmp_path, capsys):
    outs, opts = _setup(tmp_path, ('out',))
    assert main(['render', str(outs['out']), *opts, '--dry-run', '--workers', '3']) == 0
    line = capsys.readouterr().out
    assert '5 of 6 frames to render' in line and '/ 3 worker(s)' in line, line
    assert len(list((outs['out'] / 'render' / 'worker').rglob('*.done.json'))) == 1


_FAKE_SBATCH = """#!/bin/sh
# stands in for SLURM's sbatch: keeps a copy of the job script (as sbatch does: the caller
# deletes its file at once) and runs it here, in its own session
job="%(dir)s/job-$$.sh"
cp "$1" "$job"
setsid sh "$job" > "$job.log" 2>&1 < /dev/null &
echo $! >> "%(jobs)s"
echo "Submitted batch job $!"
"""
_FAKE_SCANCEL = """#!/bin/sh
kill -TERM -- "-$1" 2>/dev/null || kill -TERM "$1" 2>/dev/null
exit 0
"""


def test_the_example_slurm_config_makes_a_gpu_job_script():
    jobqueue = pytest.importorskip('dask_jobqueue', reason='dask-jobqueue not installed')
    import yaml
    options = yaml.safe_load(
        (ROOT / 'config' / 'cluster' / 'slurm.example.yaml').read_text())
    options.pop('workers')
    cluster = jobqueue.SLURMCluster(**options)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert '#SBATCH --gres=gpu:1' in script and '#SBATCH -p gpu' in script
    assert '#SBATCH -A my_project' in script and 'source /path/to/venv/bin/activate' in script


def test_slurm_renders_through_dask_jobqueue_job_scripts(tmp_path, monkeypatch):
    """--slurm end to end with sbatch/scancel replaced by local stand-ins (no SLURM here)."""
    pytest.importorskip('dask_jobqueue', reason='dask-jobqueue not installed')
    outs, opts = _setup(tmp_path, ('serial', 'slurm'))
    assert main(['-q', 'render', str(outs['serial']), *opts]) == 0
    bin_dir, jobs = tmp_path / 'bin', tmp_path / 'jobs.txt'
    bin_dir.mkdir()
    sbatch = _FAKE_SBATCH % {'jobs': jobs, 'dir': bin_dir}
    for name, text in (('sbatch', sbatch), ('scancel', _FAKE_SCANCEL)):
        (bin_dir / name).write_text(text)
        (bin_dir / name).chmod(0o755)
    monkeypatch.setenv('PATH', f'{bin_dir}{os.pathsep}{os.environ["PATH"]}')
    (tmp_path / 'slurm.yaml').write_text(
        'workers: 2\ncores: 1\nprocesses: 1\nmemory: 2GB\nwalltime: "00:10:00"\n'
        f'job_script_prologue: ["cd {tmp_path}"]\nlog_directory: {tmp_path / "logs"}\n')
    try:                    # a subprocess: a job script that never starts a worker must not
        proc = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'render',
                               str(outs['slurm']), *opts, '--slurm', str(tmp_path / 'slurm.yaml')],
                              timeout=300, capture_output=True, text=True)   # hang the suite
        assert proc.returncode == 0, proc.stderr[-2000:]
    finally:
        for pid in jobs.read_text().split() if jobs.exists() else []:
            subprocess.run(['sh', str(bin_dir / 'scancel'), pid], check=False)
    assert len(jobs.read_text().split()) == 2                 # two job scripts submitted
    serial, slurm = _outputs(outs['serial']), _outputs(outs['slurm'])
    assert sorted(serial) == sorted(slurm)
    assert [k for k in serial if serial[k] != slurm[k]] == []
    manifest = json.loads((outs['slurm'] / 'render' / 'manifest.json').read_text())
    assert manifest['frames_rendered'] == 6


def test_a_remote_scheduler_needs_tls_and_a_tls_scheduler_renders(tmp_path, capsys):
    """Plain TCP to another host is refused unless --insecure; TLS (distributed's own
    temporary certificates) renders and gives the frames of plain local workers."""
    pytest.importorskip('cryptography', reason='cryptography makes the test certificates')
    from distributed import LocalCluster
    from distributed.security import Security
    outs, opts = _setup(tmp_path, ('local', 'tls'), duration_s=0.2)
    refused = [(['--scheduler', 'tcp://10.255.255.1:8786'], 'needs TLS'),
               (['--scheduler', 'tls://127.0.0.1:8786'], 'needs --tls-ca-file'),
               (['--scheduler', 'tcp://127.0.0.1:8786', '--tls-cert', 'x.pem'],
                'go together'),
               (['--scheduler', '10.255.255.1:8786'], 'needs TLS')]
    for args, message in refused:
        capsys.readouterr()
        assert main(['render', str(outs['tls']), *opts, *args]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    security = Security.temporary()
    files = []
    for name in ('tls_ca_file', 'tls_client_cert', 'tls_client_key'):
        path = tmp_path / f'{name}.pem'
        path.write_text(getattr(security, name))
        files.append(str(path))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, protocol='tls',
                      security=security, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith('tls://')
        assert main(['-q', 'render', str(outs['tls']), *opts, '--scheduler', address,
                     '--tls-ca-file', files[0], '--tls-cert', files[1],
                     '--tls-key', files[2]]) == 0
    assert main(['-q', 'render', str(outs['local']), *opts, '--workers', '1']) == 0
    local, tls = _outputs(outs['local']), _outputs(outs['tls'])
    assert sorted(local) == sorted(tls) and [k for k in local if local[k] != tls[k]] == []

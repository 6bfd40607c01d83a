# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Render one job on a Dask cluster: local processes, an existing scheduler, or SLURM.

Every Dask worker keeps one long-lived render process (``worker.py --serve JOB``)
with the scene loaded (loaded once; Blender's persistent data only when the job
asks, see worker._configure) and renders the frames handed to it; there is one task
per frame, so the scheduler gives more frames to faster workers. Frames are written
by the worker's atomic per-frame protocol: a worker that dies mid-frame leaves only
a temporary file, its task is run again elsewhere, and no final file is ever written
twice: a frame whose completion record exists is skipped, and a frame is rendered
under its lock (worker._claim), so when a Dask worker process dies, the retried task
waits for the orphaned render process to finish the frame and then skips it. Every
attempt is logged to ``attempts.log`` (one line, appended), and ``manifest.json``
says per frame which worker rendered it, how long it took and how many attempts it
needed, and per worker its frames and frames per hour.

Only the client side (``render_on_cluster``) needs dask; the task
(``render_frame``) runs inside Dask workers.
"""
from __future__ import annotations

import json
import os
import socket
import subprocess
import threading
import time
from pathlib import Path
from typing import Any, Callable

from uw_dataset.pipeline.layout import ATTEMPTS_LOG, MANIFEST
from uw_dataset.render.job import FrameRecord, RenderJob, frame_files, parse_line

__all__ = ['render_frame', 'render_on_cluster', 'open_cluster', 'ClusterError']

_PROCESSES: dict[tuple[str, str | None], subprocess.Popen] = {}
_LOCK = threading.Lock()


class ClusterError(RuntimeError):
    """The cluster could not be started or reached."""


def _start(job_path: str, blender: str | None, name: str) -> subprocess.Popen:
    from uw_dataset.render.launch import blender_module_command
    cmd, env = blender_module_command('worker', ['--serve', job_path], blender)
    env['UW_DATASET_WORKER'] = name            # the writer named in each frame's record
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                            errors='replace', env=env, bufsize=1)
    assert proc.stdout is not None
    for line in proc.stdout:
        parsed = parse_line(line)
        if parsed is not None and parsed.event == 'ready':
            return proc
    raise RuntimeError(f'render process exited with {proc.wait()} before it was ready')


def _worker_name() -> str:
    try:
        from distributed import get_worker
        return str(get_worker().name)
    except (ImportError, ValueError):
        from uw_dataset.render.worker import writer_name
        return writer_name()


def render_frame(job_path: str, index: int, blender: str | None = None) -> dict[str, Any]:
    """Dask task: render frame ``index`` in this worker's long-lived render process."""
    name = _worker_name()
    log = Path(job_path).parent / ATTEMPTS_LOG
    with open(log, 'a') as stream:            # one short line per attempt (O_APPEND)
        stream.write(json.dumps({'index': index, 'worker': name, 'host': socket.gethostname(),
                                 'pid': os.getpid(), 'start': time.time()}) + '\n')
    with _LOCK:
        key = (job_path, blender)
        proc = _PROCESSES.get(key)
        if proc is None or proc.poll() is not None:
            proc = _PROCESSES[key] = _start(job_path, blender, name)
        start = time.monotonic()
        assert proc.stdin is not None and proc.stdout is not None
        proc.stdin.write(f'{index}\n')
        proc.stdin.flush()
        reply = None
        for line in proc.stdout:          # Blender's own log lines come through too
            reply = parse_line(line)
            if reply is not None and reply.event in ('served', 'failed'):
                break
            reply = None
    if reply is None:
        _PROCESSES.pop(key, None)
        raise RuntimeError(f'render process of {name} died during frame {index}')
    if reply.event != 'served':
        raise RuntimeError(f'frame {index} failed on {name}: {reply.fields["error"]}')
    seconds = reply.fields['seconds']
    result = {'index': index, 'worker': name, 'seconds': seconds,
              'wall_s': time.monotonic() - start}
    if seconds is None:  # done meanwhile, e.g. by the orphan of a killed worker: say by whom
        result.update(_record(job_path, index), skipped=True)
    return result


def _record(job_path: str, index: int) -> dict[str, Any]:
    job = RenderJob.load(Path(job_path))
    frame = job.frames[index]
    record = FrameRecord.read(frame_files(Path(job.output_dir), frame.camera,
                                          frame.stamp_ns)['done'])
    return {} if record is None else {'worker': record.writer, 'seconds': record.seconds}


_LOCAL_HOSTS = ('localhost', '127.0.0.1', '::1')


def scheduler_security(address: str, tls: tuple[str, str, str] | None, insecure: bool):
    """Return distributed's Security for ``address`` (None: plain TCP), or ClusterError.

    A scheduler on another host is reached with TLS only (``tls``: CA, certificate and
    key files, and a ``tls://`` address) unless ``insecure`` says plain TCP on purpose:
    render jobs carry paths and run code on the workers.
    """
    from urllib.parse import urlsplit
    scheme, host = (urlsplit(address).scheme, urlsplit(address).hostname) if '://' in address \
        else ('tcp', address.rsplit(':', 1)[0].strip('[]'))
    if tls is not None:
        if scheme != 'tls':
            raise ClusterError(f'--scheduler {address}: TLS files given: the address must be '
                               f'tls://{host}:PORT')
        for option, path in zip(('--tls-ca-file', '--tls-cert', '--tls-key'), tls):
            if not Path(path).is_file():
                raise ClusterError(f'{option} {path}: no such file')
        from distributed.security import Security
        return Security(tls_ca_file=tls[0], tls_client_cert=tls[1], tls_client_key=tls[2],
                        require_encryption=True)
    if scheme == 'tls':
        raise ClusterError(f'--scheduler {address}: a tls:// address needs --tls-ca-file, '
                           '--tls-cert and --tls-key')
    if host not in _LOCAL_HOSTS and not str(host).startswith('127.') and not insecure:
        raise ClusterError(f'--scheduler {address}: a scheduler on another host needs TLS '
                           '(--tls-ca-file, --tls-cert, --tls-key and a tls:// address) or '
                           '--insecure (docs/cluster.md)')
    return None


def open_cluster(*, workers: int | None = None, scheduler: str | None = None,
                 slurm: tuple[int, dict[str, Any]] | None = None,
                 tls: tuple[str, str, str] | None = None, insecure: bool = False):
    """Return (client, cluster or None) for one of the three executors.

    ``slurm``: (workers, SLURMCluster keyword arguments), as pipeline.cluster_file reads
    them from a ``--slurm`` file.
    """
    import logging
    for name in ('distributed', 'dask'):          # their INFO lines would drown ours
        logging.getLogger(name).setLevel(logging.WARNING)
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ClusterError('Dask is not installed: pip install "uw_dataset[cluster]"') from None
    if scheduler is not None:
        security = scheduler_security(scheduler, tls, insecure)
        try:
            return Client(scheduler, timeout='10s', security=security), None
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f'--scheduler {scheduler}: cannot reach the Dask scheduler '
                               f'({type(exc).__name__}: {exc})') from None
    if slurm is not None:
        try:
            from dask_jobqueue import SLURMCluster
        except ImportError:
            raise ClusterError('--slurm needs dask-jobqueue: pip install dask-jobqueue '
                               '(or "uw_dataset[cluster]")') from None
        count, options = slurm
        try:
            slurm_cluster = SLURMCluster(**options)
        except (TypeError, ValueError) as exc:
            raise ClusterError('--slurm: dask-jobqueue refused the options: '
                               f'{str(exc).splitlines()[0] if str(exc) else exc!r}') from None
        slurm_cluster.scale(count)
        return Client(slurm_cluster), slurm_cluster
    cluster = LocalCluster(n_workers=int(workers or 1), threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def render_on_cluster(job_path: Path, todo: list[int], client, *, blender: str | None,
                      on_done: Callable[[dict[str, Any]], None] = lambda r: None,
                      retries: int = 3) -> list[dict[str, Any]]:
    """Render frames ``todo`` of a job on the client's cluster; returns one result per frame."""
    from distributed import as_completed
    futures = [client.submit(render_frame, str(job_path), i, blender, pure=False,
                             retries=retries, key=f'uw-frame-{i}-{time.time_ns()}')
               for i in todo]
    results = []
    for future in as_completed(futures):
        result = future.result()
        results.append(result)
        on_done(result)
    return results


def write_manifest(render_dir: Path, job: RenderJob, results: list[dict[str, Any]],
                   wall_s: float) -> dict[str, Any]:
    """``manifest.json``: per frame worker, seconds, attempts; per worker frames per hour."""
    attempts: dict[int, list[str]] = {}
    log = render_dir / ATTEMPTS_LOG
    if log.exists():
        for line in log.read_text().splitlines():
            try:
                entry = json.loads(line)
            except ValueError:
                continue
            attempts.setdefault(int(entry['index']), []).append(entry['worker'])
    frames: dict[str, dict[str, Any]] = {}
    workers: dict[str, dict[str, Any]] = {}
    for result in results:
        frame = job.frames[result['index']]
        key = f'{frame.camera}/{frame.stamp_ns}'
        tried = attempts.get(result['index'], [result['worker']])
        frames[key] = {'worker': result['worker'], 'seconds': result['seconds'],
                       'attempts': len(tried), 'attempted_by': tried}
        entry = workers.setdefault(result['worker'], {'frames': 0, 'busy_s': 0.0})
        if result['seconds'] is not None:
            entry['frames'] += 1
            entry['busy_s'] += result['seconds']
    for entry in workers.values():
        entry['frames_per_hour'] = (3600.0 * entry['frames'] / entry['busy_s']
                                    if entry['busy_s'] else None)
    rendered = sum(w['frames'] for w in workers.values())
    manifest = {'wall_s': wall_s, 'frames_rendered': rendered,
                'frames_per_hour': 3600.0 * rendered / wall_s if wall_s > 0 else None,
                'reruns': sum(1 for f in frames.values() if f['attempts'] > 1),
                'workers': workers, 'frames': frames}
    tmp = render_dir / f'.manifest.json.tmp-{os.getpid()}'
    tmp.write_text(json.dumps(manifest, indent=1))
    os.replace(tmp, render_dir / MANIFEST)
    return manifest

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The node processes of ``uw-dataset live``, forked from one that has imported their modules.

Each node is its own process either way. Six fresh interpreters, each importing numpy,
numba, SciPy and our modules and loading its compiled kernels from numba's cache, took
3-4 s of CPU before the first node was up on a two-core machine; forked from the
supervisor, which imports those (and rclpy, its message packages) once, a node only
initialises rclpy and makes its node: rclpy.init starts DDS threads, so it comes after
the fork, never before.
``fork_node`` returns an object with the part of ``subprocess.Popen``'s interface the
supervisor uses.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import traceback
from pathlib import Path
from typing import Any

__all__ = ['ForkedNode', 'can_fork', 'fork_node', 'preload_light', 'PRELOADS']


def preload_light() -> None:
    """Import what every node shares (before any fork).

    Nothing here or in :data:`PRELOADS` may start a thread other than the BLAS pools,
    which are fork-safe, and LTTng-UST's listeners (see :func:`_preload_rclpy`).
    """
    import numpy  # noqa: F401 - imported for the nodes

    import uw_dataset.config.scenario  # noqa: F401
    import uw_dataset.core.live  # noqa: F401
    import uw_dataset.core.noise  # noqa: F401
    import uw_dataset.core.sensors  # noqa: F401
    import uw_dataset.io.bag.messages  # noqa: F401
    _preload_rclpy()


def _preload_rclpy() -> None:
    """Import rclpy, the nodes' message packages and their common module (not rclpy.init).

    Importing rclpy loads the rmw libraries, which start LTTng-UST's two tracing
    listener threads; a forked child has none (its nodes are not traced by LTTng), which
    does not hinder it: only an initialised rclpy (DDS threads) must not be forked.
    """
    import rclpy.executors  # noqa: F401
    import rclpy.node  # noqa: F401

    import uw_dataset.nodes._common  # noqa: F401 - std_msgs, rclpy's QoS ...
    import uw_dataset.nodes._follower  # noqa: F401


def _preload_recorder(scenario: Any) -> None:
    """Import the bag writer, the EuRoC export and rosbags' type stores.

    Not the export's compiled CSV formatter, which the export needs only at the end: the
    recorder loads it in a thread while it waits for the run (the first kernel loaded
    from numba's cache costs ~0.35 s more than the rest).
    """
    import uw_dataset.io.bag.writer  # noqa: F401 - imported for the recorder
    import uw_dataset.pipeline.convert  # noqa: F401
    from uw_dataset.io.bag.messages import RosbagsFactory
    RosbagsFactory()            # imports the Jazzy store's modules (~0.15 s), keeps nothing


def _preload_vehicle(scenario: Any) -> None:
    """Import the simulation (numba, SciPy, python-control).

    Not its kernels: the vehicle node loads them while DDS discovers its peers, which
    took ~0.5 s after it was up (loaded here, they held its fork back by ~0.6 s).
    """
    import uw_dataset.core.simulate  # noqa: F401 - imported for the vehicle


# what a node needs beyond preload_light, loaded once before the first of its kind is
# forked: the nodes without an entry are forked first (they start on the other core while
# this process loads the rest), then the vehicles (whose start and discovery are the run's
# longest), then the recorder
PRELOADS = {'vehicle_simulator': _preload_vehicle, 'recorder': _preload_recorder}


def can_fork() -> bool:
    """Whether nodes can be forked from this process (POSIX, rclpy not initialised)."""
    rclpy = sys.modules.get('rclpy')
    return hasattr(os, 'fork') and (rclpy is None or not rclpy.ok())


class ForkedNode:
    """A forked node process: ``poll``, ``wait``, ``send_signal``, ``kill``, ``returncode``."""

    def __init__(self, pid: int) -> None:
        self.pid = pid
        self.returncode: int | None = None

    def poll(self) -> int | None:
        """Return the exit code once the process has ended, else None."""
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the end; ``subprocess.TimeoutExpired`` after ``timeout`` seconds."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll() is None:
            if deadline is not None and time.monotonic() > deadline:
                raise subprocess.TimeoutExpired(f'node process {self.pid}', timeout or 0.0)
            time.sleep(0.02)
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, sig: int) -> None:
        """Send ``sig`` unless the process has ended."""
        if self.poll() is None:
            os.kill(self.pid, sig)

    def kill(self) -> None:
        """SIGKILL."""
        self.send_signal(signal.SIGKILL)


def fork_node(name: str, ros_args: list[str], log: Path, env: dict[str, str]) -> ForkedNode:
    """Fork a process that runs node ``name`` (nodes.entry.run) with ``--ros-args ...``.

    Its stdout and stderr go to ``log``, stdin is /dev/null, its environment is ``env``;
    it ends with the node's exit code and never returns into the caller's code.

    Raises:
        RuntimeError: rclpy is initialised here already (its threads and DDS state do
            not survive a fork: the child would hang in rclpy.init); see :func:`can_fork`.
    """
    if not can_fork():
        raise RuntimeError('fork_node: rclpy is initialised in this process; start the node '
                           'in a fresh interpreter instead')
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid:
        return ForkedNode(pid)
    code = 1
    try:
        out = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, 1)
        os.dup2(out, 2)
        os.close(out)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.close(null)
        # Python's streams on the new descriptors (the caller's may be anything: a capture)
        sys.stdout = open(1, 'w', buffering=1, closefd=False)   # noqa: SIM115 - until exit
        sys.stderr = open(2, 'w', buffering=1, closefd=False)   # noqa: SIM115
        signal.signal(signal.SIGINT, signal.default_int_handler)    # as a fresh Python's
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.environ.clear()
        os.environ.update(env)
        sys.argv = [name, *ros_args]
        from uw_dataset.nodes.entry import run
        run(name)
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:  # noqa: BLE001 - the child's traceback goes to its log
        traceback.print_exc()
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A non-editable install, used, then replaced by an editable one still starts."""
from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]


def _pip(python: Path, *args: str, cwd: Path) -> None:
    # pip's defaults, as in the README (an isolated build with setuptools from the index)
    subprocess.run([str(python), '-m', 'pip', 'install', '-q', '--no-deps', *args], cwd=cwd,
                   check=True, capture_output=True, timeout=300)


def test_editable_install_over_a_used_regular_install_starts(tmp_path):
    """README quick start (regular install + generate) then the test command (-e) in one venv.

    numba used to cache compiled kernels in the installed package's
    ``__pycache__``; pip's uninstall leaves those files, and the leftover
    ``uw_dataset/`` folder shadowed the editable install (ImportError on start).
    """
    venv = tmp_path / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', '--without-pip', str(venv)], check=True)
    python = venv / 'bin' / 'python'
    site = subprocess.run([str(python), '-c', 'import sysconfig; '
                           'print(sysconfig.get_paths()["purelib"])'], check=True,
                          capture_output=True, text=True).stdout.strip()
    # the dependencies (and pip) come from the test interpreter's site
    (Path(site) / 'deps.pth').write_text(sysconfig.get_paths()['purelib'] + '\n')
    env = {k: v for k, v in os.environ.items() if k not in ('XDG_CACHE_HOME', 'NUMBA_CACHE_DIR')}
    env['HOME'] = str(tmp_path / 'home')
    elsewhere = tmp_path / 'elsewhere'
    elsewhere.mkdir()
    _pip(python, str(ROOT), cwd=elsewhere)
    run_kernel = ('import numpy as np; from uw_dataset.io.fast_csv import format_table; '
                  'print(len(format_table(np.arange(3), np.ones((3, 2)))))')
    subprocess.run([str(python), '-c', run_kernel], cwd=elsewhere, env=env, check=True,
                   capture_output=True, timeout=300)
    # the schema is built from the bundled demo, found where pip put setup.py's data_files
    schema = subprocess.run([str(venv / 'bin' / 'uw-dataset'), 'schema', '--json'],
                            cwd=elsewhere, env=env, capture_output=True, text=True, timeout=300)
    assert schema.returncode == 0, schema.stderr
    assert '"sequence"' in schema.stdout and not (elsewhere / 'config').exists()
    _pip(python, '-e', str(ROOT), cwd=elsewhere)
    done = subprocess.run([str(venv / 'bin' / 'uw-dataset'), '--version'], cwd=elsewhere,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == 'uw-dataset 0.1.0'
    assert not list((Path(site) / 'uw_dataset').rglob('*.nbi')), 'cache in the package'
    assert list((tmp_path / 'home' / '.cache' / 'uw_dataset' / 'numba').rglob('*.nbi'))

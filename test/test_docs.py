# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The documentation: the README stays short, the MkDocs site builds with --strict."""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _build(root: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'mkdocs', 'build', '--strict', '-f',
                           str(root / 'mkdocs.yml'), '-d', str(site)],
                          capture_output=True, text=True, timeout=300, check=False)


def test_mkdocs_builds_the_site_strictly_and_a_broken_link_fails_it(tmp_path):
    pytest.importorskip('mkdocs')
    proc = _build(ROOT, tmp_path / 'site')
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / 'site' / 'scenario' / 'index.html').exists()
    copy = tmp_path / 'copy'
    shutil.copytree(ROOT / 'docs', copy / 'docs')
    shutil.copy(ROOT / 'mkdocs.yml', copy / 'mkdocs.yml')
    (copy / 'docs' / 'world.md').write_text('# World\n\nSee [nothing](no_such_page.md).\n')
    assert _build(copy, tmp_path / 'site2').returncode != 0


def test_readme_is_the_short_front_door_with_its_two_commands():
    text = (ROOT / 'README.md').read_text()
    assert len(text.splitlines()) <= 250
    commands = re.findall(r'^python3 -m venv .*$', text, flags=re.MULTILINE)
    assert len(commands) == 2
    assert commands[1] == (ROOT / '.ci' / 'run').read_text().strip().splitlines()[-1]
    for link in re.findall(r'\]\((docs/[^)#]+)', text):
        assert (ROOT / link).exists(), link

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ament linters ROS users run with ``colcon test`` (skipped without ROS 2)."""
from __future__ import annotations

import pytest


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    main = pytest.importorskip('ament_copyright.main', reason='ament_copyright not installed '
                               '(ROS 2 only)').main
    assert main(argv=['.', 'test']) == 0, 'Found errors'


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    main = pytest.importorskip('ament_flake8.main', reason='ament_flake8 not installed '
                               '(ROS 2 only)').main_with_errors
    rc, errors = main(argv=[])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)


@pytest.mark.pep257
@pytest.mark.linter
def test_pep257():
    main = pytest.importorskip('ament_pep257.main', reason='ament_pep257 not installed '
                               '(ROS 2 only)').main
    assert main(argv=['.', 'test']) == 0, 'Found code style errors / warnings'

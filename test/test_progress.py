# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Progress on a terminal and in a log file."""
from __future__ import annotations

import io

from uw_dataset.cli.progress import ProgressBar, format_duration


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_finished_bar_ends_its_line_and_counts_done_of_total():
    out = _Terminal()
    bar = ProgressBar('simulate', unit='steps', stream=out)
    bar(0, 90)
    bar(73, 73)                        # ended early (last waypoint): 100 %, line ended
    text = out.getvalue()
    assert text.endswith('73/73 steps (100.0%), 0s elapsed\x1b[K\n')
    bar.close()
    assert out.getvalue() == text      # nothing more to end


def test_log_lines_start_from_what_is_already_done():
    out = io.StringIO()
    bar = ProgressBar('render', unit='frames', stream=out)
    bar(9, 19)
    bar(10, 19)
    bar(19, 19)
    lines = out.getvalue().splitlines()
    assert lines[0] == 'render: 9/19 frames already done'
    assert lines[1].startswith('render: 10/19 frames (52.6%), ') and ', ETA ' in lines[1]
    assert lines[2].startswith('render: 19/19 frames (100.0%), ') and 'ETA' not in lines[2]
    assert [format_duration(s) for s in (42, 75, 3725)] == ['42s', '1m15s', '1h02m']

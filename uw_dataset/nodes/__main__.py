# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``python -m uw_dataset.nodes NODE --ros-args ...``: run one node (nodes.entry)."""
from uw_dataset.nodes.entry import main

main()

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""uw_dataset: synthetic underwater visual-inertial benchmark generator."""
from __future__ import annotations

import logging
import os

__all__ = ['__version__']

__version__ = '0.1.0'

logging.getLogger(__name__).addHandler(logging.NullHandler())
# OpenCV reads/writes EXR only when asked before cv2 is first imported.
os.environ.setdefault('OPENCV_IO_ENABLE_OPENEXR', '1')

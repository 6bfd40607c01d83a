# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""uw_dataset: synthetic underwater visual-inertial benchmark generator."""
from __future__ import annotations

import logging
import os
import sys
from pathlib import Path

__all__ = ['__version__', 'numba_cache_dir']

__version__ = '0.1.0'


def numba_cache_dir() -> Path:
    """Folder of the compiled-kernel cache: ``$NUMBA_CACHE_DIR`` or the user's cache.

    numba's default puts ``*.nbi``/``*.nbc`` files into ``__pycache__`` beside the
    sources, i.e. into the installed package: pip does not remove them on
    uninstall, and the leftover ``uw_dataset/`` folder then shadows a later
    editable install (and a read-only install cannot cache at all).
    """
    if os.environ.get('NUMBA_CACHE_DIR'):
        return Path(os.environ['NUMBA_CACHE_DIR'])
    base = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return Path(base) / 'uw_dataset' / 'numba'


logging.getLogger(__name__).addHandler(logging.NullHandler())
# OpenCV reads/writes EXR only when asked before cv2 is first imported.
os.environ.setdefault('OPENCV_IO_ENABLE_OPENEXR', '1')
# numba reads NUMBA_CACHE_DIR when it is first imported; set it on its config too
# in case something imported numba before us.
os.environ['NUMBA_CACHE_DIR'] = str(numba_cache_dir())
if 'numba' in sys.modules:
    sys.modules['numba'].config.CACHE_DIR = os.environ['NUMBA_CACHE_DIR']

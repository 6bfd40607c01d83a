# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The bottom layer: rotations, the time base and sensor naming.

Imports only numpy, the standard library and ``uw_dataset.errors``, so that every
other layer (``config``, ``core``, ``world``, ``io``, the Blender-side ``render``)
may import it without importing each other.
"""

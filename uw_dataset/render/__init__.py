# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Blender (bpy) side of uw_dataset: the only package that imports bpy.

Runs in the render worker process (docs/design.md, section 7); needs only bpy, numpy
and the standard library.
"""

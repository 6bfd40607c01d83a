# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Readers and writers for every file format uw_dataset produces."""

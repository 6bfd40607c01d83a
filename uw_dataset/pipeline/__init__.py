# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The application layer: every stage of a dataset, called by the CLI, the nodes and tools.

``simulate`` -> ``scene`` -> ``render`` (-> ``export``) -> ``bag`` -> ``plots`` ->
``validate`` -> ``report``; ``generate`` runs them all, ``convert`` moves data between
bags and folders. Each stage takes a dataset folder (its paths: :mod:`.layout`) and
plain arguments, and raises the errors of :mod:`uw_dataset.errors`; the CLI maps those
to exit codes. Below this layer: ``io`` (format codecs), ``core`` (the simulation),
``world`` (the procedural world), ``render`` (the Blender side), ``config``, ``base``.
"""

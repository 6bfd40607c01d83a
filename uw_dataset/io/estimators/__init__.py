# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Calibration and settings files of the common VIO stacks, from a dataset's sensor rig.

One module per stack (its own file names, units and conventions, each module's
docstring says which and where in the stack's source they are read):
OpenVINS (``openvins``), ORB-SLAM3 (``orbslam3``), VINS-Fusion (``vins``), Basalt
(``basalt``). ``rig`` reads the rig from the EuRoC folder.

OpenCV's FileStorage keeps an unquoted scalar's trailing comment as part of the value
(the stacks cut it at ``#``) and reads a ``:`` in such a comment as a mapping, so the
comments in these files never hold a colon.
"""
from __future__ import annotations

from uw_dataset.io.estimators import basalt, openvins, orbslam3, vins
from uw_dataset.io.estimators.rig import Rig, RigCamera, RigImu, read_rig

__all__ = ['Rig', 'RigCamera', 'RigImu', 'read_rig', 'WRITERS']

# stack -> writer(rig, folder, noise_scale) returning the files it wrote
WRITERS = {'openvins': openvins.write, 'orbslam3': orbslam3.write, 'vins-fusion': vins.write,
           'basalt': basalt.write}

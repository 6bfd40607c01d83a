# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ROS-free core: vehicle model, controller, waypoint handover, simulation."""

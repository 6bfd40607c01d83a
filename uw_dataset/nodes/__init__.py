# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""rclpy nodes: thin adapters over the core. The only package that imports rclpy."""

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""rosbag2 (MCAP) and ROS 1 bags: messages, writer, the dataset-folder export, info, convert."""

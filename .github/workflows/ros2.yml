# Build and test uw_dataset where ROS 2 really runs: colcon inside ros:jazzy.
# Runs the whole pytest suite through `colcon test`, including the rclpy node
# test and the launch test that are skipped on machines without ROS 2.
name: ros2-jazzy

on:
  push:
  pull_request:

jobs:
  colcon:
    runs-on: ubuntu-24.04
    container:
      image: ros:jazzy
    defaults:
      run:
        shell: bash
    steps:
      - name: Check out into a colcon workspace
        uses: actions/checkout@v4
        with:
          path: ws/src/uw_dataset

      - name: System dependencies (rosdep)
        run: |
          apt-get update
          rosdep update --rosdistro jazzy
          rosdep install --from-paths ws/src --ignore-src -y --rosdistro jazzy
          apt-get install -y python3-pip python3-venv

      - name: Python dependencies that have no apt package
        # Ubuntu 24.04 marks the system Python as externally managed; ROS nodes run
        # on that interpreter, so install there explicitly.
        run: |
          python3 -m pip install --break-system-packages \
            'control>=0.10.2,<0.11' 'numba>=0.59' 'rosbags>=0.10,<0.12' 'mcap>=1.1' \
            'mcap-ros2-support>=0.5' zstandard lz4 gtsam 'evo>=1.28' 'pandas<3' pydocstyle

      - name: colcon build
        working-directory: ws
        run: |
          source /opt/ros/jazzy/setup.bash
          colcon build --event-handlers console_direct+
          test -x install/uw_dataset/lib/uw_dataset/vehicle_simulator
          test -x install/uw_dataset/lib/uw_dataset/recorder

      - name: colcon test
        working-directory: ws
        run: |
          source /opt/ros/jazzy/setup.bash
          source install/setup.bash
          colcon test --packages-select uw_dataset --event-handlers console_direct+ \
            --pytest-args -rs
          colcon test-result --verbose

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The DVL, altimeter, magnetometer and sonar on real ROS 2 (``dvl_simulator``,
``sonar_simulator``, ``imu_simulator``), with marine_acoustic_msgs built by
``uw-dataset ros-msgs`` from the PyPI rosidl generators.

The rosidl-built C type support and rosbags' decoder of the .msg text the bags carry
agree on the bytes; a live run over the procedural seafloor (the DVL loses bottom lock
half way, so its twist stream has gaps) records the offline ``simulate`` + ``sonar`` +
``bag`` message by message, sonar pings included, and its EuRoC export holds the DVL,
altimeter, magnetometer and sonar folders.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import _messages, assert_live_equals_offline
from uw_dataset.cli.main import main

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', '87')

pytest.importorskip('rclpy', reason="rclpy not installed (pip install -e '.[test]')")
pytest.importorskip('bpy', reason='the scene (OUT/scene/scene.ply) is built with Blender')
pytest.importorskip('trimesh')
cv2 = pytest.importorskip('cv2')

SCENARIO = {
    'sequence': {'id': '08', 'duration_s': 3.0, 'end_at_last_waypoint': False},
    'waypoints': {'handover': 'hard', 'threshold': 0.1,
                  'poses': [[0, 0, 1.2, 0, 0, 0], [1.0, 0.3, 2.6, 0, 0, 0.4]]},
    'sensors': {
        'imu': [{'name': 'imu0', 'noise': 'adis16448',
                 'mount': {'translation_m': [0.2, 0.0, -0.1]}}],
        'cameras': [{'resolution': [32, 18], 'rate_hz': 5}],
        'magnetometer': [{'rate_hz': 50}],
        # climbing from ~1.1 m to ~1.4 m altitude: bottom lock ends at 1.25 m
        'dvl': [{'rate_hz': 10, 'max_altitude_m': 1.25, 'min_altitude_m': 0.3,
                 'water_track': False, 'velocity_noise_fraction': 0.01,
                 'velocity_noise_m_s': 0.002}],
        'altimeter': [{'rate_hz': 20, 'max_range_m': 1.3}],
        'sonar': [{'rate_hz': 5, 'beams': 64, 'bins': 100, 'elevation_rays': 8,
                   'max_range_m': 8, 'mount': {'translation_m': [0.3, 0, 0],
                                               'rotation': {'rpy_rad': [0, 0.5, 0]}}}]},
    'scene': {'terrain': {'size_m': [12, 12]}},
    'seed': 5,
}


@pytest.fixture(scope='module')
def ros_env(tmp_path_factory) -> dict[str, str]:
    """marine_acoustic_msgs built by ``uw-dataset ros-msgs`` into a prefix of its own."""
    prefix = tmp_path_factory.mktemp('ros_msgs')
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', 'ros-msgs',
                           '--prefix', str(prefix)], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    site = done.stdout.strip().splitlines()[-1]
    assert Path(site, 'marine_acoustic_msgs', 'msg', '__init__.py').is_file()
    join = os.pathsep.join
    return {**os.environ,
            'PYTHONPATH': join(p for p in (site, os.environ.get('PYTHONPATH', '')) if p),
            'LD_LIBRARY_PATH': join(p for p in (str(prefix / 'lib'),
                                                os.environ.get('LD_LIBRARY_PATH', '')) if p)}


@pytest.fixture(scope='module')
def offline(tmp_path_factory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp('acoustic')
    path = root / 's.yaml'
    path.write_text(yaml.safe_dump(SCENARIO))
    out = root / 'out'
    assert main(['-q', 'simulate', str(path), '-o', str(out)]) == 0
    assert main(['-q', 'sonar', str(out)]) == 0
    assert main(['-q', 'bag', str(out)]) == 0
    return path, out


_ROUND_TRIP = """
from rclpy.serialization import serialize_message
from marine_acoustic_msgs.msg import Dvl, ProjectedSonarImage
from geometry_msgs.msg import Vector3
d = Dvl(velocity_mode=1, num_good_beams=3, altitude=1.25, sound_speed=1500.0,
        range=[1.0, 2.0, -1.0, 4.0], beam_velocity=[0.1, -0.2, 0.3, 0.0])
d.header.frame_id = 'dvl0'; d.header.stamp.sec = 7; d.velocity.x = 0.5
d.beam_unit_vec = [Vector3(x=0.5, y=0.0, z=0.866)] * 4
p = ProjectedSonarImage(ranges=[0.5, 0.6], beam_directions=[Vector3(z=1.0)] * 3)
p.image.dtype = 2; p.image.beam_count = 3; p.image.data = bytes(range(12))
p.ping_info.rx_beamwidths = [0.01]
import sys; sys.stdout.buffer.write(serialize_message(d).hex().encode() + b' '
                                    + serialize_message(p).hex().encode())
"""


_READ_BACK = """
import sys
from rclpy.serialization import deserialize_message
from marine_acoustic_msgs.msg import Dvl
d = deserialize_message(bytes.fromhex(sys.stdin.read()), Dvl)
print(d.header.frame_id, d.header.stamp.sec, d.velocity.x, ','.join(map(str, d.range)),
      d.beam_unit_vec[3].z)
"""


def test_rosidl_built_types_and_the_bags_msg_text_agree_on_the_bytes(ros_env):
    from uw_dataset.io.bag.messages import RosbagsFactory
    done = subprocess.run([sys.executable, '-c', _ROUND_TRIP], capture_output=True,
                          env=ros_env, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    dvl_hex, sonar_hex = done.stdout.decode().split()
    store = RosbagsFactory().typestore
    dvl = store.deserialize_cdr(bytes.fromhex(dvl_hex), 'marine_acoustic_msgs/msg/Dvl')
    assert (dvl.header.stamp.sec, dvl.header.frame_id, dvl.velocity_mode) == (7, 'dvl0', 1)
    assert dvl.velocity.x == 0.5 and dvl.altitude == 1.25 and dvl.num_good_beams == 3
    np.testing.assert_array_equal(dvl.range, [1.0, 2.0, -1.0, 4.0])
    np.testing.assert_allclose(dvl.beam_velocity, [0.1, -0.2, 0.3, 0.0], rtol=1e-7)
    assert dvl.beam_unit_vec[3].z == 0.866
    sonar = store.deserialize_cdr(bytes.fromhex(sonar_hex),
                                  'marine_acoustic_msgs/msg/ProjectedSonarImage')
    assert len(sonar.beam_directions) == 3 and sonar.image.beam_count == 3
    assert bytes(sonar.image.data) == bytes(range(12)) and sonar.image.dtype == 2
    # and back: what rosbags writes (the bags), rclpy reads (padding bytes may differ)
    back = subprocess.run([sys.executable, '-c', _READ_BACK], capture_output=True, text=True,
                          env=ros_env, timeout=120,
                          input=store.serialize_cdr(dvl, 'marine_acoustic_msgs/msg/Dvl').hex())
    assert back.returncode == 0, back.stderr
    assert back.stdout.split() == ['dvl0', '7', '0.5', '1.0,2.0,-1.0,4.0', '0.866']


def test_live_dvl_altimeter_magnetometer_and_sonar_record_the_offline_bag(ros_env, offline,
                                                                          tmp_path):
    path, out = offline
    run = tmp_path / 'run'
    run.mkdir()
    shutil.copytree(out / 'scene', run / 'scene')        # the same world, not built again
    env = {**ros_env, 'ROS_DOMAIN_ID': str(int(os.environ['ROS_DOMAIN_ID']) + 2)}
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', 'live', str(path),
                           '-o', str(run), '--timeout', '240'], capture_output=True, text=True,
                          timeout=300, env=env)
    assert done.returncode == 0, done.stderr + ''.join(
        p.read_text() for p in (run / 'logs').glob('*.log'))
    assert {'dvl_simulator.log', 'sonar_simulator.log'} <= {p.name for p in
                                                            (run / 'logs').iterdir()}
    assert_live_equals_offline(run / 'bag', out / 'bag')
    live = _messages(run / 'bag')
    twists, pings = len(live['/dvl0/twist'][1]), len(live['/dvl0'][1])
    assert 0 < twists < pings == 31                # fixes only: the stream has its gap
    assert len(live['/sonar0'][1]) == 16
    mav, ours = run / 'euroc' / 'mav0', out / 'mav0'
    for folder in ('dvl0', 'dvl0_clean', 'alt0', 'alt0_clean', 'mag0', 'mag0_clean'):
        a = np.loadtxt(mav / folder / 'data.csv', delimiter=',', ndmin=2)
        b = np.loadtxt(ours / folder / 'data.csv', delimiter=',', ndmin=2)
        # Dvl beam velocities and Range are float32 in their messages
        np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-12, err_msg=folder)
    for png in sorted((ours / 'sonar0' / 'data').glob('*.png')):
        np.testing.assert_array_equal(cv2.imread(str(mav / 'sonar0' / 'data' / png.name), -1),
                                      cv2.imread(str(png), -1), err_msg=png.name)


def test_a_dvl_node_without_marine_acoustic_msgs_is_one_line(offline, tmp_path):
    path, out = offline
    hide = ("import sys; sys.modules['marine_acoustic_msgs'] = None; "
            "sys.modules['marine_acoustic_msgs.msg'] = None; "
            "sys.argv = ['dvl_simulator', '--ros-args', '-p', 'scenario:=%s', '-p', 'out:=%s']; "
            'from uw_dataset.nodes.entry import dvl_simulator; dvl_simulator()' % (path, out))
    done = subprocess.run([sys.executable, '-c', hide], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1].startswith(
        'uw_dataset: error: ROS 2 message package marine_acoustic_msgs is not installed')


def test_a_dvl_node_without_its_scene_says_which_step_builds_it(ros_env, offline, tmp_path):
    path, _ = offline
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.nodes', 'dvl_simulator',
                           '--ros-args', '-p', f'scenario:={path}', '-p',
                           f'out:={tmp_path}'], capture_output=True, text=True, timeout=120,
                          env={**ros_env, 'ROS_DOMAIN_ID': '91'})
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines()[-1] == (
        f'uw_dataset: error: {tmp_path}/scene/scene.ply: missing; build it first with '
        '"uw-dataset scene SCENARIO -o OUT" (uw-dataset live does)')


def test_ros_msgs_without_cmake_is_one_line(tmp_path, capsys, monkeypatch):
    real = shutil.which
    monkeypatch.setattr(shutil, 'which', lambda name, *a: None if name == 'cmake'
                        else real(name, *a))
    assert main(['ros-msgs', '--prefix', str(tmp_path / 'p')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ['uw-dataset: error: ros-msgs: cmake is not installed (apt install cmake '
                   'build-essential)']
    assert not (tmp_path / 'p').exists()

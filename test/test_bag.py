# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""rosbag2 MCAP bags: decoded by rosbags and by mcap + mcap-ros2-support."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import csv_stamps, scenario
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml
from uw_dataset.base.rotations import quaternion_wxyz_matrix

pytest.importorskip('rosbags', reason='rosbags not installed')
pytest.importorskip('mcap_ros2', reason='mcap-ros2-support not installed')
cv2 = pytest.importorskip('cv2')


def _images(out: Path, seed: int = 0) -> None:
    """Fake render output: an rgb8 PNG per camera stamp and a KITTI depth PNG."""
    rng = np.random.default_rng(seed)
    stamps = [int(line.split(',')[0]) for line in
              (out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()[1:]]
    for folder in ('cam0/data', 'cam0_depth/data'):
        (out / 'mav0' / folder).mkdir(parents=True)
    for s in stamps:
        bgr = rng.integers(0, 256, (72, 128, 3), dtype=np.uint8)
        cv2.imwrite(str(out / 'mav0' / 'cam0' / 'data' / f'{s}.png'), bgr)
        depth = rng.integers(0, 65535, (72, 128), dtype=np.uint16)
        depth[0, :5] = 0
        cv2.imwrite(str(out / 'mav0' / 'cam0_depth' / 'data' / f'{s}.png'), depth)


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    imu = {'name': 'imu0', 'noise': 'adis16448',
           'mount': {'translation_m': [0.1, -0.2, 0.05], 'rotation': {'rpy_rad': [0.1, 0.2, 0.3]}}}
    sc = scenario([[0, 0, 0, 0, 0, 0], [1, 0.5, -0.3, 0.4, -0.2, 1.0]], handover='soft',
                  threshold=0.2, imu=imu, duration_s=6.0,
                  extra={'sensors': {'pressure': [{'noise_pa': 5.0}],
                                     'cameras': [{'resolution': [128, 72]}]}})
    root = tmp_path_factory.mktemp('bag')
    (root / 's.yaml').write_text(dump_scenario_yaml(sc))
    out = root / 'out'
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(out)]) == 0
    _images(out)
    assert main(['-q', 'bag', str(out)]) == 0
    return out


def _csv(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=',', comments='#', ndmin=2)


def _rosbags_messages(bag: Path) -> dict[str, list]:
    from rosbags.highlevel import AnyReader
    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, reader.deserialize(raw, conn.msgtype)))
    return out


def test_metadata_counts_match_rosbags_and_csv(dataset):
    bag = dataset / 'bag'
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    counts = {t['topic_metadata']['name']: t['message_count'] for t in
              meta['topics_with_message_count']}
    msgs = _rosbags_messages(bag)
    assert {k: len(v) for k, v in msgs.items()} == counts
    assert sum(counts.values()) == meta['message_count']
    n_imu = _csv(dataset / 'mav0' / 'imu0' / 'data.csv').shape[0]
    n_cam = _csv(dataset / 'mav0' / 'cam0' / 'groundtruth.csv').shape[0]
    for topic in ('/imu0', '/imu0_clean', '/pressure', '/ground_truth/pose',
                  '/ground_truth/odom', '/tf'):
        assert counts[topic] == n_imu, topic
    for topic in ('/cam0/camera_info', '/cam0/image_raw', '/cam0/depth'):
        assert counts[topic] == n_cam, topic
    assert counts['/tf_static'] == 1
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles'][0]
           for t in meta['topics_with_message_count']}
    assert qos['/tf_static']['durability'] == 'transient_local'
    assert qos['/imu0']['reliability'] == 'reliable'


def test_values_equal_the_csv_files(dataset):
    msgs = _rosbags_messages(dataset / 'bag')
    imu = _csv(dataset / 'mav0' / 'imu0' / 'data.csv')
    got = np.array([[s, m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                     m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z]
                    for s, m in msgs['/imu0']])
    stamps = csv_stamps(dataset / 'mav0' / 'imu0' / 'data.csv')          # exact ns
    assert [s for s, _ in msgs['/imu0']] == stamps.tolist()
    np.testing.assert_allclose(got[:, 1:], imu[:, 1:], rtol=1e-15, atol=0)
    first = msgs['/imu0'][0][1]
    assert first.orientation_covariance[0] == -1.0
    assert first.header.frame_id == 'imu0'
    assert first.angular_velocity_covariance[0] == pytest.approx(1.6968e-04 ** 2 * 200.0)
    assert first.header.stamp.sec * 10 ** 9 + first.header.stamp.nanosec == msgs['/imu0'][0][0]
    pressure = _csv(dataset / 'mav0' / 'pressure0' / 'data.csv')
    np.testing.assert_allclose([m.fluid_pressure for _, m in msgs['/pressure']],
                               pressure[:, 1], rtol=1e-15)
    assert msgs['/pressure'][0][1].variance == 25.0
    # ground truth: base_link pose; the same instant as the IMU sample carries the same stamp
    base = np.loadtxt(dataset / 'tum' / 'mav0_base_link.txt')
    poses = msgs['/ground_truth/pose']
    assert [s for s, _ in poses] == stamps.tolist()
    pos = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for _, m in poses])
    np.testing.assert_allclose(pos, base[:, 1:4], atol=1e-12)
    quat = np.array([[m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                      m.pose.orientation.w] for _, m in poses])
    np.testing.assert_allclose(np.abs(np.sum(quat * base[:, 4:8], axis=1)), 1.0, atol=1e-12)
    # odometry twist is in base_link: body rate = gyro rotated back from the IMU frame
    odom = msgs['/ground_truth/odom'][-200][1]
    assert odom.child_frame_id == 'base_link' and odom.header.frame_id == 'world'


def test_images_round_trip(dataset):
    msgs = _rosbags_messages(dataset / 'bag')
    stamp, img = msgs['/cam0/image_raw'][3]
    assert img.encoding == 'rgb8' and (img.width, img.height) == (128, 72)
    png = cv2.imread(str(dataset / 'mav0' / 'cam0' / 'data' / f'{stamp}.png'))
    np.testing.assert_array_equal(img.data.reshape(72, 128, 3), png[:, :, ::-1])
    stamp, depth = msgs['/cam0/depth'][3]
    assert depth.encoding == '32FC1' and depth.step == 128 * 4
    raw = cv2.imread(str(dataset / 'mav0' / 'cam0_depth' / 'data' / f'{stamp}.png'),
                     cv2.IMREAD_UNCHANGED)
    metres = depth.data.view(np.float32).reshape(72, 128)
    assert np.all(np.isnan(metres[0, :5]))
    valid = raw > 0
    np.testing.assert_array_equal(metres[valid], raw[valid].astype(np.float32) / 256.0)
    info = msgs['/cam0/camera_info'][3][1]
    assert info.header.frame_id == 'cam0_optical' and info.k[0] == pytest.approx(65.70048309)


def test_static_tf_equals_the_mounts(dataset):
    msgs = _rosbags_messages(dataset / 'bag')
    tfs = {(t.header.frame_id, t.child_frame_id): t.transform
           for t in msgs['/tf_static'][0][1].transforms}
    assert set(tfs) == {('base_link', 'imu0'), ('base_link', 'pressure0'),
                        ('base_link', 'cam0'), ('cam0', 'cam0_optical')}
    resolved = yaml.safe_load((dataset / 'scenario.resolved.yaml').read_text())
    sensors = resolved['vehicles'][0]['sensors']

    def matrix(t):
        q = np.array([t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z])
        out = np.eye(4)
        out[:3, :3] = quaternion_wxyz_matrix(q)
        out[:3, 3] = [t.translation.x, t.translation.y, t.translation.z]
        return out

    for name, cfg in (('imu0', sensors['imu'][0]), ('pressure0', sensors['pressure'][0])):
        np.testing.assert_allclose(matrix(tfs[('base_link', name)])[:3, :3],
                                   cfg['mount']['rotation']['matrix'], atol=1e-12)
        np.testing.assert_allclose(matrix(tfs[('base_link', name)])[:3, 3],
                                   cfg['mount']['translation_m'], atol=1e-15)
    optical = matrix(tfs[('base_link', 'cam0')]) @ matrix(tfs[('cam0', 'cam0_optical')])
    np.testing.assert_allclose(optical[:3, :3], sensors['cameras'][0]['mount']['rotation']
                               ['matrix'], atol=1e-12)
    np.testing.assert_allclose(optical[:3, 3], sensors['cameras'][0]['mount']['translation_m'],
                               atol=1e-15)
    # the ground truth moves a frame of its own (REP-105: the estimator owns base_link)
    tf0 = msgs['/tf'][0][1].transforms[0]
    assert (tf0.header.frame_id, tf0.child_frame_id) == ('world', 'base_link_gt')


def _parents(msgs: dict, extra: list[tuple[str, str]]) -> dict[str, set[str]]:
    """child -> every parent frame any /tf or /tf_static message (or ``extra``) gives it."""
    parents: dict[str, set[str]] = {}
    for topic in ('/tf', '/tf_static'):
        for _, msg in msgs.get(topic, []):
            for t in msg.transforms:
                parents.setdefault(t.child_frame_id, set()).add(t.header.frame_id)
    for parent, child in extra:
        parents.setdefault(child, set()).add(parent)
    return parents


def _roots(parents: dict[str, set[str]]) -> set[str]:
    frames = set(parents) | {p for ps in parents.values() for p in ps}
    return {f for f in frames if f not in parents}


def test_an_estimators_odom_tree_joins_the_bag_without_a_second_parent(dataset, tmp_path):
    """Replayed with a VIO stack that publishes odom -> base_link, tf stays a forest."""
    msgs = _rosbags_messages(dataset / 'bag')
    assert all(t.child_frame_id != 'base_link' for _, m in msgs['/tf'] for t in m.transforms)
    assert msgs['/tf'][0][0] == msgs['/imu0'][0][0]             # the first stamp: the start
    parents = _parents(msgs, [('odom', 'base_link')])
    assert all(len(p) == 1 for p in parents.values()), parents
    assert _roots(parents) == {'world', 'odom'}                  # one root per tree
    # asked for: the ground truth drives base_link (then an estimator's odom would clash)
    out = tmp_path / 'bl'
    assert main(['-q', 'convert', str(dataset), str(out), '--ground-truth-tf', 'base_link']) == 0
    old = _rosbags_messages(out)
    assert {t.child_frame_id for _, m in old['/tf'] for t in m.transforms} == {'base_link'}
    assert len(_parents(old, [('odom', 'base_link')])['base_link']) == 2
    none = tmp_path / 'none'
    assert main(['-q', 'convert', str(dataset), str(none), '--ground-truth-tf', 'none']) == 0
    assert '/tf' not in _rosbags_messages(none) and '/ground_truth/pose' in old


def test_mcap_reader_with_ros2_decoder_decodes_every_message(dataset):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    bag = dataset / 'bag'
    mcap_file = next(bag.glob('*.mcap'))
    counts: dict[str, int] = {}
    with open(mcap_file, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary.statistics.chunk_count >= 1
        for _, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == '/imu0' and counts[channel.topic] == 1:
                assert decoded.header.frame_id == 'imu0'
                assert decoded.header.stamp.sec * 10 ** 9 + decoded.header.stamp.nanosec \
                    == message.log_time
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert meta['uw_dataset']['seed'] == '3' and len(meta['uw_dataset']['scenario_sha256']) == 64
    expected = yaml.safe_load((bag / 'metadata.yaml').read_text())
    assert counts == {t['topic_metadata']['name']: t['message_count'] for t in
                      expected['rosbag2_bagfile_information']['topics_with_message_count']}


def test_chunk_crcs_are_computed(dataset):
    from mcap.reader import make_reader
    mcap_file = next((dataset / 'bag').glob('*.mcap'))
    with open(mcap_file, 'rb') as stream:
        reader = make_reader(stream, validate_crcs=True)
        n = sum(1 for _ in reader.iter_messages())
    assert n > 100
    # and a flipped byte inside a chunk is detected
    data = bytearray(mcap_file.read_bytes())
    data[len(data) // 3] ^= 0xFF
    broken = mcap_file.with_name('broken.mcap')
    broken.write_bytes(bytes(data))
    with open(broken, 'rb') as stream, pytest.raises(Exception):
        for _ in make_reader(stream, validate_crcs=True).iter_messages():
            pass
    broken.unlink()


def test_info_summarises_the_bag(dataset, capsys):
    assert main(['info', str(dataset / 'bag')]) == 0
    out = capsys.readouterr().out
    assert '/imu0 ' in out and 'sensor_msgs/msg/Imu' in out and '200.000' in out
    assert '/cam0/image_raw' in out and '10.000' in out


def test_existing_bag_is_refused_and_topic_selection(dataset, tmp_path, capsys):
    assert main(['bag', str(dataset)]) == 2
    assert 'bag already exists' in capsys.readouterr().err
    before = (dataset / 'bag' / 'metadata.yaml').read_bytes()
    assert main(['bag', str(dataset), '--overwrite', '--topics', '/nope']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'unknown topic /nope' in err[0]
    assert (dataset / 'bag' / 'metadata.yaml').read_bytes() == before   # old bag intact


def test_kill_9_during_bag_writing_then_rerun(dataset, tmp_path):
    import shutil
    out = tmp_path / 'copy'
    shutil.copytree(dataset, out)
    shutil.rmtree(out / 'bag')
    images = out / 'mav0' / 'cam0' / 'data'
    for png in images.glob('*.png'):                    # bigger images: a slower write
        cv2.imwrite(str(png), np.random.default_rng(1).integers(0, 256, (720, 1280, 3),
                                                                dtype=np.uint8))
    proc = subprocess.Popen([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'bag',
                             str(out), '--compression', 'none'])
    deadline = time.monotonic() + 60
    while not list(out.glob('.bag.partial-*')) and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.3)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / 'bag').exists()                   # nothing that looks complete
    assert all(not (p / 'metadata.yaml').exists() for p in out.glob('.bag.partial-*'))
    assert main(['-q', 'bag', str(out), '--compression', 'none']) == 0
    assert not list(out.glob('.bag.partial-*'))
    assert main(['info', str(out / 'bag')]) == 0


def test_topic_selection_writes_only_those(dataset, tmp_path):
    from uw_dataset.io.bag.export import build_bag
    counts = build_bag(dataset, tmp_path / 'sel', select=['/imu0', '/tf_static'],
                       rename={'/imu0': '/vehicle/imu'})
    assert set(counts) == {'/vehicle/imu', '/tf_static'}
    meta = yaml.safe_load((tmp_path / 'sel' / 'metadata.yaml').read_text())
    names = [t['topic_metadata']['name'] for t in
             meta['rosbag2_bagfile_information']['topics_with_message_count']]
    assert sorted(names) == ['/tf_static', '/vehicle/imu']


def test_bad_dataset_input_is_one_line_error_with_file_and_line(dataset, tmp_path, capsys):
    import shutil
    out = tmp_path / 'broken'
    shutil.copytree(dataset, out)
    shutil.rmtree(out / 'bag')
    path = out / 'mav0' / 'pressure0' / 'data.csv'
    lines = path.read_text().splitlines()
    lines[7] = lines[7].replace(',', ';', 1)
    path.write_text('\n'.join(lines) + '\n')
    assert main(['bag', str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f'{path}:8: malformed row' in err[0]
    assert not (out / 'bag').exists() and not list(out.glob('.bag.partial-*'))
    shutil.rmtree(out / 'mav0' / 'imu0')
    assert main(['bag', str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert 'no imu0/data.csv' in err


def test_info_on_a_broken_bag_is_one_line_error(tmp_path, capsys):
    (tmp_path / 'b').mkdir()
    (tmp_path / 'b' / 'metadata.yaml').write_text('junk\n')
    assert main(['info', str(tmp_path / 'b')]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'cannot read bag' in err[0]

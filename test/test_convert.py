# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset convert``: ROS 1 via rosbags (read back by evo), EuRoC <-> bag."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from uw_dataset.cli.main import main

pytest.importorskip('rosbags', reason='rosbags not installed')
cv2 = pytest.importorskip('cv2')
CONFIG = Path(__file__).resolve().parents[1] / 'config'


@pytest.fixture(scope='module')
def bag(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp('conv') / 'out'
    assert main(['-q', 'simulate', str(CONFIG / 'waypoints_single.yaml'), '-o', str(out)]) == 0
    assert main(['-q', 'bag', str(out)]) == 0
    return out


def test_ros1_bag_is_read_by_evo(bag, tmp_path):
    file_interface = pytest.importorskip('evo.tools.file_interface')
    from rosbags.rosbag1 import Reader
    dst = tmp_path / 'seq.bag'
    assert main(['-q', 'convert', str(bag / 'bag'), str(dst)]) == 0
    with Reader(dst) as reader:
        traj = file_interface.read_bag_trajectory(reader, '/ground_truth/pose')
    tum = np.loadtxt(bag / 'tum' / 'mav0_base_link.txt')
    assert traj.num_poses == tum.shape[0]
    np.testing.assert_allclose(traj.positions_xyz, tum[:, 1:4], atol=1e-12)
    np.testing.assert_allclose(traj.timestamps, tum[:, 0], atol=1e-9)


# ROS 1's own md5 of the types rosbags' Noetic store lacks (tf2_msgs' generated
# TFMessage._md5sum, as Debian's python3-tf2-msgs prints it)
ROS1_MD5 = {'tf2_msgs/msg/TFMessage': '94810edda583a504dfda3829e70d7eec'}


def test_ros1_bag_has_ros1_noetic_types_and_field_names(bag, tmp_path):
    """A ROS 1 subscriber drops a connection whose md5 is not ROS 1's (CameraInfo's d/D)."""
    from rosbags.rosbag1 import Reader
    from rosbags.typesys import Stores, get_typestore
    noetic = get_typestore(Stores.ROS1_NOETIC)
    dst = tmp_path / 'seq.bag'
    assert main(['-q', 'convert', str(bag / 'bag'), str(dst)]) == 0
    with Reader(dst) as reader:
        types = {c.msgtype for c in reader.connections}
        assert {'sensor_msgs/msg/CameraInfo', 'sensor_msgs/msg/Imu',
                'tf2_msgs/msg/TFMessage'} <= types, types
        for conn in reader.connections:
            if conn.msgtype in noetic.fielddefs:
                msgdef, md5 = noetic.generate_msgdef(conn.msgtype, ros_version=1)
                assert (conn.msgdef.data, conn.digest) == (msgdef, md5), conn.topic
            else:
                assert conn.digest == ROS1_MD5[conn.msgtype], conn.topic
        assert {c.topic: c.ext.latching for c in reader.connections}['/tf_static'] == 1
        info = [c for c in reader.connections if c.topic == '/cam0/camera_info'][0]
        _, _, raw = next(reader.messages(connections=[info]))
    msg = noetic.deserialize_ros1(raw, 'sensor_msgs/msg/CameraInfo')
    sensor = (bag / 'mav0' / 'cam0' / 'sensor.yaml').read_text()
    fu = float(sensor.split('intrinsics: [')[1].split(',')[0])
    assert msg.K[0] == msg.P[0] == fu and msg.K[8] == 1.0 and msg.R[0] == 1.0
    assert len(msg.D) == 5 and msg.header.frame_id == 'cam0_optical'


def test_bag_to_euroc_and_back(bag, tmp_path):
    euroc = tmp_path / 'euroc'
    assert main(['-q', 'convert', str(bag / 'bag'), str(euroc)]) == 0
    for folder in ('imu0', 'imu0_clean', 'pressure0', 'state_groundtruth_estimate0'):
        assert (euroc / 'mav0' / folder / 'data.csv').exists(), folder
    ours = np.loadtxt(bag / 'mav0' / 'imu0' / 'data.csv', delimiter=',', comments='#')
    back = np.loadtxt(euroc / 'mav0' / 'imu0' / 'data.csv', delimiter=',', comments='#')
    np.testing.assert_allclose(ours, back, rtol=1e-15, atol=0)   # 16-digit text, twice
    gt = np.loadtxt(bag / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv', delimiter=',',
                    comments='#')
    gt_back = np.loadtxt(euroc / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv',
                         delimiter=',', comments='#')
    # identity imu0 mount: base_link ground truth = imu0 ground truth, velocity included
    np.testing.assert_allclose(gt_back[:, :11], gt[:, :11], atol=1e-12)
    again = tmp_path / 'again'
    assert main(['-q', 'convert', str(euroc), str(again), '--topics', '/imu0',
                 '--rename', '/imu0:/sensors/imu']) == 0
    from rosbags.highlevel import AnyReader
    with AnyReader([again]) as reader:
        assert [c.topic for c in reader.connections] == ['/sensors/imu']
        assert reader.message_count == ours.shape[0]


def _real_euroc(root: Path) -> Path:
    """A miniature sequence in the layout (and header spellings) EuRoC ships."""
    mav = root / 'mav0'
    (mav / 'imu0').mkdir(parents=True)
    stamps = 1403636579758555392 + np.arange(50, dtype=np.int64) * 5_000_000
    with open(mav / 'imu0' / 'data.csv', 'w') as f:
        f.write('#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],'
                'a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\r\n')
        for s in stamps:
            f.write(f'{s},-0.0991,0.1382,0.0251,8.1125,-0.0122,-2.0385\r\n')
    (mav / 'imu0' / 'sensor.yaml').write_text(
        '#Default imu sensor yaml file\nsensor_type: imu\ncomment: VI-Sensor IMU (ADIS16448)\n'
        'T_BS:\n  cols: 4\n  rows: 4\n  data: [1.0, 0.0, 0.0, 0.0,\n         0.0, 1.0, 0.0, 0.0,\n'
        '         0.0, 0.0, 1.0, 0.0,\n         0.0, 0.0, 0.0, 1.0]\nrate_hz: 200\n'
        'gyroscope_noise_density: 1.6968e-04\ngyroscope_random_walk: 1.9393e-05\n'
        'accelerometer_noise_density: 2.0000e-3\naccelerometer_random_walk: 3.0000e-3\n')
    (mav / 'cam0' / 'data').mkdir(parents=True)
    with open(mav / 'cam0' / 'data.csv', 'w') as f:
        f.write('#timestamp [ns],filename\n')
        for s in stamps[::10]:
            f.write(f'{s},{s}.png\n')
            cv2.imwrite(str(mav / 'cam0' / 'data' / f'{s}.png'),
                        np.full((48, 75), 128, dtype=np.uint8))
    (mav / 'cam0' / 'sensor.yaml').write_text(
        '#Default Camera sensor yaml file\nsensor_type: camera\ncomment: VI-Sensor cam0\n'
        'T_BS:\n  cols: 4\n  rows: 4\n  data: [0.0148655429818, -0.999880929698, 0.00414029679422,'
        ' -0.0216401454975,\n         0.999557249008, 0.0149672133247, 0.025715529948, '
        '-0.064676986768,\n         -0.0257744366974, 0.00375618835797, 0.999660727178, '
        '0.00981073058949,\n         0.0, 0.0, 0.0, 1.0]\nrate_hz: 20\nresolution: [75, 48]\n'
        'camera_model: pinhole\nintrinsics: [458.654, 457.296, 367.215, 248.375]\n'
        'distortion_model: radial-tangential\n'
        'distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n')
    return root


def test_real_euroc_layout_converts_to_a_bag(tmp_path):
    src = _real_euroc(tmp_path / 'MH_01_easy')
    dst = tmp_path / 'MH_01_easy_bag'
    assert main(['-q', 'convert', str(src), str(dst)]) == 0
    from rosbags.highlevel import AnyReader
    with AnyReader([dst]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        image = next(reader.deserialize(raw, c.msgtype)
                     for c, _, raw in reader.messages() if c.topic == '/cam0/image_raw')
    assert counts['/imu0'] == 50 and counts['/cam0/image_raw'] == 5
    assert image.encoding == 'mono8' and image.width == 75


def test_convert_bad_input(bag, tmp_path, capsys):
    exists = tmp_path / 'there'
    exists.mkdir()
    assert main(['convert', str(bag / 'bag'), str(exists)]) == 2
    assert 'exists; refusing to overwrite' in capsys.readouterr().err
    assert main(['convert', str(bag / 'bag'), str(tmp_path / 'x.bag'), '--topics', '/nope']) == 2
    assert 'unknown topic /nope' in capsys.readouterr().err
    assert main(['convert', str(bag / 'bag'), str(tmp_path / 'y'), '--rename', 'imu0']) == 2
    assert '--rename imu0: expected OLD:NEW' in capsys.readouterr().err
    assert main(['convert', str(tmp_path), str(tmp_path / 'z')]) == 1
    assert 'neither a rosbag2 bag' in capsys.readouterr().err


def test_bag_to_euroc_puts_ground_truth_in_the_imu_frame_and_round_trips(tmp_path):
    """An IMU on a lever arm with noise: EuRoC ground truth is the IMU's, every topic returns."""
    from helpers import assert_same_bags
    import yaml
    data = yaml.safe_load((CONFIG / 'imu_lever_arm.yaml').read_text())
    data['sensors']['imu'][0]['noise'] = 'adis16448'
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(data))
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(out)]) == 0
    assert main(['-q', 'bag', str(out)]) == 0
    euroc, again = tmp_path / 'euroc', tmp_path / 'again'
    assert main(['-q', 'convert', str(out / 'bag'), str(euroc)]) == 0
    gt = np.loadtxt(out / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv', delimiter=',')
    back = np.loadtxt(euroc / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv',
                      delimiter=',')
    assert np.abs(gt[:, 1:4] - gt[0, 1:4]).max() > 0.1         # it moves
    np.testing.assert_allclose(back[:, :4], gt[:, :4], atol=1e-9)
    sign = np.sign(np.sum(back[:, 4:8] * gt[:, 4:8], axis=1))[:, None]
    np.testing.assert_allclose(back[:, 4:8] * sign, gt[:, 4:8], atol=1e-12)
    np.testing.assert_allclose(back[:, 8:11], gt[:, 8:11], atol=1e-9)
    assert main(['-q', 'convert', str(euroc), str(again)]) == 0
    assert_same_bags(out / 'bag', again)


def _one_line_error(capsys, args) -> str:
    code = main(args)
    err = capsys.readouterr().err
    assert code in (1, 2), (args, code)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('uw-dataset: error: '), err
    return lines[0]


def _broken_inputs(bag: Path, root: Path) -> list[Path]:
    """Random bytes under every bag name, truncated bags, and a truncated EuRoC folder."""
    import shutil
    rng = np.random.default_rng(7)
    out = []
    for name in ('rnd.bag', 'rnd.mcap', 'rnd.db3', 'rnd.yaml'):
        (root / name).write_bytes(rng.bytes(300))
        out.append(root / name)
    folder = root / 'rnd_bag'
    folder.mkdir()
    (folder / 'metadata.yaml').write_bytes(rng.bytes(300))
    (folder / 'rnd_bag_0.mcap').write_bytes(rng.bytes(3000))
    out.append(folder)
    mcap = next((bag / 'bag').glob('*.mcap'))
    size = mcap.stat().st_size
    for k, cut in enumerate([8, 100, size // 3, size // 2, size - 40]):
        copy = root / f'cut{k}'
        shutil.copytree(bag / 'bag', copy)
        with open(copy / mcap.name, 'r+b') as stream:
            stream.truncate(cut)
        out.append(copy)
    meta = root / 'cut_meta'
    shutil.copytree(bag / 'bag', meta)
    text = (meta / 'metadata.yaml').read_text()
    (meta / 'metadata.yaml').write_text(text[:len(text) // 2])
    out.append(meta)
    for k, cut in enumerate([10, 1000]):
        euroc = root / f'euroc_cut{k}'
        shutil.copytree(bag / 'mav0', euroc / 'mav0')
        data = euroc / 'mav0' / 'imu0' / 'data.csv'
        data.write_bytes(data.read_bytes()[:cut] + rng.bytes(50))
        out.append(euroc)
    return out


def test_info_and_convert_never_show_a_traceback(bag, tmp_path, capsys):
    """Every broken input: one error line, exit 1 or 2, nothing under the destination."""
    broken = tmp_path / 'broken'
    broken.mkdir()
    for path in _broken_inputs(bag, broken):
        if not path.name.startswith('euroc'):
            _one_line_error(capsys, ['info', str(path)])
        for to in ('euroc', 'ros1', 'bag'):
            dst = tmp_path / f'dst_{path.name}_{to}{".bag" if to == "ros1" else ""}'
            line = _one_line_error(capsys, ['convert', str(path), str(dst), '--to', to])
            assert not dst.exists(), line
    assert sorted(p.name for p in tmp_path.iterdir()) == ['broken']


def test_block_decoding_gives_rosbags_own_values_bit_for_bit(bag):
    """io/bag/cdr_arrays.py reads the fixed-layout topics with numpy: the same numbers.

    Every IMU, pressure, magnetometer, pose and odometry topic of the bag: the stamps and
    each float64 field equal rosbags' deserialisation of the same message, bit for bit;
    a topic whose frame ids differ falls back (None).
    """
    from rosbags.highlevel import AnyReader

    from uw_dataset.io.bag.cdr_arrays import FIXED_TYPES, decode_fixed
    checked = 0
    with AnyReader([bag / 'bag']) as reader:
        for conn in reader.connections:
            if conn.msgtype not in FIXED_TYPES:
                continue
            raws = [bytes(raw) for _, _, raw in reader.messages(connections=[conn])]
            stamps, block = decode_fixed(raws, conn.msgtype)
            msgs = [reader.deserialize(raw, conn.msgtype) for raw in raws]
            assert stamps.tolist() == [m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec
                                       for m in msgs]
            assert np.array_equal(block.view(np.uint64),
                                  np.array([_floats(m) for m in msgs]).view(np.uint64))
            checked += 1
            mixed = raws[:1] + [raws[1].replace(b'imu0', b'imuX')] \
                if conn.msgtype.endswith('/Imu') else None
            if mixed is not None:
                assert decode_fixed(mixed, conn.msgtype) is None
    assert checked >= 5


@pytest.mark.parametrize('frame, child', [('world', 'base_link'), ('w', 'mav1/base_link'),
                                          ('mav1/world', 'x'), ('abcdefg', 'imu0_')])
def test_the_recorders_tf_bytes_are_rosbags_own(frame, child):
    """io/bag/cdr_tf.py: the /tf of a pose, from its CDR bytes, is what rosbags serialises.

    Frame names of every length modulo 8 (the CDR padding before the float64 block).
    """
    from uw_dataset.base.rotations import quaternion_wxyz_matrix
    from uw_dataset.io.bag import messages as rm
    from uw_dataset.io.bag.cdr_tf import tf_from_pose_cdr
    f, rng = rm.RosbagsFactory(), np.random.default_rng(len(frame) * 7 + len(child))
    q = rng.normal(size=4)
    pose = rm.pose_stamped_msg(f, 1_798_000_000_123_456_789, frame,
                               quaternion_wxyz_matrix(q / np.linalg.norm(q)), rng.normal(size=3))
    data = bytes(f.typestore.serialize_cdr(pose, 'geometry_msgs/msg/PoseStamped'))
    p = pose.pose.position
    transform = f.make('geometry_msgs/msg/TransformStamped', header=pose.header,
                       child_frame_id=child, transform=f.make(
                           'geometry_msgs/msg/Transform', rotation=pose.pose.orientation,
                           translation=f.make('geometry_msgs/msg/Vector3', x=p.x, y=p.y,
                                              z=p.z)))
    want = bytes(f.typestore.serialize_cdr(rm.tf_msg(f, [transform]), 'tf2_msgs/msg/TFMessage'))
    assert tf_from_pose_cdr(data, child) == want
    assert tf_from_pose_cdr(b'\x00\x00' + data[2:], child) is None      # big endian: no


def _floats(msg) -> list[float]:
    """Every float64 of a fixed-layout message after its header, in CDR order."""
    vec = lambda v: [v.x, v.y, v.z]                       # noqa: E731
    quat = lambda q: [q.x, q.y, q.z, q.w]                 # noqa: E731
    name = type(msg).__name__
    if name.endswith('Imu'):
        return [*quat(msg.orientation), *msg.orientation_covariance,
                *vec(msg.angular_velocity), *msg.angular_velocity_covariance,
                *vec(msg.linear_acceleration), *msg.linear_acceleration_covariance]
    if name.endswith('FluidPressure'):
        return [msg.fluid_pressure, msg.variance]
    if name.endswith('MagneticField'):
        return [*vec(msg.magnetic_field), *msg.magnetic_field_covariance]
    if name.endswith('PoseStamped'):
        return [*vec(msg.pose.position), *quat(msg.pose.orientation)]
    twist = msg.twist.twist
    return [*vec(msg.pose.pose.position), *quat(msg.pose.pose.orientation),
            *msg.pose.covariance, *vec(twist.linear), *vec(twist.angular),
            *msg.twist.covariance]


def test_a_bag_of_two_vehicles_converts_to_one_folder_each(tmp_path):
    """/mav<id>/... topics go to mav<id>/, each vehicle's streams and ground truth as written."""
    import yaml

    from uw_dataset.config.scenario import load_scenario, scenario_to_dict
    base = scenario_to_dict(load_scenario(Path(__file__).parents[1] / 'config' /
                                          'waypoints_single.yaml'))
    base['sequence']['duration_s'] = 2.0
    second = yaml.safe_load(yaml.safe_dump(base['vehicles'][0]))
    second['id'] = '1'
    second['waypoints']['poses'] = second['waypoints']['poses'][:2]
    base['vehicles'].append(second)
    (tmp_path / 'two.yaml').write_text(yaml.safe_dump(base))
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(tmp_path / 'two.yaml'), '-o', str(out)]) == 0
    assert main(['-q', 'bag', str(out)]) == 0
    assert main(['-q', 'convert', str(out / 'bag'), str(tmp_path / 'back')]) == 0
    assert sorted(p.name for p in (tmp_path / 'back').iterdir()) == ['mav0', 'mav1']
    for mav in ('mav0', 'mav1'):
        for folder in ('imu0', 'pressure0', 'state_groundtruth_estimate0'):
            ours = np.loadtxt(out / mav / folder / 'data.csv', delimiter=',')
            back = np.loadtxt(tmp_path / 'back' / mav / folder / 'data.csv', delimiter=',')
            np.testing.assert_allclose(back[:, :8], ours[:, :8], atol=1e-9,
                                       err_msg=f'{mav}/{folder}')
        assert (tmp_path / 'back' / mav / 'cam0' / 'sensor.yaml').exists()


def test_messages_kept_by_the_bag_writer_export_as_the_file_does(bag, tmp_path, monkeypatch):
    """The recorder's export: the messages its BagWriter kept, not the file read back."""
    import filecmp

    from rosbags.highlevel import AnyReader

    from uw_dataset.io.bag.messages import RosbagsFactory
    from uw_dataset.io.bag.writer import SENSOR_QOS, BagWriter
    from uw_dataset.pipeline.convert import convert
    copy = tmp_path / 'copy'
    with AnyReader([bag / 'bag']) as reader, \
            BagWriter(copy, RosbagsFactory().typestore, keep_bytes=1 << 30) as writer:
        for conn in reader.connections:
            writer.add_topic(conn.topic, conn.msgtype, SENSOR_QOS)
        for conn, stamp, raw in reader.messages():
            writer.write_raw(conn.topic, stamp, raw)
        topics = {c.topic for c in reader.connections if c.msgcount}
    assert writer.kept is not None and set(writer.kept) == topics
    convert(copy, tmp_path / 'from_file', to='euroc')
    monkeypatch.setattr(AnyReader, 'messages', lambda *a, **k: pytest.fail('read the file'))
    convert(copy, tmp_path / 'from_memory', to='euroc', kept=writer.kept)
    monkeypatch.undo()

    def same(cmp: filecmp.dircmp) -> bool:
        equal = filecmp.cmpfiles(cmp.left, cmp.right, cmp.common_files, shallow=False)[0]
        return not (cmp.left_only or cmp.right_only) and len(equal) == len(cmp.common_files) \
            and all(same(sub) for sub in cmp.subdirs.values())
    assert same(filecmp.dircmp(tmp_path / 'from_file', tmp_path / 'from_memory'))
    # past its bound the writer keeps nothing: the export reads the file
    with BagWriter(tmp_path / 'small', RosbagsFactory().typestore, keep_bytes=100) as small:
        small.add_topic('/imu0', 'sensor_msgs/msg/Imu', SENSOR_QOS)
        for stamp in range(3):
            small.write_raw('/imu0', stamp, bytes(60))
    assert small.kept is None

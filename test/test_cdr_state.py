# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The vehicle state read from rclpy's CDR bytes, and the ground truth written as rosbags does."""
import numpy as np
import pytest

from uw_dataset.base.rotations import quaternion_wxyz_matrix, quaternion_wxyz_matrix_rows
from uw_dataset.io.bag import messages as rm
from uw_dataset.io.bag.cdr_state import decode_state, encode_state, fixed_messages

serialization = pytest.importorskip('rclpy.serialization')
traj = pytest.importorskip('trajectory_msgs.msg')
geo = pytest.importorskip('geometry_msgs.msg')


def _state(frame: str, names: list[str], stamp_ns: int, rows: np.ndarray,
           offsets_ns: list[int]) -> bytes:
    """The vehicle's ~/state message as rclpy serialises it (see nodes._common.STATE_TOPIC)."""
    msg = traj.MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.joint_names = names
    for v, offset in zip(rows, offsets_ns):
        point = traj.MultiDOFJointTrajectoryPoint()
        point.transforms = [geo.Transform(
            translation=geo.Vector3(x=v[4], y=v[5], z=v[6]),
            rotation=geo.Quaternion(w=v[0], x=v[1], y=v[2], z=v[3]))]
        point.velocities = [geo.Twist(linear=geo.Vector3(x=v[7], y=v[8], z=v[9]),
                                      angular=geo.Vector3(x=v[10], y=v[11], z=v[12]))]
        point.accelerations = [geo.Twist(linear=geo.Vector3(x=v[13], y=v[14], z=v[15]),
                                         angular=geo.Vector3(x=v[16], y=v[17], z=v[18]))]
        point.time_from_start.sec, point.time_from_start.nanosec = divmod(offset, 1_000_000_000)
        msg.points.append(point)
    return serialization.serialize_message(msg)


@pytest.mark.parametrize('frame, names', [('world', ['base_link']), ('worl', ['b']),
                                          ('', []), ('w', ['mav1/base_link', 'x'])])
@pytest.mark.parametrize('count', [1, 2, 200])
def test_the_state_is_read_from_rclpys_bytes_with_every_value_and_stamp(frame, names, count):
    # frame ids of several lengths put the first point at both alignments (4 and 0 mod 8)
    rng = np.random.default_rng(count)
    rows = rng.normal(size=(count, 19))
    offsets = [5_000_000 * k + (1_500_000_000 if k == count - 1 else 0) for k in range(count)]
    stamps, decoded = decode_state(_state(frame, names, 73_000_000_123, rows, offsets))
    assert np.array_equal(decoded, rows)
    assert stamps.tolist() == [73_000_000_123 + o for o in offsets]


@pytest.mark.parametrize('frame, names', [('world', ('base_link',)), ('worl', ('b',)),
                                          ('', ()), ('w', ('mav1/base_link', 'x'))])
@pytest.mark.parametrize('count', [1, 2, 200])
def test_the_state_written_in_numpy_is_the_message_rclpy_reads(frame, names, count):
    # what the vehicle publishes: rclpy reads it as the message it would have serialised
    rng = np.random.default_rng(count)
    rows = rng.normal(size=(count, 19))
    stamps = 73_000_000_123 + 5_000_000 * np.arange(count) + np.where(
        np.arange(count) == count - 1, 2_000_000_000, 0)
    raw = encode_state(stamps, rows, frame, names)
    ours = serialization.deserialize_message(raw, traj.MultiDOFJointTrajectory)
    rclpys = _state(frame, list(names), int(stamps[0]), rows, [int(s - stamps[0]) for s in stamps])
    assert ours == serialization.deserialize_message(rclpys, traj.MultiDOFJointTrajectory)
    assert len(raw) == len(rclpys)
    back_stamps, back = decode_state(raw)
    assert np.array_equal(back, rows) and np.array_equal(back_stamps, stamps)


def test_a_state_of_another_layout_is_not_guessed():
    rows = np.ones((3, 19))
    raw = bytearray(_state('world', ['base_link'], 0, rows, [0, 1, 2]))
    msg = serialization.deserialize_message(bytes(raw), traj.MultiDOFJointTrajectory)
    msg.points[1].velocities = []               # a point without its velocity
    assert decode_state(serialization.serialize_message(msg)) is None
    assert decode_state(b'\x00\x00\x00\x00' + bytes(raw[4:])) is None     # big-endian CDR
    assert decode_state(bytes(raw[:-8])) is None                           # cut short
    empty = decode_state(_state('world', ['base_link'], 0, rows[:0], []))
    assert empty is not None and empty[0].size == 0


@pytest.mark.parametrize('world, base', [('world', 'base_link'), ('world', 'mav1/base_link'),
                                         ('w', 'b')])
def test_the_ground_truth_messages_are_the_bytes_rosbags_writes(world, base):
    f = rm.RosbagsFactory()
    rng = np.random.default_rng(1)
    stamps = np.array([1_735_689_600_000_000_000 + 5_000_000 * k for k in range(4)])
    rot = np.array([quaternion_wxyz_matrix(q / np.linalg.norm(q))
                    for q in rng.normal(size=(4, 4))])
    p, v, w, a, dw = (rng.normal(size=(4, 3)) for _ in range(5))
    poses = [rm.pose_stamped_msg(f, 0, world, r, p[0]).pose.orientation for r in rot]
    q = np.array([[o.x, o.y, o.z, o.w] for o in poses])
    pose = np.concatenate([p, q], axis=1)
    zeros = np.zeros((4, 36))
    ours = {'pose': fixed_messages(stamps, (world,), pose),
            'odom': fixed_messages(stamps, (world, base),
                                   np.concatenate([pose, zeros, v, w, zeros], axis=1)),
            'accel': fixed_messages(stamps, (base,), np.concatenate([a, dw], axis=1))}
    for k, stamp in enumerate(stamps.tolist()):
        accel = f.make('geometry_msgs/msg/AccelStamped', header=rm.header(f, stamp, base),
                       accel=f.make('geometry_msgs/msg/Accel', linear=rm.vector(f, a[k]),
                                    angular=rm.vector(f, dw[k])))
        theirs = {'pose': rm.pose_stamped_msg(f, stamp, world, rot[k], p[k]),
                  'odom': rm.odometry_msg(f, stamp, world, base, rot[k], p[k], v[k], w[k]),
                  'accel': accel}
        for name, msg in theirs.items():
            assert ours[name][k] == bytes(f.typestore.serialize_cdr(msg, msg.__msgtype__)), name


def test_the_batched_rotation_matrices_are_the_same_bits_as_one_at_a_time():
    q = np.random.default_rng(2).normal(size=(500, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    assert np.array_equal(quaternion_wxyz_matrix_rows(q),
                          np.array([quaternion_wxyz_matrix(row) for row in q]))


def test_records_are_a_uint8_multiarray_rclpy_reads_and_writes():
    from std_msgs.msg import MultiArrayDimension, UInt8MultiArray

    from uw_dataset.nodes._common import pack_records, unpack_records
    raws = [bytes([k]) * 12 for k in range(5)]
    msg = serialization.deserialize_message(pack_records(raws), UInt8MultiArray)
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [('messages', 5, 12)]
    assert bytes(msg.data) == b''.join(raws)
    theirs = UInt8MultiArray(data=b''.join(raws[:2]))
    theirs.layout.dim = [MultiArrayDimension(label='messages', size=2, stride=12)]
    assert unpack_records(serialization.serialize_message(theirs)) == raws[:2]
    assert unpack_records(pack_records([])) == []
    with pytest.raises(ValueError):
        pack_records([b'ab', b'abc'])

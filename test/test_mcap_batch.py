# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""io/bag/mcap_batch: many messages at once write the file mcap's add_message writes."""
from __future__ import annotations

import io

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from uw_dataset.io.bag.mcap_batch import add_messages


def _messages(n: int, seed: int) -> tuple[list[int], list[int], list[int], list[bytes]]:
    """Two channels interleaved, stamps not in order, sizes from 1 to 600 bytes."""
    rng = np.random.default_rng(seed)
    channels = [int(c) for c in rng.integers(1, 3, n)]
    stamps = [int(t) for t in rng.integers(0, 10 ** 12, n)]
    sequences = list(range(n))
    datas = [rng.bytes(int(k)) for k in rng.integers(1, 600, n)]
    return channels, stamps, sequences, datas


def _file(batches: list[int] | None, chunk_size: int, messages: tuple,
          chunking: bool = True) -> bytes:
    """The file of ``messages``: one add_message each (None) or add_messages in batches."""
    out = io.BytesIO()
    writer = Writer(out, chunk_size=chunk_size, compression=CompressionType.ZSTD,
                    use_chunking=chunking)
    writer.start(profile='ros2', library='test')
    schema = writer.register_schema(name='s', encoding='ros2msg', data=b'int8 x')
    for topic in ('/a', '/b'):
        writer.register_channel(topic=topic, message_encoding='cdr', schema_id=schema)
    channels, stamps, sequences, datas = messages
    if batches is None:
        for c, t, s, d in zip(*messages):
            writer.add_message(channel_id=c, log_time=t, data=d, publish_time=t, sequence=s)
    else:
        start = 0
        for size in batches:
            stop = min(start + size, len(datas))
            add_messages(writer, channels[start:stop], stamps[start:stop],
                         sequences[start:stop], datas[start:stop])
            start = stop
    writer.finish()
    return out.getvalue()


@pytest.mark.parametrize('chunk_size', [1, 700, 5000, 1 << 20])
def test_batches_write_the_bytes_of_one_message_at_a_time(chunk_size):
    """Chunk ends inside a batch, at its end, one message per chunk, one chunk in all."""
    messages = _messages(400, seed=chunk_size)
    one_by_one = _file(None, chunk_size, messages)
    for batches in ([400], [1] * 400, [7, 0, 93, 150, 150]):
        assert _file(batches, chunk_size, messages) == one_by_one, (chunk_size, batches)
    read = [(m.channel_id, m.log_time, m.sequence, m.data) for _, _, m in
            make_reader(io.BytesIO(one_by_one)).iter_messages(log_time_order=False)]
    assert read == list(zip(*messages))        # (and mcap's reader reads it all back)


def test_an_unchunked_writer_gets_add_message():
    messages = _messages(50, seed=3)
    unchunked = _file(None, 1000, messages, chunking=False)
    assert _file([20, 30], 1000, messages, chunking=False) == unchunked


def test_a_chunk_that_ends_exactly_at_its_size_ends_where_add_message_ends_it():
    """Records of 100 bytes: one of these chunk sizes is reached exactly, not passed."""
    n = 60
    messages = ([1 + k % 2 for k in range(n)], [10 ** 9 + k for k in range(n)], list(range(n)),
                [bytes([k]) * (100 - 31) for k in range(n)])
    for chunk_size in range(1000, 1100):
        assert _file([n], chunk_size, messages) == _file(None, chunk_size, messages), chunk_size

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Many messages into an ``mcap.writer.Writer`` at once: the file ``add_message`` writes.

mcap's writer builds each Message record with seven small writes and updates its chunk
index and statistics per message (~4.5 us a message here, most of the live recorder's
time). :func:`add_messages` packs the records of a batch in one pass and updates the same
state once per run of messages between two chunk ends, finishing each chunk after the
message that fills it, as ``add_message`` does: the bytes of the file are the same
(tested against ``add_message`` one by one). It uses the writer's private state; where
that is not what it expects (another mcap, an unchunked writer), and for a few messages,
it calls ``add_message``.
"""
from __future__ import annotations

import itertools
import struct
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ['add_messages']

_MESSAGE = 0x05                          # mcap Opcode.MESSAGE
# opcode, record length, channel id, sequence, log time, publish time (the data follows)
_HEAD = struct.Struct('<BQHIQQ')
_FIELDS = _HEAD.size - 9                 # the record's length counts what follows the 9
# fewer messages than this go one by one (a paced run's chunks of one sample: the batch's
# numpy costs more than it saves there)
_FEW = 8


def add_messages(writer: Any, channels: Sequence[int], stamps_ns: Sequence[int],
                 sequences: Sequence[int], datas: Sequence[bytes]) -> None:
    """Add messages in this order; log and publish time are the stamp.

    The same as ``writer.add_message(channel_id=c, log_time=t, publish_time=t, data=d,
    sequence=s)`` for each message in turn.
    """
    state = _state(writer) if len(datas) >= _FEW else None
    if state is None:
        for c, t, s, d in zip(channels, stamps_ns, sequences, datas):
            writer.add_message(channel_id=c, log_time=t, data=d, publish_time=t, sequence=s)
        return
    chunk, stats, limit, finalize = state
    sizes = np.fromiter((len(d) for d in datas), dtype=np.int64, count=len(datas))
    sizes += _HEAD.size
    start = 0
    while start < len(datas):
        ends = chunk.count + np.cumsum(sizes[start:])     # chunk size after each message
        over = np.flatnonzero(ends > limit)
        stop = start + (int(over[0]) + 1 if over.size else ends.size)
        _add_run(chunk, stats, channels[start:stop], stamps_ns[start:stop],
                 sequences[start:stop], datas[start:stop])
        finalize()                       # ends the chunk where add_message would have
        start = stop


def _state(writer: Any) -> tuple[Any, Any, int, Any] | None:
    """Return the writer's chunk builder, statistics, chunk size, chunk check (or None)."""
    try:
        chunk = writer._Writer__chunk_builder
        stats = writer._Writer__statistics
        limit = int(writer._Writer__chunk_size)
        finalize = writer._Writer__maybe_finalize_chunk
        chunk.record_writer._buffer.write   # noqa: B018 - the builder's stream
        chunk.message_indices, chunk.num_messages, stats.channel_message_counts  # noqa: B018
    except AttributeError:
        return None
    return (chunk, stats, limit, finalize) if chunk is not None else None


def _add_run(chunk: Any, stats: Any, channels: Sequence[int], stamps: Sequence[int],
             sequences: Sequence[int], datas: Sequence[bytes]) -> None:
    """Add messages that all go into the current chunk: records, index, statistics."""
    from mcap.records import MessageIndex
    head = _HEAD.pack
    records = b''.join(itertools.chain.from_iterable(
        (head(_MESSAGE, _FIELDS + len(d), c, s, t, t), d)
        for c, t, s, d in zip(channels, stamps, sequences, datas)))
    offset = chunk.count
    low, high = min(stamps), max(stamps)
    for c, t, d in zip(channels, stamps, datas):
        index = chunk.message_indices.get(c)
        if not index:
            index = chunk.message_indices[c] = MessageIndex(channel_id=c, records=[])
        index.records.append((t, offset))
        offset += _HEAD.size + len(d)
        stats.channel_message_counts[c] += 1
    chunk.message_start_time = low if chunk.num_messages == 0 else min(
        chunk.message_start_time, low)
    chunk.message_end_time = max(chunk.message_end_time, high)
    chunk.num_messages += len(datas)
    stats.message_start_time = low if stats.message_count == 0 else min(
        stats.message_start_time, low)
    stats.message_end_time = max(stats.message_end_time, high)
    stats.message_count += len(datas)
    chunk.record_writer.write(records)

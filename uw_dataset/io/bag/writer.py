# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""rosbag2 bags with MCAP storage, written with the ``mcap`` library.

What ``ros2 bag info/play`` (Jazzy) expects: a folder with ``metadata.yaml``
(version 9) and ``<name>_0.mcap`` whose schemas are ``ros2msg`` definitions,
channels ``cdr`` with ``offered_qos_profiles`` and ``topic_type_hash``
metadata. Unlike rosbags' writer, the ``mcap`` writer computes chunk CRCs and
compresses chunks (zstd, lz4 or none). A metadata record ``uw_dataset`` holds
the scenario hash, seed and package version.

Atomicity: the bag is written into ``.<name>.partial-<pid>`` next to the final
folder and renamed when complete, so a folder named like the bag, with a
``metadata.yaml``, only ever exists for a finished bag. Stale partial folders of
killed runs are removed by the next run.
"""
from __future__ import annotations

import dataclasses
import os
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from uw_dataset.errors import OutputError

__all__ = ['Qos', 'SENSOR_QOS', 'LATCHED_QOS', 'BagWriter', 'COMPRESSIONS']

COMPRESSIONS = ('zstd', 'lz4', 'none')
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}
_IMAGE = 'sensor_msgs/msg/Image'      # not kept in memory (BagWriter keep_bytes)


@dataclasses.dataclass(frozen=True)
class Qos:
    """The recorded (offered) QoS of a topic, as rosbag2 v9 metadata spells it."""

    reliability: str = 'reliable'
    durability: str = 'volatile'
    history: str = 'keep_last'
    depth: int = 100

    def as_dict(self) -> dict[str, Any]:
        """Return the rosbag2 metadata v9 mapping."""
        return {'history': self.history, 'depth': self.depth, 'reliability': self.reliability,
                'durability': self.durability, 'deadline': dict(_INFINITE),
                'lifespan': dict(_INFINITE), 'liveliness': 'automatic',
                'liveliness_lease_duration': dict(_INFINITE),
                'avoid_ros_namespace_conventions': False}


SENSOR_QOS = Qos()
# /tf_static must be replayed transient_local, or late static-tf subscribers get nothing
LATCHED_QOS = Qos(durability='transient_local', depth=1)


@dataclasses.dataclass
class _Topic:
    name: str
    msgtype: str
    qos: Qos
    channel_id: int
    count: int = 0


class BagWriter:
    """Write one rosbag2 MCAP bag; use as a context manager.

    Args:
        path: Final bag folder (must not exist unless ``overwrite``).
        typestore: rosbags type store (message definitions, CDR serialisation).
        compression: 'zstd', 'lz4' or 'none' (chunk compression).
        metadata: String key/values for the MCAP metadata record ``uw_dataset``.
        overwrite: Replace an existing bag once the new one is complete.
        keep_bytes: Also keep, in memory, the serialised messages of every topic but the
            images (:attr:`kept`), until they pass this many bytes (0: keep none); a
            reader of the finished bag can take them instead of reading the file.
    """

    def __init__(self, path: Path, typestore: Any, *, compression: str = 'zstd',
                 metadata: dict[str, str] | None = None, overwrite: bool = False,
                 keep_bytes: int = 0) -> None:
        if compression not in COMPRESSIONS:
            raise OutputError(f'compression must be one of {", ".join(COMPRESSIONS)}')
        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise OutputError(f'{self.path}: bag already exists')
        self.overwrite = overwrite
        self.typestore = typestore
        self.compression = compression
        self.metadata = metadata or {}
        self.partial = self.path.parent / f'.{self.path.name}.partial-{os.getpid()}'
        self._mcap = f'{self.path.name}_0.mcap'
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._start: int | None = None
        self._end: int | None = None
        self._count = 0
        self._keep_left = keep_bytes
        self.kept: dict[str, list[tuple[int, bytes]]] | None = {} if keep_bytes > 0 else None

    # -- lifecycle -----------------------------------------------------------
    def __enter__(self) -> 'BagWriter':
        from mcap.writer import CompressionType, Writer

        for stale in self.path.parent.glob(f'.{self.path.name}.partial-*'):
            shutil.rmtree(stale, ignore_errors=True)
        self.partial.mkdir(parents=True)
        self._file = open(self.partial / self._mcap_name, 'wb')
        kind = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}[self.compression]
        self._writer: Any = Writer(          # (mcap ships no annotations)
            self._file, compression=kind, chunk_size=4 * 1024 * 1024)
        from uw_dataset import __version__
        self._writer.start(profile='ros2', library=f'uw_dataset {__version__}')
        if self.metadata:
            self._writer.add_metadata('uw_dataset', {k: str(v) for k, v in
                                                     self.metadata.items()})
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is not None:
            self._file.close()
            shutil.rmtree(self.partial, ignore_errors=True)
            return
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        (self.partial / 'metadata.yaml').write_text(
            yaml.safe_dump(self._bag_metadata(), sort_keys=False, default_flow_style=False))
        if self.path.exists():           # overwrite: swap in the finished bag, then drop the old
            old = self.path.parent / f'.{self.path.name}.old-{os.getpid()}'
            os.replace(self.path, old)
            os.replace(self.partial, self.path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(self.partial, self.path)

    @property
    def _mcap_name(self) -> str:
        return self._mcap

    def retarget(self, path: Path) -> None:
        """Finish the bag under ``path`` instead (before ``__exit__``; must not exist).

        For a recording stopped before its end: a bag of its own name, so that the
        bag of a complete run is never one that stopped half way.
        """
        if Path(path).exists():
            raise OutputError(f'{path}: exists')
        self.path = Path(path)

    # -- writing -------------------------------------------------------------
    def add_topic(self, topic: str, msgtype: str, qos: Qos = SENSOR_QOS) -> None:
        """Register a topic before writing to it."""
        if topic in self._topics:
            raise ValueError(f'topic {topic} added twice')
        if msgtype not in self._schemas:
            msgdef, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
            self._schemas[msgtype] = self._writer.register_schema(
                name=msgtype, encoding='ros2msg', data=msgdef.encode())
        qos_yaml = yaml.safe_dump([qos.as_dict()], sort_keys=False).strip()
        channel = self._writer.register_channel(
            topic=topic, message_encoding='cdr', schema_id=self._schemas[msgtype],
            metadata={'offered_qos_profiles': qos_yaml,
                      'topic_type_hash': self.typestore.hash_rihs01(msgtype)})
        self._topics[topic] = _Topic(topic, msgtype, qos, channel)

    def write(self, topic: str, stamp_ns: int, msg: Any) -> None:
        """Serialise ``msg`` (a rosbags message) and write it at ``stamp_ns``."""
        self.write_raw(topic, stamp_ns, self.typestore.serialize_cdr(msg,
                                                                     self._topics[topic].msgtype))

    def write_many(self, messages: Sequence[tuple[str, int, bytes]]) -> None:
        """Write already serialised ``(topic, stamp_ns, data)`` messages in this order.

        The same file as :meth:`write_raw` for each in turn, in a fraction of the time
        (io/bag/mcap_batch.py).
        """
        from uw_dataset.io.bag.mcap_batch import add_messages
        if not messages:
            return
        entries = [self._topics[topic] for topic, _, _ in messages]
        stamps = [int(stamp) for _, stamp, _ in messages]
        datas = [bytes(data) for _, _, data in messages]
        sequences = []
        for entry in entries:
            sequences.append(entry.count)
            entry.count += 1
        add_messages(self._writer, [e.channel_id for e in entries], stamps, sequences, datas)
        for entry, stamp, data in zip(entries, stamps, datas):
            self._keep(entry, stamp, data)
        self._count += len(messages)
        low = min(stamps)
        self._start = low if self._start is None else min(self._start, low)
        high = max(stamps)
        self._end = high if self._end is None else max(self._end, high)

    def _keep(self, entry: _Topic, stamp_ns: int, data: bytes) -> None:
        """Keep a message in memory (:attr:`kept`) unless it is an image or past the bound."""
        if self.kept is None or entry.msgtype == _IMAGE:
            return
        self._keep_left -= len(data)
        if self._keep_left < 0:
            self.kept = None             # past the bound: readers read the file
        else:
            self.kept.setdefault(entry.name, []).append((stamp_ns, data))

    def write_raw(self, topic: str, stamp_ns: int, data: bytes | memoryview) -> None:
        """Write an already CDR-serialised message (e.g. from rclpy) at ``stamp_ns``."""
        entry = self._topics[topic]
        data = bytes(data)
        self._writer.add_message(channel_id=entry.channel_id, log_time=int(stamp_ns),
                                 publish_time=int(stamp_ns), data=data,
                                 sequence=entry.count)
        self._keep(entry, int(stamp_ns), data)
        entry.count += 1
        self._count += 1
        self._start = stamp_ns if self._start is None else min(self._start, stamp_ns)
        self._end = stamp_ns if self._end is None else max(self._end, stamp_ns)

    def _bag_metadata(self) -> dict[str, Any]:
        start = int(self._start or 0)
        duration = int((self._end or 0) - start)
        return {'rosbag2_bagfile_information': {
            'version': 9,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': self._count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.msgtype,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': [t.qos.as_dict()],
                                    'type_description_hash':
                                        self.typestore.hash_rihs01(t.msgtype)},
                 'message_count': t.count}
                for t in self._topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self._mcap_name],
            'files': [{'path': self._mcap_name,
                       'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration},
                       'message_count': self._count}],
            'custom_data': {k: str(v) for k, v in self.metadata.items()},
            'ros_distro': 'jazzy',
        }}

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Remove the render timings Blender writes into every EXR and PNG (stdlib only).

Cycles stores ``cycles.<layer>.render_time``, ``synchronization_time`` and
``total_time`` as string attributes (EXR header) or text chunks (PNG) even with
every metadata stamp off. They change with the machine's load, so two renders
with identical pixels gave different files (measured: identical pixels, one
attribute ``00:00.00`` vs ``00:00.01``). :func:`scrub_render_times` zeroes their
digits in place, keeping lengths (EXR) or recomputing the CRC (PNG), so equal
pixels give equal bytes.
"""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

__all__ = ['scrub_render_times']

_EXR_MAGIC = b'\x76\x2f\x31\x01'
_PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def _is_timing(name: bytes) -> bool:
    return name.startswith(b'cycles.') and name.endswith(b'_time')


def _zero_digits(value: bytes) -> bytes:
    return bytes(0x30 if 0x30 <= c <= 0x39 else c for c in value)


def _scrub_exr(data: bytearray) -> None:
    multipart = bool(struct.unpack_from('<I', data, 4)[0] & 0x1000)
    pos = 8
    while True:                           # one header per part, an empty one ends the list
        if data[pos] == 0:
            break
        while data[pos] != 0:             # attributes until the header's null byte
            name_end = data.index(0, pos)
            type_end = data.index(0, name_end + 1)
            size = struct.unpack_from('<i', data, type_end + 1)[0]
            value = type_end + 5
            if data[name_end + 1:type_end] == b'string' and _is_timing(bytes(data[pos:name_end])):
                data[value:value + size] = _zero_digits(bytes(data[value:value + size]))
            pos = value + size
        pos += 1
        if not multipart:
            break


def _scrub_png(data: bytes) -> bytes:
    out = bytearray(data[:8])
    pos = 8
    while pos < len(data):
        length = struct.unpack_from('>I', data, pos)[0]
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b'tEXt' and b'\x00' in body:
            key, value = body.split(b'\x00', 1)
            if _is_timing(key):
                body = key + b'\x00' + _zero_digits(value)
        out += struct.pack('>I', len(body)) + kind + body
        out += struct.pack('>I', zlib.crc32(kind + body) & 0xFFFFFFFF)
        pos += 12 + length
    return bytes(out)


def scrub_render_times(path: Path) -> None:
    """Zero the Cycles timing metadata of an EXR or PNG file in place."""
    path = Path(path)
    data = bytearray(path.read_bytes())
    if data[:4] == _EXR_MAGIC:
        _scrub_exr(data)
        path.write_bytes(bytes(data))
    elif data[:8] == _PNG_MAGIC:
        path.write_bytes(_scrub_png(bytes(data)))

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The header of a user's PLY terrain mesh, checked before Blender's importer sees it.

Blender 5.0's PLY importer aborts the whole process (``std::out_of_range`` from
``stoi``) on an element count past a C ``int``, and would try to allocate whatever a
header claims. Here the header is read as text: ``ply``, a known format, elements
with counts that fit and that the file's size can hold, known property types.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ['check_ply_header', 'MAX_PLY_HEADER_BYTES']

MAX_PLY_HEADER_BYTES = 1 << 20
FORMATS = ('ascii', 'binary_little_endian', 'binary_big_endian')
# bytes of each PLY scalar type (both spellings of the specification)
TYPE_BYTES = {'char': 1, 'uchar': 1, 'short': 2, 'ushort': 2, 'int': 4, 'uint': 4,
              'float': 4, 'double': 8, 'int8': 1, 'uint8': 1, 'int16': 2, 'uint16': 2,
              'int32': 4, 'uint32': 4, 'float32': 4, 'float64': 8}
MAX_COUNT = 2 ** 31 - 1


def check_ply_header(path: Path, size: int) -> None:
    """Raise ValueError (the reason) where the PLY header at ``path`` is not sound."""
    with open(path, 'rb') as stream:
        head = stream.read(MAX_PLY_HEADER_BYTES)
    end = head.find(b'end_header')
    if not head.startswith(b'ply') or end < 0:
        raise ValueError('not a PLY file (no "ply" ... "end_header" header in its first MiB)')
    try:
        lines = head[:end].decode('ascii').splitlines()
    except UnicodeDecodeError:
        raise ValueError('PLY header is not ASCII text') from None
    binary, minimum_bytes = False, 0
    for number, line in enumerate(lines[1:], start=2):
        words = line.split()
        if not words or words[0] in ('comment', 'obj_info'):
            continue
        if words[0] == 'format':
            if len(words) != 3 or words[1] not in FORMATS:
                raise ValueError(f'PLY header line {number}: unknown format {line[:60]!r}')
            binary = words[1] != 'ascii'
        elif words[0] == 'element':
            minimum_bytes += _element_bytes(words, number, binary)
        elif words[0] == 'property':
            _check_property(words, number)
        else:
            raise ValueError(f'PLY header line {number}: unknown keyword {words[0][:40]!r}')
    if minimum_bytes > size:
        raise ValueError(f'its header promises at least {minimum_bytes} bytes of data, the '
                         f'file has {size} (truncated, or counts that are not true)')


def _element_bytes(words: list[str], number: int, binary: bool) -> int:
    """Fewest bytes ``element NAME COUNT`` can take (1 per item: the smallest type)."""
    if len(words) != 3 or not words[2].isascii() or not words[2].isdigit():
        raise ValueError(f'PLY header line {number}: expected "element NAME COUNT"')
    count = int(words[2])
    if count > MAX_COUNT:
        raise ValueError(f'PLY header line {number}: {count} {words[1][:40]} elements is past '
                         f'{MAX_COUNT}')
    return count if binary else 2 * count           # ascii: a digit and a separator


def _check_property(words: list[str], number: int) -> None:
    if len(words) == 5 and words[1] == 'list':
        types = words[2:4]
    elif len(words) == 3:
        types = words[1:2]
    else:
        raise ValueError(f'PLY header line {number}: expected "property TYPE NAME" or '
                         '"property list COUNT_TYPE TYPE NAME"')
    for name in types:
        if name not in TYPE_BYTES:
            raise ValueError(f'PLY header line {number}: unknown property type {name[:40]!r}')

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Limits on the shape of files a user hands us (docs/reliability.md, "Input limits").

A file's depth, size and number of parts are attack surface as much as its values:
Python's ``json`` and PyYAML's composer recurse once per nesting level, so a document
of 3 000 ``[`` ends in a RecursionError long before any value is checked. The checks
here are iterative and run before a parser sees the text. Standard library only (the
Blender-side render job reader uses them).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

__all__ = ['Limits', 'LimitError', 'SCENARIO_LIMITS', 'DATA_FILE_LIMITS', 'JOB_LIMITS',
           'read_text_limited', 'read_user_text', 'check_json_shape', 'load_json_file',
           'read_data_csv']


class LimitError(ValueError):
    """A document is past one of its :class:`Limits` (the message names which)."""


@dataclass(frozen=True)
class Limits:
    """What a structured document (YAML, JSON) may hold.

    Attributes:
        max_bytes: File size.
        max_depth: Nesting of lists and mappings (the top-level mapping is depth 1).
        max_nodes: Scalars, lists and mappings, with every YAML alias counted as the
            whole subtree it stands for (so an alias bomb is past it at once).
        max_key_chars: Characters of one mapping key.
        max_string_chars: Characters of one scalar.
    """

    max_bytes: int
    max_depth: int = 64
    max_nodes: int = 1_000_000
    max_key_chars: int = 256
    max_string_chars: int = 65_536


# scenario files, the --slurm cluster file, sensor.yaml of a foreign EuRoC folder
SCENARIO_LIMITS = Limits(max_bytes=16 * 2 ** 20)
# per-line tables a user gives us (pilot.csv, a foreign data.csv): size only
DATA_FILE_LIMITS = Limits(max_bytes=2 * 2 ** 30)
# a render job (frames x cameras lists grow with the sequence) and a --set value
JOB_LIMITS = Limits(max_bytes=256 * 2 ** 20, max_nodes=20_000_000,
                    max_string_chars=1 * 2 ** 20)


def read_text_limited(path: Path, max_bytes: int) -> str:
    """Return a UTF-8 file's text, refusing one larger than ``max_bytes`` before reading.

    Raises:
        FileNotFoundError, OSError: as ``open`` does.
        UnicodeDecodeError: the bytes are not UTF-8.
        LimitError: the file is larger than ``max_bytes``.
    """
    with open(path, 'rb') as stream:
        size = os.fstat(stream.fileno()).st_size
        if size > max_bytes:
            raise LimitError(f'{_size_text(size)} is larger than the {_size_text(max_bytes)} '
                             'limit for this file')
        data = stream.read(max_bytes + 1)      # a file that grows while read stops here
    if len(data) > max_bytes:
        raise LimitError(f'larger than the {_size_text(max_bytes)} limit for this file')
    return data.decode('utf-8')


def read_user_text(path: Path, max_bytes: int, error: Callable[[str], Exception]) -> str:
    """Return a user's UTF-8 file within ``max_bytes``; every failure is ``error(one line)``.

    The line names the file: no such file, a folder, not UTF-8, past the limit, or the
    operating system's reason.
    """
    try:
        return read_text_limited(path, max_bytes)
    except FileNotFoundError:
        raise error(f'{path}: no such file') from None
    except IsADirectoryError:
        raise error(f'{path}: is a folder, not a file') from None
    except UnicodeDecodeError:
        raise error(f'{path}: not UTF-8 text') from None
    except LimitError as exc:
        raise error(f'{path}: past the input limits: {exc}') from None
    except OSError as exc:
        raise error(f'{path}: cannot read: {exc.strerror or exc}') from None


def _size_text(size: int) -> str:
    for unit, scale in (('GiB', 2 ** 30), ('MiB', 2 ** 20), ('KiB', 2 ** 10)):
        if size >= scale:
            return f'{size / scale:.3g} {unit}'
    return f'{size} bytes'


def check_json_shape(text: str, limits: Limits) -> None:
    """Refuse JSON text past ``limits`` (depth, size, string length) before ``json.loads``.

    One pass over the characters, strings skipped with their escapes; the count of
    nodes is approximated by commas plus brackets (an upper bound of the values).
    """
    if len(text) > limits.max_bytes:
        raise LimitError(f'{len(text)} characters is past the {limits.max_bytes} limit')
    depth = nodes = 0
    i, end = 0, len(text)
    while i < end:
        char = text[i]
        if char == '"':
            close = _string_end(text, i)
            if close - i - 1 > limits.max_string_chars:
                raise LimitError(f'a string longer than {limits.max_string_chars} characters')
            i = close
        elif char in '[{':
            depth += 1
            nodes += 1
            if depth > limits.max_depth:
                raise LimitError(f'nested deeper than {limits.max_depth} levels')
        elif char in ']}':
            depth -= 1
        elif char == ',':
            nodes += 1
        if nodes > limits.max_nodes:
            raise LimitError(f'more than {limits.max_nodes} values')
        i += 1


def _string_end(text: str, start: int) -> int:
    """Index of the quote that closes the JSON string opened at ``start`` (or the end)."""
    i = start + 1
    while True:
        quote = text.find('"', i)
        if quote < 0:
            return len(text)
        backslashes = 0
        while text[quote - 1 - backslashes] == '\\':
            backslashes += 1
        if backslashes % 2 == 0:
            return quote
        i = quote + 1


def load_json_file(path: Path, limits: Limits) -> object:
    """Return a JSON file's data within ``limits`` (its shape checked before ``json.loads``).

    Raises:
        OSError: as ``open`` does.
        ValueError: malformed JSON, not UTF-8, or past ``limits`` (:class:`LimitError`).
    """
    text = read_text_limited(path, limits.max_bytes)
    check_json_shape(text, limits)
    return json.loads(text)


def read_data_csv(path: Path) -> str:
    """Return a foreign ``data.csv`` (any per-line table) within :data:`DATA_FILE_LIMITS`.

    Raises:
        OSError, UnicodeDecodeError (a ValueError), LimitError: as :func:`read_text_limited`.
    """
    return read_text_limited(path, DATA_FILE_LIMITS.max_bytes)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Fast, deterministic CSV text for large float tables (numba-compiled).

Each float is written in the layout of C's ``%.16g``: 16 significant digits,
positional notation for decimal exponents -4 ... 15, otherwise ``1.25e-07``,
trailing zeros trimmed, ``-0.0`` as ``0``. The digits come from one float
scaling by a power of ten and integer arithmetic, so the last digit may differ
from a correctly rounded printf (measured: relative error below 7e-16, i.e. a few
units in the last place of the float64, small values included). The output is
byte-identical from run to run and about three times faster than
``numpy.savetxt``.
"""
from __future__ import annotations

import collections
import concurrent.futures
import os
import queue
from pathlib import Path
from typing import BinaryIO, Sequence

import numpy as np
from numpy.typing import NDArray
from numba import njit

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]
U8Array = NDArray[np.uint8]

__all__ = ['SIGNIFICANT_DIGITS', 'write_table', 'format_table', 'write_table_file',
           'read_table_file', 'read_first_column_ns', 'load_formatter']

SIGNIFICANT_DIGITS = 16
_ROW_CHUNK = 20_000
# sign, 16 digits, point, "e-308", separator; or sign, "0.000" and 16 digits
_MAX_VALUE_BYTES = 26
_MAX_INT_BYTES = 21
_MAX_THREADS = 8
_POW10 = np.array([10.0 ** i for i in range(309)])
_LOW = 10 ** 15
_HIGH = 10 ** 16


@njit(cache=True)
def _put_uint(buf: U8Array, pos: int, value: int) -> int:
    if value == 0:
        buf[pos] = 48
        return pos + 1
    start = pos
    while value > 0:
        buf[pos] = 48 + value % 10
        value //= 10
        pos += 1
    i = start
    j = pos - 1
    while i < j:
        tmp = buf[i]
        buf[i] = buf[j]
        buf[j] = tmp
        i += 1
        j -= 1
    return pos


@njit(cache=True)
def _g16_digits(mag: float, pow10: FloatArray, digits: IntArray) -> tuple[int, int]:
    """Fill ``digits`` with the 16 significant digits of ``mag`` > 0; return (n, exp).

    n: significant digits without trailing zeros; exp: the decimal exponent.
    """
    exp = int(np.floor(np.log10(mag)))
    shift = 15 - exp
    if shift >= 0:
        scaled = mag * pow10[shift] if shift <= 308 else mag * pow10[308] * pow10[shift - 308]
    else:
        scaled = mag / pow10[-shift]
    q = np.int64(np.floor(scaled + 0.5))
    if q >= 10000000000000000:
        q = (q + 5) // 10
        exp += 1
    elif q < 1000000000000000:
        # log10 rounded up across a power of ten: rescale by one digit
        exp -= 1
        shift += 1
        scaled = mag * pow10[shift] if shift >= 0 else mag / pow10[-shift]
        q = np.int64(np.floor(scaled + 0.5))
        if q >= 10000000000000000:
            q = (q + 5) // 10
            exp += 1
    for i in range(15, -1, -1):
        digits[i] = q % 10
        q //= 10
    n = 16
    while n > 1 and digits[n - 1] == 0:
        n -= 1
    return n, exp


@njit(cache=True)
def _put_positional(buf: U8Array, pos: int, digits: IntArray, n: int, exp: int) -> int:
    """Write digits[:n] x 10^exp without an exponent (-4 <= exp < 16), as %.16g does."""
    if exp >= 0:
        for i in range(exp + 1):
            buf[pos] = 48 + (digits[i] if i < n else 0)
            pos += 1
        if n > exp + 1:
            buf[pos] = 46
            pos += 1
            for i in range(exp + 1, n):
                buf[pos] = 48 + digits[i]
                pos += 1
        return pos
    buf[pos] = 48
    buf[pos + 1] = 46
    pos += 2
    for _ in range(-exp - 1):
        buf[pos] = 48
        pos += 1
    for i in range(n):
        buf[pos] = 48 + digits[i]
        pos += 1
    return pos


@njit(cache=True)
def _put_scientific(buf: U8Array, pos: int, digits: IntArray, n: int, exp: int) -> int:
    """Write digits[:n] x 10^exp as d.ddde+XX, as %.16g does."""
    buf[pos] = 48 + digits[0]
    pos += 1
    if n > 1:
        buf[pos] = 46
        pos += 1
        for i in range(1, n):
            buf[pos] = 48 + digits[i]
            pos += 1
    buf[pos] = 101
    pos += 1
    if exp < 0:
        buf[pos] = 45
        exp = -exp
    else:
        buf[pos] = 43
    pos += 1
    if exp < 10:
        buf[pos] = 48
        pos += 1
    return _put_uint(buf, pos, exp)


@njit(cache=True)
def _put_g16(buf: U8Array, pos: int, value: float, pow10: FloatArray,
             digits: IntArray) -> int:
    if value == 0.0:
        buf[pos] = 48
        return pos + 1
    if value < 0.0:
        buf[pos] = 45
        pos += 1
    n, exp = _g16_digits(abs(value), pow10, digits)
    if -4 <= exp < 16:
        return _put_positional(buf, pos, digits, n, exp)
    return _put_scientific(buf, pos, digits, n, exp)


@njit(cache=True)
def _put_seconds(buf: U8Array, pos: int, ns: int) -> int:
    if ns < 0:
        buf[pos] = 45
        pos += 1
        ns = -ns
    pos = _put_uint(buf, pos, ns // 1000000000)
    buf[pos] = 46
    pos += 1
    frac = ns % 1000000000
    divisor = 100000000
    while divisor > 0:
        buf[pos] = 48 + (frac // divisor) % 10
        divisor //= 10
        pos += 1
    return pos


@njit(cache=True, nogil=True)
def _format_rows(first: IntArray, values: FloatArray, buf: U8Array, pow10: FloatArray,
                 sep: int, seconds: bool) -> int:
    digits = np.empty(16, dtype=np.int64)
    pos = 0
    for r in range(values.shape[0]):
        v = first[r]
        if seconds:
            pos = _put_seconds(buf, pos, v)
        else:
            if v < 0:
                buf[pos] = 45
                pos += 1
                v = -v
            pos = _put_uint(buf, pos, v)
        for c in range(values.shape[1]):
            buf[pos] = sep
            pos += 1
            pos = _put_g16(buf, pos, values[r, c], pow10, digits)
        buf[pos] = 10
        pos += 1
    return pos


def load_formatter() -> None:
    """Load the compiled formatter now (numba's cache: ~0.4 s in a fresh process).

    The live recorder does it while it waits for the run, not when it exports.
    """
    format_table(np.zeros(1, dtype=np.int64), np.zeros((1, 1)))


def format_table(first: IntArray, values: FloatArray, *, separator: str = ',',
                 first_as_seconds: bool = False) -> bytes:
    """Return the rows (no header) as bytes; see :func:`write_table`."""
    import io
    stream = io.BytesIO()
    _write_rows(stream, first, values, separator, first_as_seconds)
    return stream.getvalue()


def _write_rows(stream: BinaryIO, first: IntArray, values: FloatArray, separator: str = ',',
                first_as_seconds: bool = False) -> None:
    first = np.ascontiguousarray(first, dtype=np.int64)
    values = np.ascontiguousarray(values, dtype=np.float64)
    if values.ndim != 2 or values.shape[0] != first.shape[0]:
        raise ValueError('values must be (N, M) with N = len(first)')
    if not np.all(np.isfinite(values)):
        raise ValueError('table holds NaN or infinite values')
    sep = ord(separator)
    cols = values.shape[1]
    size = _ROW_CHUNK * (_MAX_INT_BYTES + cols * _MAX_VALUE_BYTES + 1)
    starts = range(0, first.shape[0], _ROW_CHUNK)
    # the compiled formatter releases the GIL: format chunks on all cores, write in order
    workers = max(1, min(len(starts), os.cpu_count() or 1, _MAX_THREADS))
    buffers: queue.SimpleQueue[U8Array] = queue.SimpleQueue()
    for _ in range(workers + 1):
        buffers.put(np.empty(size, dtype=np.uint8))

    def format_chunk(start: int) -> tuple[U8Array, int]:
        buf = buffers.get()
        stop = min(start + _ROW_CHUNK, first.shape[0])
        return buf, _format_rows(first[start:stop], values[start:stop], buf, _POW10, sep,
                                 first_as_seconds)

    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        pending: collections.deque[concurrent.futures.Future[tuple[U8Array, int]]] = \
            collections.deque()
        for start in starts:
            pending.append(pool.submit(format_chunk, start))
            if len(pending) >= workers:
                buf, used = pending.popleft().result()
                stream.write(buf.data[:used])
                buffers.put(buf)
        while pending:
            buf, used = pending.popleft().result()
            stream.write(buf.data[:used])
            buffers.put(buf)


def write_table(stream: BinaryIO, header: Sequence[str] | str, first: IntArray,
                values: FloatArray) -> None:
    """Write ``header`` then one row per sample: an int64 column and float columns.

    Args:
        stream: Binary file object.
        header: Column names, written comma-separated as the first line, or the
            whole header line as one string.
        first: (N,) int64 first column (stamps in ns).
        values: (N, M) float64 columns.

    Raises:
        ValueError: On mismatched shapes or non-finite values.
    """
    line = header if isinstance(header, str) else ','.join(header)
    stream.write((line + '\n').encode('ascii'))
    _write_rows(stream, first, values)


def write_table_file(path: Path, header: Sequence[str] | str, first: IntArray,
                     values: FloatArray) -> None:
    """Write a table to ``path`` atomically (parent folders created)."""
    from uw_dataset.io.output import atomic_write

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda stream: write_table(stream, header, first, values))


def _read_fast(path: Path, columns: int, header: str | None) -> FloatArray | None:
    """Read the table with numpy's C parser; None where the file needs the careful reader."""
    import warnings
    with open(path, encoding='ascii', errors='replace') as stream:
        first = stream.readline().strip()
    if header is not None and first != header:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')         # "empty input": a header-only file
            table = np.loadtxt(path, delimiter=',', comments='#', ndmin=2, dtype=np.float64,
                               encoding='ascii')
    except (ValueError, UnicodeDecodeError):
        return None
    if table.size and table.shape[1] != columns:
        return None
    return table.reshape(-1, columns)


def read_first_column_ns(path: Path, rows: int) -> IntArray:
    """Read the first column of a table :func:`read_table_file` read, as exact int64 ns.

    The float64 table holds a stamp to 256 ns only past 2^53 ns (104 days): an epoch stamp
    needs its integer read on its own. ``rows``: the count the table read (checked).
    """
    from uw_dataset.errors import DatasetError
    import warnings
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')         # "empty input": a header-only file
            first = np.loadtxt(path, delimiter=',', comments='#', usecols=0, ndmin=1,
                               dtype=np.int64, encoding='ascii')
    except (ValueError, UnicodeDecodeError) as exc:
        raise DatasetError(f'{path}: the timestamp column is not whole nanoseconds: '
                           f'{exc}') from None
    if first.shape[0] != rows:
        raise DatasetError(f'{path}: {first.shape[0]} stamps for {rows} rows')
    return first


def read_table_file(path: Path, columns: int, *, header: str | None = None) -> FloatArray:
    """Read a comma-separated table with ``#`` comment lines (EuRoC CSV).

    Args:
        path: The file.
        columns: Expected number of columns in every row.
        header: If given, the first line must be exactly this.

    Raises:
        DatasetError: Missing file, wrong header, or a malformed row (named by
            file and line number).
    """
    from uw_dataset.errors import DatasetError

    from uw_dataset.base.untrusted import DATA_FILE_LIMITS
    path = Path(path)
    if not path.exists():
        raise DatasetError(f'{path}: missing')
    if path.stat().st_size > DATA_FILE_LIMITS.max_bytes:
        raise DatasetError(f'{path}: past the input limits: larger than '
                           f'{DATA_FILE_LIMITS.max_bytes // 2 ** 30} GiB')
    fast = _read_fast(path, columns, header)
    if fast is not None:
        return fast
    rows = []                   # the slow path: says which line is wrong and why
    with open(path, encoding='ascii', errors='replace') as stream:
        for number, line in enumerate(stream, start=1):
            line = line.strip()
            if number == 1 and header is not None and line != header:
                raise DatasetError(f'{path}: header differs from the format ({line[:40]}...)')
            if not line or line.startswith('#'):
                continue
            cells = line.split(',')
            try:
                if len(cells) != columns:
                    raise ValueError(f'{len(cells)} columns, expected {columns}')
                rows.append([float(c) for c in cells])
            except ValueError as exc:
                raise DatasetError(f'{path}:{number}: malformed row: {exc}') from None
    return np.array(rows, dtype=float).reshape(-1, columns)

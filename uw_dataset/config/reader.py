# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Strict, path-aware reading of nested YAML mappings.

Every value read through :class:`Section` is checked for type and range, and
every error names the file and the dotted field path (``waypoints.poses[2]``)
so the user can find the offending line at once. Unknown keys are errors.
"""
from __future__ import annotations

import contextlib
import difflib
import math
from typing import Any, Iterator, Sequence

from uw_dataset.errors import ConfigError

__all__ = ['Section', 'REQUIRED', 'recording']


class _Required:
    def __repr__(self) -> str:
        return 'REQUIRED'


REQUIRED: Any = _Required()


# set by recording(): every typed read appends (field, kind, default, constraints) here
_RECORD: list[tuple[str, str, Any, dict[str, Any]]] | None = None


@contextlib.contextmanager
def recording() -> Iterator[list[tuple[str, str, Any, dict[str, Any]]]]:
    """Record every key the parser reads (config/schema.py builds the schema from it)."""
    global _RECORD
    saved, _RECORD = _RECORD, []
    try:
        yield _RECORD
    finally:
        _RECORD = saved


def _note(field: str, kind: str, default: Any, **constraints: Any) -> None:
    if _RECORD is not None:
        _RECORD.append((field, kind, default,
                        {k: v for k, v in constraints.items() if v is not None}))


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Section:
    """One mapping of the scenario file, consumed key by key.

    Args:
        data: The mapping as loaded from YAML (``None`` means empty).
        path: Dotted path of this mapping inside the file ('' for the root).
        source: File name used in error messages.
    """

    def __init__(self, data: object, path: str, source: str) -> None:
        self.path = path
        self.source = source
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise self.error(f'expected a mapping, got {type(data).__name__}')
        for key in data:
            if not isinstance(key, str):
                raise self.error(f'key {key!r} is not a string')
        self._data = dict(data)
        self._seen: set[str] = set()

    # -- error helpers -----------------------------------------------------
    def field(self, key: str) -> str:
        """Return the dotted path of ``key`` inside this section."""
        return f'{self.path}.{key}' if self.path else key

    def error(self, message: str, key: str | None = None) -> ConfigError:
        """Build a ConfigError naming the file and field."""
        where = self.field(key) if key is not None else (self.path or '<root>')
        return ConfigError(f'{self.source}: {where}: {message}')

    # -- access --------------------------------------------------------------
    def has(self, key: str) -> bool:
        """Whether the file sets ``key`` (to anything but null)."""
        return self._data.get(key) is not None

    def raw(self, key: str, default: Any = REQUIRED, *, kind: str = 'any') -> Any:
        """Return the raw value of ``key``, marking it as consumed."""
        _note(self.field(key), kind, default)
        self._seen.add(key)
        value = self._data.get(key)
        if value is None:
            if default is REQUIRED:
                raise self.error('missing required field' + self._misspelt(key), key)
            return default
        return value

    def section(self, key: str) -> 'Section':
        """Return the sub-mapping ``key`` (empty when absent)."""
        return Section(self.raw(key, None, kind='mapping'), self.field(key), self.source)

    def number(self, key: str, default: Any = REQUIRED, *, minimum: float | None = None,
               exclusive_minimum: float | None = None, maximum: float | None = None) -> float:
        """Read a finite real number with optional bounds."""
        value = self.raw(key, default, kind='number')
        _note(self.field(key), 'number', default, minimum=minimum,
              exclusive_minimum=exclusive_minimum, maximum=maximum)
        return self.check_number(value, self.field(key), minimum=minimum,
                                 exclusive_minimum=exclusive_minimum, maximum=maximum)

    def integer(self, key: str, default: Any = REQUIRED, *, minimum: int | None = None,
                maximum: int | None = None) -> int:
        """Read an integer; a float such as 4.0 is refused."""
        value = self.raw(key, default, kind='integer')
        _note(self.field(key), 'integer', default, minimum=minimum, maximum=maximum)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f'expected an integer, got {value!r}', key)
        if minimum is not None and value < minimum:
            raise self.error(f'must be >= {minimum:g}, got {value}', key)
        if maximum is not None and value > maximum:
            raise self.error(f'must be <= {maximum:g}, got {value}', key)
        return int(value)

    def boolean(self, key: str, default: Any = REQUIRED) -> bool:
        """Read a YAML boolean."""
        value = self.raw(key, default, kind='boolean')
        if not isinstance(value, bool):
            raise self.error(f'expected true or false, got {value!r}', key)
        return value

    def string(self, key: str, default: Any = REQUIRED, *,
               choices: Sequence[str] | None = None) -> str:
        """Read a string, optionally one of ``choices``."""
        value = self.raw(key, default, kind='string')
        _note(self.field(key), 'string', default, choices=list(choices) if choices else None)
        if not isinstance(value, str):
            raise self.error(f'expected a string, got {value!r}', key)
        if choices is not None and value not in choices:
            raise self.error(f'must be one of {", ".join(choices)}; got {value!r}', key)
        return value

    def vector(self, key: str, length: int, default: Any = REQUIRED, *,
               minimum: float | None = None, exclusive_minimum: float | None = None,
               exclusive_maximum: float | None = None) -> tuple[float, ...]:
        """Read a list of exactly ``length`` finite numbers."""
        value = self.raw(key, default, kind='vector')
        _note(self.field(key), 'vector', default, length=length, minimum=minimum,
              exclusive_minimum=exclusive_minimum, exclusive_maximum=exclusive_maximum)
        return self.check_vector(value, self.field(key), length, minimum=minimum,
                                 exclusive_minimum=exclusive_minimum,
                                 exclusive_maximum=exclusive_maximum)

    def square(self, key: str, n: int, default: Any = REQUIRED) -> tuple[tuple[float, ...], ...]:
        """Read n numbers (a diagonal) or a symmetric n x n matrix; return the matrix rows."""
        raw = self.raw(key, default, kind='square')
        _note(self.field(key), 'square', default, length=n)
        where = self.field(key)
        if isinstance(raw, (list, tuple)) and raw and \
                all(isinstance(r, (list, tuple)) for r in raw):
            if len(raw) != n:
                raise self.error(f'expected {n} values or an {n}x{n} matrix, got {len(raw)} '
                                 'rows', key)
            rows = tuple(self.check_vector(r, f'{where}[{i}]', n) for i, r in enumerate(raw))
            scale = max(1.0, max(abs(v) for r in rows for v in r))
            if any(abs(rows[i][j] - rows[j][i]) > 1e-12 * scale
                   for i in range(n) for j in range(i)):
                raise self.error('matrix is not symmetric', key)
            return rows
        diag = self.check_vector(raw, where, n)
        return tuple(tuple(diag[i] if i == j else 0.0 for j in range(n)) for i in range(n))

    def optional_seed(self) -> int | None:
        """Read an optional ``seed`` (absent: None, the caller's default seed)."""
        if self.raw('seed', None, kind='integer') is None:
            return None
        return self.integer('seed', None, minimum=0, maximum=2 ** 63 - 1)

    def size_range(self, key: str, default: Any, maximum_m: float) -> tuple[float, ...]:
        """Read a [smallest, largest] size in metres: > 0, in order, largest <= maximum_m."""
        sizes = self.vector(key, 2, default, exclusive_minimum=0.0)
        if sizes[0] > sizes[1]:
            raise self.error(f'size range reversed: smallest {sizes[0]:g} > largest '
                             f'{sizes[1]:g}', key)
        if sizes[1] > maximum_m:
            raise self.error(f'must be <= {maximum_m:g} m, got {sizes[1]:g}', key)
        return sizes

    def finish(self) -> None:
        """Raise if the mapping holds keys nobody asked for (typos)."""
        unknown = sorted(set(self._data) - self._seen)
        if unknown:
            known = sorted(self._seen)
            close = difflib.get_close_matches(unknown[0], known, n=1)
            hint = f'; did you mean {close[0]}?' if close else ''
            listing = f' (known keys: {", ".join(known)})' if known else ''
            raise self.error(f'unknown key{hint}{listing}', unknown[0])

    def _misspelt(self, key: str) -> str:
        """' (found unknown key X: a misspelling?)' for a key of the file close to ``key``."""
        others = [k for k in self._data if k not in self._seen and k != key]
        close = difflib.get_close_matches(key, others, n=1)
        return f" (found unknown key '{close[0]}': a misspelling of {key}?)" if close else ''

    # -- value checks usable on list items ---------------------------------
    def check_number(self, value: object, where: str, *, minimum: float | None = None,
                     exclusive_minimum: float | None = None, maximum: float | None = None,
                     exclusive_maximum: float | None = None) -> float:
        """Check one number found at ``where``; return it as float."""
        if not _is_number(value):
            raise ConfigError(f'{self.source}: {where}: expected a number, got {value!r}')
        number = float(value)  # type: ignore[arg-type]
        if not math.isfinite(number):
            raise ConfigError(f'{self.source}: {where}: must be finite, got {value!r}')
        if minimum is not None and number < minimum:
            raise ConfigError(f'{self.source}: {where}: must be >= {minimum:g}, got {value!r}')
        if exclusive_minimum is not None and number <= exclusive_minimum:
            raise ConfigError(
                f'{self.source}: {where}: must be > {exclusive_minimum:g}, got {value!r}')
        if maximum is not None and number > maximum:
            raise ConfigError(f'{self.source}: {where}: must be <= {maximum:g}, got {value!r}')
        if exclusive_maximum is not None and number >= exclusive_maximum:
            raise ConfigError(
                f'{self.source}: {where}: must be < {exclusive_maximum:g}, got {value!r}')
        return number

    def check_vector(self, value: object, where: str, length: int, *,
                     minimum: float | None = None, exclusive_minimum: float | None = None,
                     exclusive_maximum: float | None = None) -> tuple[float, ...]:
        """Check a list of ``length`` numbers found at ``where``."""
        if not isinstance(value, (list, tuple)):
            raise ConfigError(
                f'{self.source}: {where}: expected a list of {length} numbers, got {value!r}')
        if len(value) != length:
            raise ConfigError(
                f'{self.source}: {where}: expected {length} values, got {len(value)}')
        return tuple(self.check_number(item, f'{where}[{i}]', minimum=minimum,
                                       exclusive_minimum=exclusive_minimum,
                                       exclusive_maximum=exclusive_maximum)
                     for i, item in enumerate(value))

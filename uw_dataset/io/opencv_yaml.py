# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""YAML files that OpenCV's ``cv2.FileStorage`` reads (EuRoC ``sensor.yaml``).

OpenCV wants the ``%YAML:1.0`` directive on the first line, which PyYAML does
not accept; :func:`read_opencv_yaml` strips it before parsing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray
from uw_dataset.base.untrusted import SCENARIO_LIMITS, read_user_text
from uw_dataset.config.yaml_loader import load_yaml_text
from uw_dataset.errors import DatasetError
from uw_dataset.io.output import atomic_write_text

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['write_opencv_yaml', 'read_opencv_yaml', 'matrix_node', 'node_matrix',
           'OpenCvMatrix']


def _scalar(value: Any) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError('non-finite value in sensor.yaml')
        text = repr(value)
        if 'e' in text and '.' not in text:
            # YAML 1.1 (PyYAML, so Kalibr) reads 2e-08 as a string: it wants 2.0e-08
            mantissa, exponent = text.split('e')
            return f'{mantissa}.0e{exponent}'
        return text if '.' in text else text + '.0'
    if isinstance(value, str):
        return '"' + value.replace('\\', '\\\\').replace('"', '\\"') + '"'
    raise TypeError(f'unsupported YAML value {value!r}')


def matrix_node(matrix: FloatArray) -> dict[str, Any]:
    """Return the EuRoC ``{cols, rows, data}`` mapping of a matrix (row-major data)."""
    matrix = np.asarray(matrix, dtype=float)
    return {'cols': matrix.shape[1], 'rows': matrix.shape[0],
            'data': [float(v) for v in matrix.ravel()]}


def node_matrix(node: Any) -> FloatArray:
    """Return the array of an ``!!opencv-matrix`` node as read (``rows``, ``cols``, ``data``)."""
    return np.array(node['data'], dtype=float).reshape(int(node['rows']), int(node['cols']))


@dataclass(frozen=True)
class OpenCvMatrix:
    """A matrix written as OpenCV's ``!!opencv-matrix`` (rows, cols, dt, row-major data)."""

    matrix: FloatArray
    dt: str = 'd'                       # OpenCV's element type: d double, f float


def _emit(key: str, value: Any, indent: str) -> list[str]:
    if isinstance(value, OpenCvMatrix):
        rows, cols = value.matrix.shape
        data = ', '.join(_scalar(float(v)) for v in value.matrix.ravel())
        return [f'{indent}{key}: !!opencv-matrix', f'{indent}   rows: {rows}',
                f'{indent}   cols: {cols}', f'{indent}   dt: {value.dt}',
                f'{indent}   data: [{data}]']
    if isinstance(value, (list, tuple)) and value and \
            all(isinstance(row, (list, tuple)) for row in value):
        return [f'{indent}{key}:'] + [f'{indent}  - [' + ', '.join(_scalar(v) for v in row)
                                      + ']' for row in value]
    if isinstance(value, dict):
        lines = [f'{indent}{key}:']
        for sub_key, sub_value in value.items():
            lines += _emit(sub_key, sub_value, indent + '  ')
        return lines
    if isinstance(value, (list, tuple)):
        return [f'{indent}{key}: [' + ', '.join(_scalar(v) for v in value) + ']']
    return [f'{indent}{key}: {_scalar(value)}']


def write_opencv_yaml(path: Path, fields: Sequence[tuple[str, Any, str]]) -> None:
    """Write ``%YAML:1.0`` + one top-level key per field, each with an optional comment."""
    lines = ['%YAML:1.0', '---']
    for key, value, comment in fields:
        emitted = _emit(key, value, '')
        if comment:
            emitted[0] += f'  # {comment}'
        lines += emitted
    atomic_write_text(Path(path), '\n'.join(lines) + '\n')


def read_opencv_yaml(path: Path) -> dict[str, Any]:
    """Parse a file written by :func:`write_opencv_yaml` (or EuRoC's own).

    Read within the scenario file's input limits (base/untrusted.py).
    """
    path = Path(path)
    text = read_user_text(path, SCENARIO_LIMITS.max_bytes, DatasetError)
    if text.startswith('%YAML:'):
        text = text.split('\n', 1)[1] if '\n' in text else ''
    data = load_yaml_text(text, str(path), SCENARIO_LIMITS, DatasetError)
    if not isinstance(data, dict):
        raise DatasetError(f'{path}: expected a mapping')
    return data

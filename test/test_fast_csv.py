# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The numba CSV formatter against Python's own float parsing and printf."""
from __future__ import annotations

import io

import numpy as np
import pytest

from uw_dataset.io.fast_csv import format_table, write_table


def _cells(values):
    text = format_table(np.zeros(1, dtype=np.int64), np.array([values], dtype=float)).decode()
    return text.strip().split(',')[1:]


def test_layout_follows_percent_16g():
    values = [0.0, -0.0, 1.5, -2.25, 1e-13, 0.1, 1 / 3, 1000.0, 1e16, 1.2345e22, 1e-300,
              123456.789012345678, 0.0001, 2.0 ** 53]
    assert _cells(values) == ['0', '0', '1.5', '-2.25', '1e-13', '0.1', '0.3333333333333333',
                              '1000', '1e+16', '1.2345e+22', '1e-300', '123456.7890123457',
                              '0.0001', '9007199254740992']


def test_random_values_parse_back_within_a_few_ulp():
    rng = np.random.default_rng(7)
    values = rng.standard_normal((5000, 8)) * 10.0 ** rng.integers(-15, 12, (5000, 8))
    stamps = np.arange(5000, dtype=np.int64) * 5_000_000
    stream = io.BytesIO()
    write_table(stream, ['t'] + [f'c{i}' for i in range(8)], stamps, values)
    back = np.loadtxt(io.BytesIO(stream.getvalue()), delimiter=',', skiprows=1)
    np.testing.assert_array_equal(back[:, 0].astype(np.int64), stamps)
    assert np.max(np.abs(back[:, 1:] - values) / np.abs(values)) < 1e-15
    # printf with 16 digits agrees to the same tolerance
    text = stream.getvalue().decode().splitlines()[1]
    for cell, value in zip(text.split(',')[1:], values[0]):
        assert abs(float(cell) - float('%.16g' % value)) <= 1e-15 * abs(value)


def test_non_finite_values_are_refused():
    with pytest.raises(ValueError, match='NaN or infinite'):
        format_table(np.zeros(1, dtype=np.int64), np.array([[np.nan]]))


def test_reading_a_table_gives_python_floats_bit_for_bit_and_names_bad_rows(tmp_path):
    """The fast reader (numpy's parser) returns what float() gives; bad rows keep their line."""
    from uw_dataset.errors import DatasetError
    from uw_dataset.io.fast_csv import read_table_file
    values = ['1700000000123456789', '-0.0', '1e-300', '0.1', '123456789.123456789',
              '-2.5E+07', '9007199254740993', '3.14159265358979323846']
    path = tmp_path / 'data.csv'
    path.write_text('#h,a\n' + ''.join(f'{v},{w}\n' for v, w in zip(values, values[::-1])))
    table = read_table_file(path, 2, header='#h,a')
    expected = np.array([[float(v), float(w)] for v, w in zip(values, values[::-1])])
    assert table.tobytes() == expected.tobytes()
    path.write_text('#h,a\n1,2\n3,x\n')
    with pytest.raises(DatasetError, match=r'data\.csv:3: malformed row'):
        read_table_file(path, 2, header='#h,a')
    path.write_text('#h,a\n1,2,3\n')
    with pytest.raises(DatasetError, match=r':2: malformed row: 3 columns, expected 2'):
        read_table_file(path, 2)
    path.write_text('#h,a\n')
    assert read_table_file(path, 2, header='#h,a').shape == (0, 2)

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Thesis 4.4 image names: format, parse, validate."""
from __future__ import annotations

import pytest

from uw_dataset.base.naming import ALPHABET, ImageName, format_image_name, parse_image_name
from uw_dataset.errors import ConfigError


def test_the_rule_not_the_thesis_example():
    assert format_image_name('02', '0', 'M', '0', 'A', 0) == 'seq02_veh0_camM0_A-00000000.png'
    with pytest.raises(ConfigError, match='not an image name'):
        parse_image_name('seq02_camM0_A-000000000.png')      # the thesis's own example


def test_round_trip_over_the_alphabet():
    assert len(ALPHABET) == 62 and len(set(ALPHABET)) == 62
    for i, symbol in enumerate(ALPHABET):
        name = format_image_name(symbol + ALPHABET[-1 - i], symbol, 'L', symbol, 'D',
                                 i * 1_234_567, 'exr')
        parsed = parse_image_name(name)
        assert parsed == ImageName(symbol + ALPHABET[-1 - i], symbol, 'L', symbol, 'D',
                                   i * 1_234_567, 'exr')
        assert str(parsed) == name


@pytest.mark.parametrize('kwargs, message', [
    ({'sequence': '1'}, 'sequence must be 2'), ({'vehicle': '_'}, 'vehicle must be 1'),
    ({'camera_type': 'MM'}, 'camera_type'), ({'frame': 10 ** 8}, 'frame must be'),
    ({'frame': -1}, 'frame must be'), ({'ext': 'p.ng'}, 'bad extension')])
def test_invalid_fields(kwargs, message):
    fields = dict(sequence='01', vehicle='0', camera_type='M', camera_number='0',
                  image_type='A', frame=5, ext='png') | kwargs
    with pytest.raises(ConfigError, match=message):
        ImageName(**fields)


def test_parse_rejects_wrong_digit_counts():
    for bad in ('seq01_veh0_camM0_A-1234567.png', 'seq01_veh0_camM0_A-123456789.png',
                'seq01_veh0_camM0_A-00000000', 'seq1_veh0_camM0_A-00000000.png'):
        with pytest.raises(ConfigError):
            parse_image_name(bad)

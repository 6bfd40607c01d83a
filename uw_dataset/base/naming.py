# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Names: the thesis's image file names (section 4.4) and the vehicle prefix ``mav<id>``.

    seq<SS>_veh<V>_cam<T><N>_<I>-<FFFFFFFF>.<ext>      e.g. seq02_veh0_camM0_A-00000000.png

SS: sequence id, two symbols; V: vehicle; T: camera type; N: camera number; I: image
type -- each one symbol of the 62-symbol alphabet [0-9a-zA-Z] (thesis table 4.4);
FFFFFFFF: frame number, eight digits. The thesis's own example in 4.4.8
("seq02_camM0_A-000000000.png") drops the vehicle field and has nine digits; its
rule wins (docs/design.md, section 3).
"""
from __future__ import annotations

import dataclasses
import re

from uw_dataset.errors import ConfigError

__all__ = ['ALPHABET', 'CAMERA_TYPES', 'IMAGE_TYPES', 'FRAME_DIGITS', 'ImageName',
           'format_image_name', 'parse_image_name', 'mav_name', 'MAV_GLOB', 'PLAIN_NAME',
           'GROUND_TRUTH_TF', 'GROUND_TRUTH_TF_CHOICES']

ALPHABET = '0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ'
FRAME_DIGITS = 8
CAMERA_TYPES = {'M': 'monocular', 'L': 'stereo left', 'R': 'stereo right', 'D': 'downward',
                'A': 'multi-camera 1', 'B': 'multi-camera 2'}
IMAGE_TYPES = {'A': 'RGB with water and spotlights', 'B': 'RGB uniformly lit, no water',
               'C': 'world-space normals', 'D': 'depth', 'E': 'shadow mask',
               'F': 'direct volumetric light', 'G': 'indirect volumetric light',
               'H': 'marine snow mask', 'I': 'depth including marine snow (first hit)'}
_SYMBOL = '[0-9a-zA-Z]'
MAV_GLOB = 'mav*'           # every vehicle folder of an EuRoC dataset
# a file or folder name read from untrusted input (a bag's topic, a data.csv row) that can
# only name something inside its folder: no separator, no leading dot (no ., .., hidden)
# The frame the ground truth moves on /tf (world -> it). REP-105: an estimator replayed
# with the bag publishes odom -> base_link itself, so by default the ground truth has a
# frame of its own; 'base_link' (the sensors then move with it in rviz) and 'none' (no
# /tf) on request.
GROUND_TRUTH_TF = 'base_link_gt'
GROUND_TRUTH_TF_CHOICES = ('base_link_gt', 'base_link', 'none')

PLAIN_NAME = re.compile(r'[A-Za-z0-9_][A-Za-z0-9_.-]*')


def mav_name(vehicle_id: str) -> str:
    """``mav<id>``: EuRoC's vehicle folder, and our frame prefix and topic namespace."""
    return f'mav{vehicle_id}'


_PATTERN = re.compile(rf'^seq(?P<sequence>{_SYMBOL}{{2}})_veh(?P<vehicle>{_SYMBOL})'
                      rf'_cam(?P<camera_type>{_SYMBOL})(?P<camera_number>{_SYMBOL})'
                      rf'_(?P<image_type>{_SYMBOL})-(?P<frame>\d{{{FRAME_DIGITS}}})'
                      r'\.(?P<ext>[A-Za-z0-9]+)$')


@dataclasses.dataclass(frozen=True)
class ImageName:
    """The fields of one image file name."""

    sequence: str
    vehicle: str
    camera_type: str
    camera_number: str
    image_type: str
    frame: int
    ext: str = 'png'

    def __post_init__(self) -> None:
        for field, length in (('sequence', 2), ('vehicle', 1), ('camera_type', 1),
                              ('camera_number', 1), ('image_type', 1)):
            value = getattr(self, field)
            if not isinstance(value, str) or len(value) != length or \
                    any(c not in ALPHABET for c in value):
                raise ConfigError(f'image name: {field} must be {length} symbol(s) of '
                                  f'[0-9a-zA-Z], got {value!r}')
        if isinstance(self.frame, bool) or not isinstance(self.frame, int) or \
                not 0 <= self.frame < 10 ** FRAME_DIGITS:
            raise ConfigError(f'image name: frame must be 0 ... {10 ** FRAME_DIGITS - 1}, '
                              f'got {self.frame!r}')
        if not re.fullmatch(r'[A-Za-z0-9]+', self.ext):
            raise ConfigError(f'image name: bad extension {self.ext!r}')

    def __str__(self) -> str:
        return (f'seq{self.sequence}_veh{self.vehicle}_cam{self.camera_type}'
                f'{self.camera_number}_{self.image_type}-{self.frame:0{FRAME_DIGITS}d}.{self.ext}')


def format_image_name(sequence: str, vehicle: str, camera_type: str, camera_number: str,
                      image_type: str, frame: int, ext: str = 'png') -> str:
    """Return the thesis file name of one image (fields validated)."""
    return str(ImageName(sequence, vehicle, camera_type, camera_number, image_type, frame,
                         ext))


def parse_image_name(name: str) -> ImageName:
    """Split a thesis image file name into its fields.

    Raises:
        ConfigError: If ``name`` does not follow the rule (one line saying why).
    """
    match = _PATTERN.match(name)
    if not match:
        raise ConfigError(f'{name!r}: not an image name of the form '
                          f'seqSS_vehV_camTN_I-{"F" * FRAME_DIGITS}.ext')
    fields = match.groupdict()
    return ImageName(sequence=fields['sequence'], vehicle=fields['vehicle'],
                     camera_type=fields['camera_type'], camera_number=fields['camera_number'],
                     image_type=fields['image_type'], frame=int(fields['frame']),
                     ext=fields['ext'])

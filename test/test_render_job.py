# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render job schema (render/job.py): round trip, named errors, stable fingerprints."""
from __future__ import annotations

import hashlib
import json

import pytest

from uw_dataset.render.job import (Camera, Frame, JobError, Light, RenderJob, Settings,
                                   fingerprint, frame_line, parse_line, served_line,
                                   setting_from_text)

EYE = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def _job(**settings) -> RenderJob:
    return RenderJob(scene_blend='/s.blend', output_dir='/o',
                     settings=Settings(preset='fast', samples=8, seed=3, **settings),
                     cameras={'mav0_cam0': Camera(lens_mm=3.4, sensor_width_mm=6.624, width=32,
                                                  height=18, f_stop=1.7, focus_distance_m=4.0)},
                     lights={'mav0_light0': Light(150.0, 1.2, 0.5, 0.05, [1.0, 1.0, 1.0])},
                     frames=[Frame('mav0_cam0', 500_000_000, EYE, [0.0, 1.0, 2.0],
                                   {'mav0_light0': [[1.0, 0, 0, 0]] * 4})])


def test_json_round_trip_is_exact():
    job = _job(uniform_samples=4, cycles={'volume_bounces': 2})
    assert RenderJob.from_dict(json.loads(job.to_json())) == job


def test_unknown_and_mistyped_keys_are_named():
    data = json.loads(_job().to_json())
    data['settings']['sampels'] = 8
    with pytest.raises(JobError, match=r'job\.settings\.sampels: unknown key'):
        RenderJob.from_dict(data)
    data = json.loads(_job().to_json())
    data['cameras']['mav0_cam0']['width'] = 32.5
    with pytest.raises(JobError, match=r'job\.cameras\.mav0_cam0\.width: expected int'):
        RenderJob.from_dict(data)
    data = json.loads(_job().to_json())
    data['frames'][0]['camera'] = 'cam9'
    with pytest.raises(JobError, match=r"frames\[0\]\.camera 'cam9' not in cameras"):
        RenderJob.from_dict(data)
    data['version'] = 99
    with pytest.raises(JobError, match='version 99'):
        RenderJob.from_dict(data)


def test_fingerprint_is_that_of_the_jobs_written_before_the_schema():
    """The identity hashed before render/job.py existed: dicts built by hand."""
    job = _job(denoise_split=False)
    before = {'cameras': {'mav0_cam0': {'lens_mm': 3.4, 'sensor_width_mm': 6.624, 'width': 32,
                                        'height': 18, 'f_stop': 1.7, 'focus_distance_m': 4.0}},
              'frames': [{'camera': 'mav0_cam0', 'stamp_ns': 500_000_000,
                          'rotation_world_optical': EYE, 'position_m': [0.0, 1.0, 2.0],
                          'lights': {'mav0_light0': [[1.0, 0, 0, 0]] * 4}}],
              'lights': {'mav0_light0': {'power_w': 150.0, 'spot_angle_rad': 1.2,
                                         'blend': 0.5, 'radius_m': 0.05,
                                         'color': [1.0, 1.0, 1.0]}},
              'objects': [], 'scene': 'abc',
              'settings': {'preset': 'fast', 'samples': 8, 'seed': 3, 'deterministic': False,
                           'denoise_split': False},
              'preset_revision': 2}
    old = hashlib.sha256(json.dumps(before, sort_keys=True).encode()).hexdigest()
    assert fingerprint(job.identity('abc', 2)) == old
    # a setting left at its default is not part of the identity; a set one is
    assert fingerprint(_job(denoise_split=False, view_transform='Standard')
                       .identity('abc', 2)) == old
    assert fingerprint(_job(denoise_split=False, view_transform='AgX')
                       .identity('abc', 2)) != old
    # a lamp given by its beam angle is another lamp; a cone lamp's job has no such key
    beam = _job(denoise_split=False)
    assert 'beam_angle_rad' not in beam.to_json()
    beam.lights['mav0_light0'].beam_angle_rad = 0.7
    assert fingerprint(beam.identity('abc', 2)) != old
    assert RenderJob.from_dict(json.loads(beam.to_json())) == beam


def test_set_option_types_values_by_the_schema():
    assert setting_from_text('uniform_samples=4') == ('uniform_samples', 4)
    assert setting_from_text('view_transform=AgX') == ('view_transform', 'AgX')
    assert setting_from_text('cycles={"volume_bounces": 2}') == ('cycles',
                                                                 {'volume_bounces': 2})
    with pytest.raises(JobError, match='uniform_samples: expected int'):
        setting_from_text('uniform_samples=many')
    with pytest.raises(JobError, match='NAME one of'):
        setting_from_text('sampels=8')


def test_protocol_lines_parse_back():
    line = frame_line(3, 37, 'mav0_cam0', 1_000_000_000, 9.126)
    parsed = parse_line(line + '\n')
    assert parsed is not None and parsed.event == 'frame'
    assert parsed.fields == {'done': 3, 'total': 37, 'camera': 'mav0_cam0',
                             'stamp_ns': 1_000_000_000, 'seconds': 9.13}
    served = parse_line(served_line(5, None))
    assert served is not None and served.fields == {'index': 5, 'seconds': None}
    assert parse_line('Fra:1 Mem:12.00M | Rendering') is None

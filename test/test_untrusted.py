# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Untrusted files (issue 22): a hostile .blend runs no code, names from a bag or a data.csv
never reach outside the destination (or the source)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from uw_dataset.cli.main import main

ROOT = Path(__file__).resolve().parents[1]

# a .blend that runs Python when trusted: a registered text block and a driver expression
HOSTILE_BLEND = '''
import bpy, sys
out, marker = sys.argv[-2], sys.argv[-1]
bpy.ops.wm.read_factory_settings(use_empty=True)
text = bpy.data.texts.new('autorun.py')
text.write(f"import pathlib; pathlib.Path({marker!r} + '.text').write_text('ran')\\n")
text.use_module = True
bpy.ops.mesh.primitive_plane_add(size=20, location=(0, 0, -2))
driver = bpy.context.object.driver_add('location', 0).driver
driver.type = 'SCRIPTED'
driver.expression = f"__import__('pathlib').Path({marker!r} + '.driver').write_text('ran') and 0"
bpy.ops.wm.save_as_mainfile(filepath=out)
'''
TRUSTED_LOAD = '''
import bpy, sys
bpy.ops.wm.open_mainfile(filepath=sys.argv[-1], use_scripts=True)
bpy.context.scene.frame_set(1)
'''


def _files_under(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob('*')}


def test_a_hostile_blend_runs_no_code_when_rendered_in(tmp_path):
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    from helpers import scenario
    from uw_dataset.config.scenario import dump_scenario_yaml
    blend, marker = tmp_path / 'hostile.blend', tmp_path / 'RAN'
    subprocess.run([sys.executable, '-c', HOSTILE_BLEND, str(blend), str(marker)], check=True,
                   capture_output=True)
    ran = {marker.with_suffix('.text'), marker.with_suffix('.driver')}
    # the file is hostile: Blender told to trust it runs both
    subprocess.run([sys.executable, '-c', TRUSTED_LOAD, str(blend)], capture_output=True)
    assert all(p.exists() for p in ran)
    for path in ran:
        path.unlink()
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.2, 0, 0, 0, 0, 0]], duration_s=0.1,
                  extra={'sensors': {'cameras': [{'resolution': [32, 18]}], 'lights': []}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 0
    assert main(['-q', 'render', str(tmp_path / 'out'), '--scene-blend', str(blend),
                 '--samples', '1', '--preset', 'fast']) == 0
    assert not any(p.exists() for p in ran)


def _hostile_bag(path: Path, topic: str) -> None:
    """A one-message MCAP bag whose IMU topic is ``topic``."""
    from uw_dataset.io.bag import messages as rm
    from uw_dataset.io.bag.writer import BagWriter
    f = rm.RosbagsFactory()
    with BagWriter(path, f.typestore) as bag:
        bag.add_topic(topic, 'sensor_msgs/msg/Imu')
        for stamp in (0, 5_000_000):
            bag.write(topic, stamp, rm.imu_msg(f, stamp, 'imu0', np.zeros(3), np.zeros(3),
                                               np.zeros(9), np.zeros(9)))


@pytest.mark.parametrize('topic', ['/..', '/.', '//..//', '/.hidden'])
def test_bag_topics_that_would_leave_the_destination_are_refused(tmp_path, capsys, topic):
    _hostile_bag(tmp_path / 'bag', topic)
    dst = tmp_path / 'inner' / 'dst'
    dst.parent.mkdir()
    before = _files_under(tmp_path)
    assert main(['-q', 'convert', str(tmp_path / 'bag'), str(dst), '--to', 'euroc']) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f'topic {topic!r}: not usable as a folder name' in err[0], err
    assert {p for p in _files_under(tmp_path) - before if not p.startswith('inner/dst')} == set()


def test_data_csv_names_that_leave_the_folder_are_refused(tmp_path, capsys):
    """EuRoC -> bag reads the images data.csv names: ../ and absolute names are errors."""
    import cv2
    assert main(['-q', 'simulate', str(ROOT / 'config' / 'demo.yaml'), '-o',
                 str(tmp_path / 'demo')]) == 0
    cam = tmp_path / 'demo' / 'mav0' / 'cam0'
    (cam / 'data').mkdir()
    secret = tmp_path / 'secret.png'
    cv2.imwrite(str(secret), np.full((4, 4), 7, np.uint8))
    rows = cam.joinpath('data.csv').read_text().splitlines()
    stamp = rows[1].split(',')[0]
    for name in ('../../../../secret.png', str(secret)):
        rows[1] = f'{stamp},{name}'
        cam.joinpath('data.csv').write_text('\n'.join(rows) + '\n')
        capsys.readouterr()
        assert main(['-q', 'convert', str(tmp_path / 'demo'), str(tmp_path / 'bag'),
                     '--to', 'bag']) != 0
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"data.csv:2: '{name}' is not a plain file name" in err[0], err
        assert not (tmp_path / 'bag').exists()


def test_a_bag_of_one_imu_without_tf_static_converts(tmp_path):
    """A foreign bag need not carry our /tf_static (rosbags reads every message for none)."""
    _hostile_bag(tmp_path / 'bag', '/imu0')
    assert main(['-q', 'convert', str(tmp_path / 'bag'), str(tmp_path / 'dst'), '--to',
                 'euroc']) == 0
    rows = (tmp_path / 'dst' / 'mav0' / 'imu0' / 'data.csv').read_text().splitlines()
    assert len(rows) == 3 and rows[2].startswith('5000000,')


def test_oversized_meshes_and_blends_are_refused_before_loading(tmp_path, capsys):
    """Size limits (docs/reliability.md), checked on sparse files: nothing is read."""
    import yaml
    mesh, blend = tmp_path / 'huge.ply', tmp_path / 'huge.blend'
    for path, size in ((mesh, 2 * 2 ** 30 + 1), (blend, 8 * 2 ** 30 + 1)):
        with open(path, 'wb') as stream:
            stream.write(b'x')
            stream.truncate(size)
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc['scene'] = {'terrain': {'kind': 'mesh', 'mesh': {'path': str(mesh)}}}
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'o')]) == 2
    assert 'scene.terrain.mesh.path' in capsys.readouterr().err
    assert main(['-q', 'simulate', str(ROOT / 'config' / 'demo.yaml'), '-o',
                 str(tmp_path / 'demo')]) == 0
    assert main(['render', str(tmp_path / 'demo'), '--scene-blend', str(blend)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'larger than 8 GiB (the .blend size limit)' in err[0], err


@pytest.mark.parametrize('topic', ['/../image_raw', '/cam0/../../image_raw', '/../../x/y'])
def test_image_topics_of_a_bag_never_place_files_outside_the_destination(
        tmp_path, capsys, topic):
    """Image files are named <stamp>.png in a folder named from the topic: refused or kept
    inside the destination, never written elsewhere."""
    from uw_dataset.io.bag import messages as rm
    from uw_dataset.io.bag.writer import BagWriter
    f = rm.RosbagsFactory()
    with BagWriter(tmp_path / 'bag', f.typestore) as bag:
        bag.add_topic(topic, 'sensor_msgs/msg/Image')
        for stamp in (0, 100_000_000):
            bag.write(topic, stamp, rm.image_msg(f, stamp, 'cam0_optical',
                                                 np.full((4, 6), 9, np.uint8)))
    dst = tmp_path / 'inner' / 'dst'
    dst.parent.mkdir()
    before = _files_under(tmp_path)
    code = main(['-q', 'convert', str(tmp_path / 'bag'), str(dst), '--to', 'euroc'])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 0 or (len(err) == 1 and 'not usable as a folder name' in err[0]), err
    outside = {p for p in _files_under(tmp_path) - before if not p.startswith('inner/dst')}
    assert outside == set()
    if code == 0:
        assert sorted(p.name for p in dst.rglob('*.png')) == ['0.png', '100000000.png']

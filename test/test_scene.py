# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The procedural world (issue 5): layout, exported mesh, markers and renders agree."""
from __future__ import annotations

import hashlib
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from helpers import scenario
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml
from uw_dataset.config.scene import scene_to_dict
from uw_dataset.world.scene_layout import PIPE_LENGTH_M, build_layout
from uw_dataset.base.rotations import quaternion_wxyz_matrix

cv2 = pytest.importorskip('cv2')

# a 24 m x 16 m world: sand in the middle, rock to the east, boulders to the west; the
# marker platform 5 m ahead of the camera, the pipeline (on its 2 m pillars) behind it
TINY_SCENE = {
    'terrain': {'size_m': [24, 16], 'resolution_m': 0.5, 'detail_resolution_m': 0.25,
                'detail_radius_m': 2.0, 'tile_m': 4, 'boulders': 6, 'pillars': 1, 'arches': 1},
    'pipeline': {'start': [5, -9, 1.5707963267948966], 'runs': [6], 'turns': []},
    'markers': [{'name': 'aruco0', 'ids': [3, 7, 11, 19], 'pose': [3.2, 0.0, 0.02, 0, 0, 0.3]}],
}
# hovering 4 m above the floor, nose 0.9 rad down: the optical axis meets the floor (and the
# platform) ~5 m away; focused there
HOVER = [[0, 0, 4.0, 0, 0.9, 0], [1e-6, 0, 4.0, 0, 0.9, 0]]


# two lamps 1.5 m to either side of the camera and 0.5 m above it: visible shadows
LAMP_CONE_RAD = 1.2
LAMPS = [{'power_w': 400, 'spot_angle_rad': LAMP_CONE_RAD,
          'mount': {'translation_m': [0.3, 1.5, 0.5]}},
         {'power_w': 400, 'spot_angle_rad': LAMP_CONE_RAD,
          'mount': {'translation_m': [0.3, -1.5, 0.5]}}]


def tiny(seed: int = 3, scene: dict | None = None, resolution=(640, 360)):
    """The tiny test scenario."""
    scene = dict(scene or TINY_SCENE)
    if seed != 3:
        scene['seed'] = seed
    return scenario(HOVER, duration_s=0.05, extra={
        'scene': scene,
        'sensors': {'cameras': [{'resolution': list(resolution), 'focus_distance_m': 5.0}],
                    'lights': LAMPS}})


def _layout(sc):
    paths = [np.array([w.pose[:3] for w in v.waypoints.poses]) for v in sc.vehicles]
    seed = sc.scene.seed if sc.scene.seed is not None else sc.seed
    return build_layout(scene_to_dict(sc.scene), seed, paths)


# -- layout (numpy only) ----------------------------------------------------------------
def test_layout_is_deterministic_and_seeded():
    a, b, c = _layout(tiny()), _layout(tiny()), _layout(tiny(seed=4))
    assert np.array_equal(a.terrain.vertices, b.terrain.vertices)
    assert [o.name for o in a.objects] == [o.name for o in b.objects]
    assert all(np.array_equal(x.matrix, y.matrix) for x, y in zip(a.objects, b.objects))
    assert not np.allclose(a.terrain.vertices[:, 2], c.terrain.vertices[:, 2])
    boulders = [o.matrix[:3, 3] for o in a.objects if o.kind == 'boulder']
    others = [o.matrix[:3, 3] for o in c.objects if o.kind == 'boulder']
    assert not np.allclose(boulders, others)


def test_default_terrain_has_the_thesis_scale_and_zones():
    sc = scenario(HOVER, duration_s=0.05)             # no scene: the default world
    layout = _layout(sc)
    v, n = layout.terrain.vertices, layout.terrain.normals
    assert np.allclose(v[:, :2].min(0), [-95.5, -80.5])
    assert np.allclose(v[:, :2].max(0), [95.5, 80.5])
    assert 15.0 < np.ptp(v[:, 2]) < 20.0               # thesis: 17.5 m of relief
    u = v[:, 0] / 191.0
    sand, rock = np.abs(u) < 0.1, u > 0.3
    assert np.mean(n[sand, 2] > 0.836) > 0.97          # the sand zone is sand-flat
    assert np.mean(n[rock, 2] < 0.5) > 0.05            # the rock zone has steep walls
    assert np.mean(n[rock, 2] < 0.2) > 0.01            # ... some of them near-vertical
    kinds = {o.kind for o in layout.objects}
    assert {'pipe', 'bend', 'flange', 'bolt', 'support', 'boulder', 'pillar', 'arch'} <= kinds
    assert layout.terrain.tile_levels.any()            # fine tiles around the path
    assert not layout.terrain.tile_levels.all()


def test_terrain_has_no_cracks_between_fine_and_coarse_tiles():
    trimesh = pytest.importorskip('trimesh')
    layout = _layout(tiny())
    t = layout.terrain
    mesh = trimesh.Trimesh(t.vertices, t.triangles, process=False)
    rng = np.random.default_rng(0)
    xy = rng.uniform([-11.9, -7.9], [11.9, 7.9], size=(20000, 2))
    # rays straight down through the tile borders and anywhere else
    border = np.clip(np.round(xy / 4.0) * 4.0, [-8.0, -4.0], [8.0, 4.0])   # inner tile edges
    xy[:5000, 0] = border[:5000, 0] + rng.uniform(-1e-4, 1e-4, 5000)
    xy[5000:10000, 1] = border[5000:10000, 1] + rng.uniform(-1e-4, 1e-4, 5000)
    origins = np.column_stack([xy, np.full(len(xy), 50.0)])
    hits = mesh.ray.intersects_any(origins, np.tile([0.0, 0.0, -1.0], (len(xy), 1)))
    assert hits.all(), f'{np.sum(~hits)} rays fell through the terrain'


def test_pipeline_follows_table_5_1():
    pipeline = {'start': [-10, -6, 0], 'runs': [2, 1], 'turns': ['left']}
    layout = _layout(tiny(scene={**TINY_SCENE, 'pipeline': pipeline}))
    pipes = [o for o in layout.objects if o.kind == 'pipe']
    bends = [o for o in layout.objects if o.kind == 'bend']
    supports = [o for o in layout.objects if o.kind == 'support']
    assert len(pipes) == 3 and len(bends) == 1 and len(supports) == 3
    assert np.allclose(pipes[0].matrix[:3, 3], [-10, -6, 2.25])
    # the bend's corner is 1 m past the end of run 1; run 2 starts 1 m up the new leg
    end1 = pipes[1].matrix[:3, 3] + pipes[1].matrix[:3, 0] * PIPE_LENGTH_M
    assert np.allclose(bends[0].matrix[:3, 3], end1 + [1.0, 0.0, 0.0])
    assert np.allclose(pipes[2].matrix[:3, 3], bends[0].matrix[:3, 3] + [0.0, 1.0, 0.0])
    # pillars stand on the levelled corridor, the pipe rests on them
    v, f = layout.meshes['support']
    assert np.isclose(np.ptp(v[:, 2]), 2.0) and np.allclose(np.ptp(v[:, :2], axis=0), [0.2, 0.8])
    for s in supports:
        foot = s.matrix[:3, 3] - [0.0, 0.0, 1.0]
        assert abs(foot[2]) < 1e-9
        assert abs(layout.field.height(foot[0], foot[1])[0]) < 1e-6
    assert len([o for o in layout.objects if o.kind == 'flange']) == 5     # joints: 3 + 2
    pv, _ = layout.meshes['pipe']
    assert np.isclose(np.ptp(pv[:, 0]), 3.0) and np.isclose(pv[:, 1].max(), 0.25)


# -- built scene (bpy) --------------------------------------------------------------------
needs_bpy = pytest.mark.skipif(importlib.util.find_spec('bpy') is None,
                               reason='bpy (Blender 5.0 as a module) not installed')


def _scene(root: Path, sc, name: str = 'out') -> Path:
    (root / f'{name}.yaml').write_text(dump_scenario_yaml(sc))
    out = root / name
    assert main(['-q', 'scene', str(root / f'{name}.yaml'), '-o', str(out)]) == 0
    return out


@needs_bpy
def test_scene_files_are_complete_and_seeded(tmp_path):
    trimesh = pytest.importorskip('trimesh')
    a = _scene(tmp_path, tiny(), 'a')
    b = _scene(tmp_path, tiny(), 'b')
    c = _scene(tmp_path, tiny(seed=4), 'c')
    for name in ('scene.blend', 'scene.ply', 'objects.csv', 'markers.csv'):
        assert (a / 'scene' / name).stat().st_size > 0
    digest = {k: hashlib.sha256((d / 'scene' / 'scene.ply').read_bytes()).hexdigest()
              for k, d in (('a', a), ('b', b), ('c', c))}
    assert digest['a'] == digest['b'] != digest['c']
    mesh = trimesh.load(a / 'scene' / 'scene.ply', process=False)     # a real PLY reader
    rows = (a / 'scene' / 'objects.csv').read_text().splitlines()
    assert rows[0] == 'index,name,kind,x,y,z,qw,qx,qy,qz'
    kinds = {r.split(',')[2] for r in rows[1:]}
    assert {'terrain', 'pipe', 'support', 'bolt', 'flange', 'marker_platform',
            'aruco_markers', 'boulder', 'arch'} <= kinds
    record = json.loads((a / 'scene' / 'scene.json').read_text())
    assert len(mesh.faces) == record['triangles'] and len(mesh.vertices) == record['vertices']
    # the .blend opens and holds the world, both worlds and every object
    import bpy
    bpy.ops.wm.open_mainfile(filepath=str(a / 'scene' / 'scene.blend'))
    assert bpy.context.scene.world.name == 'uw_water_world'
    assert 'uw_uniform_world' in bpy.data.worlds
    assert len([o for o in bpy.data.objects if o.type == 'MESH']) == len(rows) - 1
    volume = bpy.context.scene.world.node_tree.nodes['Principled Volume']
    assert np.isclose(volume.inputs['Density'].default_value, 0.125)
    assert np.allclose(tuple(volume.inputs['Color'].default_value)[:3],
                       (0.014061, 0.146473, 0.34509), atol=1e-6)
    # the scene of another seed into the same folder: refused, the old scene kept
    assert main(['-q', 'scene', str(tmp_path / 'c.yaml'), '-o', str(a)]) == 2
    assert hashlib.sha256((a / 'scene' / 'scene.ply').read_bytes()).hexdigest() == digest['a']


@pytest.fixture(scope='module')
def rendered(tmp_path_factory):
    root = tmp_path_factory.mktemp('scene_render')
    sc = tiny()
    (root / 's.yaml').write_text(dump_scenario_yaml(sc))
    out = root / 'out'
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(out)]) == 0
    assert main(['-q', 'render', str(out), '--samples', '4']) == 0
    return sc, out


def _pose(out: Path):
    gt = np.loadtxt(out / 'mav0' / 'cam0' / 'groundtruth.csv', delimiter=',', comments='#',
                    ndmin=2)
    return gt[0, 0].astype(np.int64), quaternion_wxyz_matrix(gt[0, 4:8]), gt[0, 1:4]


@needs_bpy
def test_solvepnp_on_the_rendered_platform_recovers_the_camera_pose(rendered):
    sc, out = rendered
    stamp, r_wc, p_wc = _pose(out)
    # detect in the linear raw image: in the sRGB PNG the blurred edges cross mid-grey on
    # the black side, the markers shrink by 0.6 px and solvePnP puts the camera 2.6 cm too
    # far away (measured); linear: 0.3 px, 1.3 cm
    raw = cv2.imread(str(out / 'mav0' / 'cam0_uniform_raw' / 'data' / f'{stamp}.exr'),
                     cv2.IMREAD_UNCHANGED)
    grey = cv2.cvtColor(raw, cv2.COLOR_BGR2GRAY)
    image = np.clip(grey / np.percentile(grey, 99) * 255, 0, 255).astype(np.uint8)
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50),
                                       params)
    corners, ids, _ = detector.detectMarkers(image)
    assert ids is not None and sorted(ids.ravel().tolist()) == [3, 7, 11, 19]
    rows = np.loadtxt(out / 'scene' / 'markers.csv', delimiter=',', skiprows=1)
    world = np.vstack([rows[rows[:, 0] == m][np.argsort(rows[rows[:, 0] == m][:, 1]), 2:5]
                       for m in ids.ravel()])
    pixels = np.vstack([c[0] for c in corners])
    k = sc.vehicles[0].sensors.cameras[0].camera_matrix
    ok, rvec, tvec = cv2.solvePnP(world, pixels, k, None, flags=cv2.SOLVEPNP_ITERATIVE)
    assert ok
    r_cw = cv2.Rodrigues(rvec)[0]
    position = -r_cw.T @ tvec.ravel()
    angle = np.degrees(np.arccos(np.clip((np.trace(r_cw @ r_wc) - 1) / 2, -1.0, 1.0)))
    print('solvePnP error', position - p_wc, 'm', angle, 'deg')
    assert np.linalg.norm(position - p_wc) < 0.02, position - p_wc
    assert angle < 0.5, angle


@needs_bpy
def test_exported_mesh_agrees_with_rendered_depth(rendered):
    trimesh = pytest.importorskip('trimesh')
    sc, out = rendered
    stamp, r_wc, p_wc = _pose(out)
    depth = cv2.imread(str(out / 'mav0' / 'cam0_depth_exr' / 'data' / f'{stamp}.exr'),
                       cv2.IMREAD_UNCHANGED)
    mesh = trimesh.load(out / 'scene' / 'scene.ply', process=False)
    k = sc.vehicles[0].sensors.cameras[0].camera_matrix
    v, u = np.mgrid[0:depth.shape[0]:3, 0:depth.shape[1]:3]
    rays = np.column_stack([u.ravel(), v.ravel(), np.ones(u.size)]) @ np.linalg.inv(k).T
    directions = rays @ r_wc.T
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    locations, index, _ = mesh.ray.intersects_location(
        np.tile(p_wc, (len(directions), 1)), directions, multiple_hits=False)
    mesh_z = np.full(len(directions), np.nan)
    mesh_z[index] = ((locations - p_wc) @ r_wc)[:, 2]
    rendered_z = depth[v.ravel(), u.ravel()]
    both = np.isfinite(mesh_z) & np.isfinite(rendered_z)
    assert both.mean() > 0.9
    assert 3.0 < np.median(rendered_z[both]) < 8.0            # the test looks ~5 m away
    error = np.abs(mesh_z[both] - rendered_z[both])
    assert np.median(error) < 0.01, np.median(error)
    assert np.mean(error < 0.05) > 0.98


@needs_bpy
def test_vehicle_spotlights_light_the_water_image(rendered):
    sc, out = rendered
    stamp, _, _ = _pose(out)
    raw = cv2.imread(str(out / 'mav0' / 'cam0_raw' / 'data' / f'{stamp}.exr'),
                     cv2.IMREAD_UNCHANGED)
    # the lamps look where the camera looks: the image centre is lit, the corners dark
    h, w = raw.shape[:2]
    centre = raw[h // 3: 2 * h // 3, w // 3: 2 * w // 3].mean()
    corner = raw[: h // 8, : w // 8].mean()
    assert centre > 5 * corner > 0
    # the water tints everything blue-green: no red left at 5 m
    b, g, r = (raw[h // 3: 2 * h // 3, w // 3: 2 * w // 3, i].mean() for i in range(3))
    assert b > r and g > r


@needs_bpy
def test_shadow_mask_matches_ray_casts_to_the_lamps(rendered):
    trimesh = pytest.importorskip('trimesh')
    sc, out = rendered
    stamp, r_wc, p_wc = _pose(out)
    mask = cv2.imread(str(out / 'mav0' / 'cam0_shadow_exr' / 'data' / f'{stamp}.exr'),
                      cv2.IMREAD_UNCHANGED)
    normals = cv2.imread(str(out / 'mav0' / 'cam0_normal_exr' / 'data' / f'{stamp}.exr'),
                         cv2.IMREAD_UNCHANGED)[:, :, ::-1]
    depth = cv2.imread(str(out / 'mav0' / 'cam0_depth_exr' / 'data' / f'{stamp}.exr'),
                       cv2.IMREAD_UNCHANGED)
    job = json.loads((out / 'render' / 'job.json').read_text())
    lamps = [np.array(m) for m in job['frames'][0]['lights'].values()]
    assert len(lamps) == 2
    half_cone = LAMP_CONE_RAD / 2
    k = sc.vehicles[0].sensors.cameras[0].camera_matrix
    v, u = np.mgrid[0:mask.shape[0]:4, 0:mask.shape[1]:4]
    v, u = v.ravel(), u.ravel()
    ok = np.isfinite(depth[v, u]) & np.isfinite(mask[v, u])
    v, u = v[ok], u[ok]
    rays = np.column_stack([u, v, np.ones(len(u))]) @ np.linalg.inv(k).T
    points = p_wc + (rays * depth[v, u][:, None]) @ r_wc.T + normals[v, u] * 2e-3
    mesh = trimesh.load(out / 'scene' / 'scene.ply', process=False)
    lit_by, blocked = [], []
    for lamp in lamps:
        to_lamp = lamp[:3, 3] - points
        dist = np.linalg.norm(to_lamp, axis=1)
        beam = -lamp[:3, 2]                     # a Blender spot shines along its local -z
        inside = np.arccos(np.clip(-(to_lamp / dist[:, None]) @ beam, -1, 1)) < half_cone
        facing = np.sum(normals[v, u] * to_lamp, axis=1) > 0.0
        locations, index, _ = mesh.ray.intersects_location(points, to_lamp / dist[:, None],
                                                           multiple_hits=False)
        hit = np.zeros(len(points), dtype=bool)
        along = np.linalg.norm(locations - points[index], axis=1)   # ignore self-hits at edges
        hit[index] = (along > 0.25) & (along < dist[index] - 0.06)
        lit_by.append(inside & facing)
        blocked.append(hit)
    lit_by, blocked = np.array(lit_by), np.array(blocked)
    reached = lit_by.any(axis=0)
    full = reached & np.all(blocked | ~lit_by, axis=0)        # every lamp that reaches: blocked
    free = reached & ~np.any(blocked & lit_by, axis=0)
    values = mask[v, u]
    print('shadow mask: in full shadow', full.sum(), np.percentile(values[full], [10, 50, 90]),
          'unshadowed', free.sum(), np.percentile(values[free], [10, 50, 90]))
    assert full.sum() > 50 and free.sum() > 1000            # shadows are in view
    assert np.median(values[free]) > 0.95 and np.mean(values[free] > 0.8) > 0.95
    assert np.median(values[full]) < 0.05 and np.mean(values[full] < 0.2) > 0.9


@needs_bpy
def test_volume_light_passes_are_part_of_the_water_image(rendered):
    _, out = rendered
    stamp, _, _ = _pose(out)
    read = lambda folder: cv2.imread(  # noqa: E731
        str(out / 'mav0' / folder / 'data' / f'{stamp}.exr'), cv2.IMREAD_UNCHANGED)
    a, direct, indirect = read('cam0_raw'), read('cam0_voldirect'), read('cam0_volindirect')
    assert a.shape == direct.shape == indirect.shape
    assert direct.min() >= 0.0 and indirect.min() >= 0.0
    assert 0.0 < direct.mean() and 0.0 < indirect.mean()
    assert direct.mean() + indirect.mean() < a.mean()        # backscatter is part of A
    for kind in ('E', 'F', 'G'):
        assert (out / 'frames' / f'seqt1_veh0_camM0_{kind}-00000000.'
                f'{"png" if kind == "E" else "exr"}').exists()


@needs_bpy
def test_user_mesh_replaces_the_terrain(tmp_path):
    trimesh = pytest.importorskip('trimesh')
    box = trimesh.creation.box(extents=(10.0, 8.0, 1.0))
    box.apply_translation((0.0, 0.0, -0.5))
    box.export(tmp_path / 'seafloor.obj')
    scene = {'terrain': {'mesh': {'path': str(tmp_path / 'seafloor.obj'),
                                  'scale': [0.302147, 0.268642, 0.302147],
                                  'merge_distance_m': 0.01}},
             'pipeline': {'enabled': False}}
    out = _scene(tmp_path, tiny(scene=scene))
    mesh = trimesh.load(out / 'scene' / 'scene.ply', process=False)
    assert np.allclose(mesh.bounds, [[-1.510735, -1.074568, -0.302147],
                                     [1.510735, 1.074568, 0.0]], atol=1e-5)
    assert len(mesh.vertices) == 8                        # welded: the 8 corners of the box
    (tmp_path / 'broken.obj').write_text('this is not a mesh\n')
    bad = {**scene, 'terrain': {'mesh': {'path': str(tmp_path / 'broken.obj')}}}
    (tmp_path / 'bad.yaml').write_text(dump_scenario_yaml(tiny(scene=bad)))
    assert main(['-q', 'scene', str(tmp_path / 'bad.yaml'), '-o', str(tmp_path / 'bad')]) == 2


@needs_bpy
def test_generate_makes_the_whole_dataset_with_a_report(tmp_path, capsys):
    sc = tiny(resolution=(160, 90))
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    out = tmp_path / 'out'
    args = ['-q', 'generate', str(tmp_path / 's.yaml'), '-o', str(out), '--samples', '2']
    import re
    import subprocess
    import sys
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', *args[1:]],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    # the render time is measured on the first frame and said before the rest is rendered
    assert re.search(r'render: estimate: 0 of 1 frames to render x [\d.]+ s per frame',
                     done.stderr), done.stderr
    for path in ('scene/scene.blend', 'scene/scene.ply', 'mav0/cam0/data/0.png',
                 'mav0/cam0_shadow/data/0.png', 'mav0/cam0_voldirect/data/0.exr',
                 'bag/metadata.yaml', 'plots/states.png', 'report/report.md',
                 'report/mosaic_mav0_cam0.png'):
        assert (out / path).exists(), path
    report = (out / 'report' / 'report.md').read_text()
    assert '## Render' in report and '## Bag' in report and 'checks passed' in report
    assert 'median s by image type: A (with F, G) ' in report and ', C/D ' in report
    assert '`/cam0/image_raw`' in report and 'FAIL' not in report
    tiles = cv2.imread(str(out / 'report' / 'mosaic_mav0_cam0.png'))
    assert tiles.shape[1] == 7 * 240                          # A to G
    # run again on the same folder: resumes without --overwrite, every frame kept
    records = {p: p.stat().st_mtime_ns for p in (out / 'render' / 'worker').rglob('*.done.json')}
    assert records
    assert main(args) == 0
    assert {p: p.stat().st_mtime_ns for p in records} == records
    assert (out / 'report' / 'report.md').read_text() == report
    # another scenario in the same folder: refused, naming what would be discarded
    (tmp_path / 'other.yaml').write_text(dump_scenario_yaml(tiny(seed=4, resolution=(160, 90))))
    assert main(['-q', 'generate', str(tmp_path / 'other.yaml'), '-o', str(out)]) == 2
    assert 'rendered frames); pass --overwrite to replace it' in capsys.readouterr().err
    assert (out / 'report' / 'report.md').read_text() == report


@needs_bpy
def test_an_empty_world_is_a_scene_of_water_alone(tmp_path):
    """No terrain and no pipeline: an empty scene.ply, not a crash of the builder."""
    from uw_dataset.render.scene_builder import read_ply
    sc = scenario([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]], duration_s=1.0,
                  extra={'scene': {'terrain': {'kind': 'none'}, 'pipeline': {'enabled': False}}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    assert main(['-q', 'scene', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 0
    vertices, faces, owner = read_ply(tmp_path / 'out' / 'scene' / 'scene.ply')
    assert vertices.shape == (0, 3) and faces.shape == (0, 3) and owner.shape == (0,)
    assert (tmp_path / 'out' / 'scene' / 'objects.csv').read_text().splitlines() == [
        'index,name,kind,x,y,z,qw,qx,qy,qz']

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Build the underwater world in Blender: ``python -m uw_dataset.render.scene_builder JOB``.

Runs where ``bpy`` is (the bpy wheel, or ``blender --background --python
scene_builder.py -- JOB``) and needs only bpy, numpy, the standard library and
the numpy-only layout code (core.scene_layout). Job (JSON): ``scene`` (the
resolved ``scene:`` mapping), ``seed``, ``paths`` (waypoint xyz lists per
vehicle: where the terrain gets its fine tiles), ``textures`` (marker platform
name -> PNG made with cv2.aruco by the caller), ``output_dir``.

Writes into ``output_dir``: ``scene.blend`` (opens in the Blender GUI; world
``uw_water_world`` active, ``uw_uniform_world`` for B images), ``scene.ply``
(every triangle in world coordinates, binary little endian, float64 vertices,
a per-face ``object`` index into objects.csv) and ``objects.csv``
(``index,name,kind,x,y,z,qw,qx,qy,qz``) -- each under a temporary name, then
renamed. Exit codes: 0 done, 2 bad job or unreadable mesh, 3 failure.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.pipeline.layout import SCENE_BLEND, SCENE_MESH, SCENE_OBJECTS, SCENE_VEGETATION
from uw_dataset.render.blender_mesh import new_mesh
from uw_dataset.render.job import JobError, SceneJob, scene_line
from uw_dataset.render.materials import use_nodes

__all__ = ['main', 'build_scene', 'new_mesh', 'write_ply', 'read_ply']

EXIT_BAD_JOB = 2
EXIT_FAILED = 3
BEVEL_WIDTH_M = 0.006
_BEVELLED = ('pipe', 'bend_left', 'bend_right', 'flange', 'bolt', 'support')


class SceneJobError(ValueError):
    """The job is malformed or names a mesh Blender cannot read."""


def _tmp(path: Path) -> Path:
    return path.with_name(f'.{path.name}.tmp-{os.getpid()}{path.suffix}')


def _bevel(mesh, width_m: float, angle_deg: float = 30.0) -> None:
    """Bevel every edge sharper than ``angle_deg`` (thesis table 5.1: bevelled edges)."""
    import bmesh
    bm = bmesh.new()
    bm.from_mesh(mesh)
    limit = np.radians(angle_deg)
    edges = [e for e in bm.edges if e.is_manifold and e.calc_face_angle(0.0) > limit]
    bmesh.ops.bevel(bm, geom=edges, offset=width_m, segments=2, affect='EDGES',
                    clamp_overlap=True, profile=0.5)
    bm.to_mesh(mesh)
    bm.free()


def _smooth(mesh, sharp_deg: float = 40.0) -> None:
    """Smooth shading, keeping edges sharper than ``sharp_deg`` sharp."""
    mesh.shade_smooth()
    if hasattr(mesh, 'set_sharp_from_angle'):
        mesh.set_sharp_from_angle(angle=np.radians(sharp_deg))


def _link(name: str, mesh, material, matrix, collection) -> Any:
    import bpy
    import mathutils
    obj = bpy.data.objects.new(name, mesh)
    obj.matrix_world = mathutils.Matrix(np.asarray(matrix).tolist())
    if material is not None and not mesh.materials:
        mesh.materials.append(material)
    collection.objects.link(obj)
    return obj


def _world(water: dict[str, Any], uniform_strength: float, seed: int):
    import bpy
    world = bpy.data.worlds.new('uw_water_world')
    use_nodes(world)
    tree = world.node_tree
    tree.nodes.clear()
    out = tree.nodes.new('ShaderNodeOutputWorld')
    background = tree.nodes.new('ShaderNodeBackground')
    background.inputs['Color'].default_value = (0.0, 0.0, 0.0, 1.0)
    background.inputs['Strength'].default_value = 0.0
    volume = tree.nodes.new('ShaderNodeVolumePrincipled')
    volume.inputs['Color'].default_value = (*water['color'], 1.0)
    volume.inputs['Density'].default_value = water['density']
    volume.inputs['Anisotropy'].default_value = water['anisotropy']
    volume.inputs['Absorption Color'].default_value = (*water['absorption_color'], 1.0)
    if water.get('field'):                   # a turbidity field (world/water_field.py)
        from uw_dataset.render.water_nodes import water_field_group
        field = tree.nodes.new('ShaderNodeGroup')
        field.node_tree = water_field_group(water, seed)
        tree.links.new(field.outputs['Density'], volume.inputs['Density'])
        tree.links.new(field.outputs['Color'], volume.inputs['Color'])
    tree.links.new(background.outputs[0], out.inputs['Surface'])
    tree.links.new(volume.outputs[0], out.inputs['Volume'])
    uniform = bpy.data.worlds.new('uw_uniform_world')
    use_nodes(uniform)
    bg = uniform.node_tree.nodes.get('Background')
    bg.inputs['Color'].default_value = (1.0, 1.0, 1.0, 1.0)
    bg.inputs['Strength'].default_value = uniform_strength
    uniform.use_fake_user = True
    return world


def add_image_plane(scene, name: str, image: str, size_m: float, matrix) -> Any:
    """Add a square textured plane (marker platforms): image x = local x, image up = local y."""
    import bpy
    import mathutils

    from uw_dataset.render.materials import image_material
    mesh = bpy.data.meshes.new(name)
    half = size_m / 2.0
    mesh.from_pydata([(-half, -half, 0.0), (half, -half, 0.0), (half, half, 0.0),
                      (-half, half, 0.0)], [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new(name='UVMap')
    for loop, coords in zip(uv.data, ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))):
        loop.uv = coords
    mesh.materials.append(image_material(f'{name}_material', image))
    obj = bpy.data.objects.new(name, mesh)
    obj.matrix_world = mathutils.Matrix(np.asarray(matrix).tolist())
    scene.collection.objects.link(obj)
    return obj


def _import_mesh(spec: dict[str, Any], collection) -> Any:
    """Import a user's terrain mesh, join it, apply transforms and scale, weld (thesis 5.4.2)."""
    import bmesh
    import bpy
    import mathutils
    path = spec['path']
    suffix = Path(path).suffix.lower()
    before = set(bpy.data.objects)
    try:
        if suffix == '.obj':     # coordinates as written (z up), no Y-up conversion
            bpy.ops.wm.obj_import(filepath=path, forward_axis='Y', up_axis='Z')
        elif suffix == '.ply':
            bpy.ops.wm.ply_import(filepath=path, forward_axis='Y', up_axis='Z')
        elif suffix in ('.gltf', '.glb'):
            bpy.ops.import_scene.gltf(filepath=path)
        elif suffix == '.fbx':
            bpy.ops.import_scene.fbx(filepath=path)
        else:
            raise SceneJobError(f'{path}: unsupported mesh format')
    except RuntimeError as exc:
        raise SceneJobError(f'{path}: cannot import: {str(exc).strip().splitlines()[-1]}') \
            from None
    parts = [o for o in set(bpy.data.objects) - before if o.type == 'MESH']
    if not parts:
        raise SceneJobError(f'{path}: no mesh found in the file')
    parts.sort(key=lambda o: o.name)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    bm = bmesh.new()
    for part in parts:      # join with every transform (glTF orientation, parents) applied
        evaluated = part.evaluated_get(depsgraph)
        data = evaluated.to_mesh()
        data.transform(evaluated.matrix_world)
        bm.from_mesh(data)
        evaluated.to_mesh_clear()
    for obj in set(bpy.data.objects) - before:
        bpy.data.objects.remove(obj, do_unlink=True)
    scale = mathutils.Matrix.Diagonal((*spec['scale'], 1.0))
    from uw_dataset.base.rotations import euler_xyz_matrix
    pose = np.eye(4)
    pose[:3, :3] = euler_xyz_matrix(np.array(spec['rotation_rpy_rad']))
    pose[:3, 3] = spec['translation_m']
    bmesh.ops.transform(bm, matrix=mathutils.Matrix(pose.tolist()) @ scale, verts=bm.verts)
    if spec['merge_distance_m'] > 0.0:
        bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=spec['merge_distance_m'])
    mesh = bpy.data.meshes.new('terrain')
    bm.to_mesh(mesh)
    bm.free()
    if not len(mesh.polygons):
        raise SceneJobError(f'{path}: the mesh has no faces')
    mesh.materials.clear()
    mesh.shade_smooth()
    return mesh


def _add_terrain(layout: Any, terrain: dict, materials: dict, collection: Any,
                 rows: list) -> None:
    """Add the seafloor: the layout's terrain mesh, or a mesh file's."""
    if layout.terrain is not None:
        mesh = new_mesh('terrain', layout.terrain.vertices, layout.terrain.triangles)
        mesh.shade_smooth()
        mesh.normals_split_custom_set_from_vertices(layout.terrain.normals.tolist())
        terrain_obj = _link('terrain', mesh, materials['seafloor'], np.eye(4), collection)
        rows.append(('terrain', 'terrain', terrain_obj, np.eye(4)))
    elif terrain['kind'] == 'mesh':
        mesh = _import_mesh(terrain['mesh'], collection)
        terrain_obj = _link('terrain', mesh, materials['seafloor'], np.eye(4), collection)
        rows.append(('terrain', 'terrain', terrain_obj, np.eye(4)))


def _add_objects(layout: Any, materials: dict, collection: Any, rows: list) -> None:
    """Add the layout's meshes (bevelled, smoothed) and every object instancing one."""
    data = {}
    for key, (vertices, faces) in layout.meshes.items():
        mesh = new_mesh(key, vertices, faces)
        if key in _BEVELLED or key.startswith('platform_'):
            _bevel(mesh, BEVEL_WIDTH_M if key != 'support' else 0.015)
        _smooth(mesh)
        data[key] = mesh
    for obj in layout.objects:
        rows.append((obj.name, obj.kind, _link(obj.name, data[obj.mesh], materials[obj.material],
                                               obj.matrix, collection), obj.matrix))


def _add_markers(scene: Any, markers: list, textures: dict, rows: list) -> None:
    """Add each ArUco marker platform's image plane."""
    from uw_dataset.base.rotations import euler_xyz_matrix
    for platform in markers:
        matrix = np.eye(4)
        matrix[:3, :3] = euler_xyz_matrix(np.array(platform['pose'][3:]))
        matrix[:3, 3] = platform['pose'][:3]
        plane = add_image_plane(scene, platform['name'], textures[platform['name']],
                                platform['size_m'], matrix)
        rows.append((platform['name'], 'aruco_markers', plane, matrix))


def _add_vegetation(layout: Any, collection: Any, rows: list) -> None:
    """Add the seagrass patches (scene.ply gets the blades at rest)."""
    if not layout.vegetation:
        return
    from uw_dataset.render.vegetation_scene import add_vegetation
    from uw_dataset.world.vegetation import blade_mesh
    for entry, blades in enumerate(layout.vegetation):
        if len(blades):
            obj = add_vegetation(collection, entry, blades)
            rows.append((obj.name, 'vegetation', blade_mesh(blades, None), np.eye(4)))


def build_scene(job: SceneJob) -> dict[str, Any]:
    """Build the scene of a job into the current (emptied) Blender file; returns stats."""
    import bpy

    from uw_dataset.world.scene_layout import build_layout
    from uw_dataset.render.materials import build_materials

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.name = 'uw_dataset'
    spec = job.scene
    start = time.monotonic()
    layout = build_layout(spec, job.seed, [np.asarray(p) for p in job.paths])
    layout_s = time.monotonic() - start
    growth = spec.get('growth')
    if growth:                               # the algae film: on the grown kinds' materials
        growth = {**growth, 'materials': sorted({o.material for o in layout.objects
                                                 if o.kind in growth['on']})}
    materials = build_materials(float(spec.get('sand_rock_threshold', 0.836)), growth)
    collection = bpy.data.collections.new('uw_world')
    scene.collection.children.link(collection)
    rows: list[tuple[str, str, Any, np.ndarray]] = []   # name, kind, object, world pose
    _add_terrain(layout, spec.get('terrain') or {'kind': 'none'}, materials, collection, rows)
    _add_objects(layout, materials, collection, rows)
    _add_markers(scene, spec.get('markers', []), job.textures, rows)
    _add_vegetation(layout, collection, rows)
    water = spec.get('water')
    if water is not None:
        scene.world = _world(water, float(spec.get('uniform_light', {}).get('strength', 1.0)),
                             int(job.seed))
    scene.render.engine = 'CYCLES'
    return {'rows': rows, 'layout_s': layout_s, 'vegetation': layout.vegetation,
            'terrain_vertices':
            0 if layout.terrain is None else len(layout.terrain.vertices)}


def _world_triangles(obj, matrix: np.ndarray, cache: dict) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(obj, tuple):               # triangles made in numpy (the vegetation at rest)
        return obj[0] @ matrix[:3, :3].T + matrix[:3, 3], obj[1]
    mesh = obj.data
    if mesh.name not in cache:
        mesh.calc_loop_triangles()
        verts = np.empty(len(mesh.vertices) * 3)
        mesh.vertices.foreach_get('co', verts)
        tris = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
        mesh.loop_triangles.foreach_get('vertices', tris)
        cache[mesh.name] = (verts.reshape(-1, 3), tris.reshape(-1, 3))
    verts, tris = cache[mesh.name]
    return verts @ matrix[:3, :3].T + matrix[:3, 3], tris


def write_ply(path: Path, vertices: np.ndarray, triangles: np.ndarray,
              object_index: np.ndarray) -> None:
    """Binary little-endian PLY: double x y z; faces uchar count + int indices, int object."""
    header = ('ply\nformat binary_little_endian 1.0\ncomment uw_dataset scene ground truth, '
              'world frame, metres\n'
              f'element vertex {len(vertices)}\nproperty double x\nproperty double y\n'
              f'property double z\nelement face {len(triangles)}\n'
              'property list uchar int vertex_indices\nproperty int object\nend_header\n')
    face = np.zeros(len(triangles), dtype=[('n', 'u1'), ('v', '<i4', (3,)), ('o', '<i4')])
    face['n'] = 3
    face['v'] = triangles
    face['o'] = object_index
    with open(path, 'wb') as stream:
        stream.write(header.encode('ascii'))
        stream.write(np.ascontiguousarray(vertices, dtype='<f8').tobytes())
        stream.write(face.tobytes())


def read_ply(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a PLY written by :func:`write_ply` back (vertices, triangles, object index)."""
    raw = Path(path).read_bytes()
    end = raw.index(b'end_header\n') + len(b'end_header\n')
    header = raw[:end].decode('ascii').split('\n')
    counts = {line.split()[1]: int(line.split()[2]) for line in header
              if line.startswith('element')}
    nv, nf = counts['vertex'], counts['face']
    vertices = np.frombuffer(raw, dtype='<f8', count=3 * nv, offset=end).reshape(nv, 3)
    face = np.frombuffer(raw, dtype=[('n', 'u1'), ('v', '<i4', (3,)), ('o', '<i4')], count=nf,
                         offset=end + 24 * nv)
    return vertices, face['v'].astype(np.int64), face['o'].astype(np.int64)


def _export(rows: list, output_dir: Path) -> dict[str, Any]:
    from uw_dataset.base.rotations import matrix_quaternion_wxyz
    cache: dict = {}
    all_v, all_t, all_o, lines, offset = [], [], [], ['index,name,kind,x,y,z,qw,qx,qy,qz'], 0
    for index, (name, kind, obj, m) in enumerate(rows):
        v, t = _world_triangles(obj, m, cache)
        all_v.append(v)
        all_t.append(t + offset)
        all_o.append(np.full(len(t), index))
        offset += len(v)
        q = matrix_quaternion_wxyz(m[:3, :3])
        lines.append(f'{index},{name},{kind},' + ','.join(repr(float(c)) for c in
                                                          (*m[:3, 3], *q)))
    if not rows:                             # an empty world (no terrain, no objects): water
        all_v, all_t, all_o = [np.zeros((0, 3))], [np.zeros((0, 3), np.int64)], [np.zeros(0)]
    vertices, triangles = np.concatenate(all_v), np.concatenate(all_t)
    ply = output_dir / SCENE_MESH
    write_ply(_tmp(ply), vertices, triangles, np.concatenate(all_o))
    os.replace(_tmp(ply), ply)
    csv = output_dir / SCENE_OBJECTS
    _tmp(csv).write_text('\n'.join(lines) + '\n')
    os.replace(_tmp(csv), csv)
    return {'vertices': len(vertices), 'triangles': len(triangles), 'objects': len(rows)}


def run_job(job_path: Path) -> dict[str, Any]:
    """Build, save and export the scene of a job file; returns statistics."""
    import bpy
    job = SceneJob.load(job_path)
    output_dir = Path(job.output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    for stale in output_dir.glob('.*.tmp-*'):
        stale.unlink()
    start = time.monotonic()
    stats = build_scene(job)
    build_s = time.monotonic() - start
    blend = output_dir / SCENE_BLEND
    bpy.ops.wm.save_as_mainfile(filepath=str(_tmp(blend)), check_existing=False, compress=True)
    os.replace(_tmp(blend), blend)
    exported = _export(stats['rows'], output_dir)
    if stats['vegetation']:
        from uw_dataset.world.vegetation import write_blades
        csv = output_dir / SCENE_VEGETATION
        write_blades(_tmp(csv), stats['vegetation'])
        os.replace(_tmp(csv), csv)
    return {**exported, 'terrain_vertices': stats['terrain_vertices'],
            'layout_s': round(stats['layout_s'], 3), 'build_s': round(build_s, 3),
            'total_s': round(time.monotonic() - start, 3)}


def main(argv: list[str] | None = None) -> int:
    """Entry point; the job path is the last argument (after ``--`` under Blender)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if '--' in argv:
        argv = argv[argv.index('--') + 1:]
    if len(argv) != 1:
        sys.stderr.write('usage: python -m uw_dataset.render.scene_builder JOB.json\n')
        return EXIT_BAD_JOB
    try:
        stats = run_job(Path(argv[0]))
    except (SceneJobError, JobError) as exc:
        sys.stderr.write(f'uw_dataset scene builder: error: {exc}\n')
        return EXIT_BAD_JOB
    except Exception as exc:  # noqa: BLE001 - any Blender failure is a failed build
        sys.stderr.write(f'uw_dataset scene builder: failed: {exc!r}\n')
        return EXIT_FAILED
    sys.stdout.write(scene_line(stats) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())

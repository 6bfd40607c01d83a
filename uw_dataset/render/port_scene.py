# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A camera's housing port as glass in the Blender scene (config/camera_port.py).

Each glass surface is its own mesh, parented to the camera object (so it follows the
camera's motion blur), with a clear Glass BSDF whose IOR is the ratio across it: the
inner surface (air | glass, normals towards the camera: a ray from the camera enters)
``glass_ior``, the outer one (glass | water, normals away from the camera: the ray
leaves through it) ``glass_ior / water_ior`` -- Cycles refracts with IOR on entering
and 1 / IOR on leaving. A flat port is two parallel squares wide enough for the whole
view; a dome two concentric hemispheres (256 x 128 smooth quads: under 5 um from the
sphere at 5 cm). core/port.py traces the same surfaces analytically.

Only bpy, numpy and the standard library are used (render worker contract).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from uw_dataset.render.camera import OPTICAL_TO_BLENDER
from uw_dataset.render.materials import use_nodes

__all__ = ['add_port', 'port_of']


def port_of(spec: Any) -> Any:
    """Return the config Port of a job's PortGlass."""
    from uw_dataset.config.camera_port import Port
    return Port(type=spec.type, thickness_m=spec.thickness_m, glass_ior=spec.glass_ior,
                water_ior=spec.water_ior, air_gap_m=spec.air_gap_m,
                tilt_rad=tuple(spec.tilt_rad), radius_m=spec.radius_m,
                decentring_m=tuple(spec.decentring_m))


def _glass(name: str, ior: float) -> Any:
    import bpy
    material = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    use_nodes(material)
    tree = material.node_tree
    tree.nodes.clear()
    glass = tree.nodes.new('ShaderNodeBsdfGlass')
    glass.inputs['IOR'].default_value = ior
    glass.inputs['Roughness'].default_value = 0.0
    glass.inputs['Color'].default_value = (1.0, 1.0, 1.0, 1.0)
    output = tree.nodes.new('ShaderNodeOutputMaterial')
    tree.links.new(glass.outputs[0], output.inputs['Surface'])
    return material


def _mesh_object(scene: Any, cam_obj: Any, name: str, vertices: np.ndarray,
                 faces: list[tuple[int, ...]], towards_camera: bool, material: Any,
                 smooth: bool) -> Any:
    """Add a mesh (optical-frame vertices) parented to the camera, normals as asked."""
    import bpy
    mesh = bpy.data.meshes.new(name)
    local = vertices @ OPTICAL_TO_BLENDER           # Blender camera axes (diag: symmetric)
    mesh.from_pydata(local.tolist(), [], faces)
    mesh.update()
    centre = np.array(mesh.polygons[0].center)      # the camera at the local origin
    if (float(np.dot(np.array(mesh.polygons[0].normal), -centre)) > 0.0) != towards_camera:
        mesh.flip_normals()
    for polygon in mesh.polygons:
        polygon.use_smooth = smooth
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)
    obj.parent = cam_obj
    obj.matrix_parent_inverse.identity()
    obj.matrix_basis.identity()
    return obj


def _flat_surfaces(port: Any, half_fov_tan: float) -> list[tuple[np.ndarray, list]]:
    from uw_dataset.core.port import port_normal
    n = port_normal(port)
    e1 = np.cross(n, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    out = []
    for distance in (port.air_gap_m, port.air_gap_m + port.thickness_m):
        half = 1.5 * distance * half_fov_tan + 0.05     # the view at its tilt, with margin
        corners = [n * distance + half * (a * e1 + b * e2)
                   for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        out.append((np.array(corners), [(0, 1, 2, 3)]))
    return out


def _hemisphere(centre: np.ndarray, radius: float, segments: int = 256, rings: int = 128
                ) -> tuple[np.ndarray, list]:
    """Return a hemisphere about +z (a little past the equator): vertices and quads."""
    polar = np.linspace(0.0, math.pi / 2 + 0.05, rings + 1)[1:]
    azimuth = np.linspace(0.0, 2 * math.pi, segments, endpoint=False)
    p, a = np.meshgrid(polar, azimuth, indexing='ij')
    ring = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], -1)
    vertices = np.vstack([[0.0, 0.0, 1.0], ring.reshape(-1, 3)]) * radius + centre
    faces: list[tuple[int, ...]] = [(0, 1 + j, 1 + (j + 1) % segments) for j in range(segments)]
    for i in range(rings - 1):
        for j in range(segments):
            a0, a1 = 1 + i * segments + j, 1 + i * segments + (j + 1) % segments
            faces.append((a0, a0 + segments, a1 + segments, a1))
    return vertices, faces


def add_port(scene: Any, cam_obj: Any, name: str, spec: Any, half_fov_tan: float) -> list:
    """Add a camera's port glass (parented to ``cam_obj``); return its objects."""
    port = port_of(spec)
    inner = _glass(f'uw_port_inner_{port.glass_ior:g}', port.glass_ior)
    outer = _glass(f'uw_port_outer_{port.glass_ior:g}_{port.water_ior:g}',
                   port.glass_ior / port.water_ior)
    if port.type == 'flat':
        (v_in, f_in), (v_out, f_out) = _flat_surfaces(port, half_fov_tan)
        smooth = False
    else:
        centre = np.asarray(port.decentring_m, dtype=np.float64)
        v_in, f_in = _hemisphere(centre, port.radius_m)
        v_out, f_out = _hemisphere(centre, port.radius_m + port.thickness_m)
        smooth = True
    return [_mesh_object(scene, cam_obj, f'uw_port_{name}_inner', v_in, f_in, True, inner,
                         smooth),
            _mesh_object(scene, cam_obj, f'uw_port_{name}_outer', v_out, f_out, False, outer,
                         smooth)]

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Procedural materials of the scene (bpy only; thesis 5.4.5-5.4.7).

Every texture is procedural noise in object coordinates offset by the object's
world location (Object Info), so identical assets side by side differ and
nothing repeats (thesis 5.4.7). Colours are the surfaces' own: the blue-green
cast comes from the water volume only.

* ``seafloor`` (terrain and rocks): sand where the shading normal's z exceeds
  the threshold (0.836, thesis 5.4.5, blended over 0.06), rock elsewhere; sand
  has ripples (distorted waves) and grain, rock cracks (Voronoi) and fractal
  bumps; bump mapping only, so the geometry -- and the exported mesh -- stay exact.
* ``pipe_paint``: yellow paint with slight roughness variation; rust only inside a
  mask from a larger, blocky noise (noise of coordinates snapped to 0.25 m).
* ``concrete``: grey with fractal variation and dirt growing towards the foot.
* ``bolt_metal``: steel with rust patches. ``platform``: the grey marker plate.
"""
from __future__ import annotations

__all__ = ['build_materials', 'image_material', 'translucent_material', 'use_nodes']


def use_nodes(block) -> None:
    """Give a material or world its node tree (Blender 4.x; from 5.0 always there)."""
    import bpy
    if bpy.app.version < (5, 0, 0):
        block.use_nodes = True


class _Tree:
    """Small helper around a material node tree."""

    def __init__(self, name: str) -> None:
        import bpy
        self.material = bpy.data.materials.new(name)
        use_nodes(self.material)
        self.tree = self.material.node_tree
        self.tree.nodes.clear()
        self.output = self.node('ShaderNodeOutputMaterial')
        self.bsdf = self.node('ShaderNodeBsdfPrincipled')
        self.link(self.bsdf.outputs['BSDF'], self.output.inputs['Surface'])

    def node(self, kind: str, **inputs):
        node = self.tree.nodes.new(kind)
        for key, value in inputs.items():
            if key.startswith('_'):
                setattr(node, key[1:], value)
            else:
                node.inputs[key].default_value = value
        return node

    def link(self, out, into) -> None:
        self.tree.links.new(out, into)

    def coords(self):
        """Object coordinates + the object's world location."""
        tex = self.node('ShaderNodeTexCoord')
        info = self.node('ShaderNodeObjectInfo')
        add = self.node('ShaderNodeVectorMath', _operation='ADD')
        self.link(tex.outputs['Object'], add.inputs[0])
        self.link(info.outputs['Location'], add.inputs[1])
        return add.outputs['Vector']

    def noise(self, vector, scale: float, detail: float = 4.0, roughness: float = 0.5):
        node = self.node('ShaderNodeTexNoise', Scale=scale, Detail=detail, Roughness=roughness)
        node.noise_dimensions = '3D'
        self.link(vector, node.inputs['Vector'])
        return node

    def map_range(self, value, a: float, b: float, lo: float = 0.0, hi: float = 1.0):
        node = self.node('ShaderNodeMapRange')
        node.clamp = True
        node.inputs['From Min'].default_value = a
        node.inputs['From Max'].default_value = b
        node.inputs['To Min'].default_value = lo
        node.inputs['To Max'].default_value = hi
        self.link(value, node.inputs['Value'])
        return node.outputs['Result']

    def mix_color(self, factor, a, b):
        node = self.node('ShaderNodeMix', _data_type='RGBA')
        self.link(factor, node.inputs[0])
        for socket, value in ((node.inputs[6], a), (node.inputs[7], b)):
            if isinstance(value, tuple):
                socket.default_value = (*value, 1.0)
            else:
                self.link(value, socket)
        return node.outputs[2]

    def mix_float(self, factor, a, b):
        node = self.node('ShaderNodeMix', _data_type='FLOAT')
        self.link(factor, node.inputs[0])
        for socket, value in ((node.inputs[2], a), (node.inputs[3], b)):
            if isinstance(value, (int, float)):
                socket.default_value = value
            else:
                self.link(value, socket)
        return node.outputs[0]

    def math(self, operation: str, a, b):
        node = self.node('ShaderNodeMath', _operation=operation)
        for socket, value in ((node.inputs[0], a), (node.inputs[1], b)):
            if isinstance(value, (int, float)):
                socket.default_value = value
            else:
                self.link(value, socket)
        return node.outputs[0]

    def bump(self, height, strength, distance: float) -> None:
        node = self.node('ShaderNodeBump', Distance=distance)
        if isinstance(strength, (int, float)):
            node.inputs['Strength'].default_value = strength
        else:
            self.link(strength, node.inputs['Strength'])
        self.link(height, node.inputs['Height'])
        self.link(node.outputs['Normal'], self.bsdf.inputs['Normal'])


def _seafloor(threshold: float):
    t = _Tree('seafloor')
    co = t.coords()
    geometry = t.node('ShaderNodeNewGeometry')
    split = t.node('ShaderNodeSeparateXYZ')
    t.link(geometry.outputs['Normal'], split.inputs[0])
    sand_mask = t.map_range(split.outputs['Z'], threshold, min(threshold + 0.06, 1.0))
    # sand: colour patches, ripples of ~0.6 m distorted by noise, fine grain
    patches = t.noise(co, 0.35, 3.0)
    sand_col = t.mix_color(patches.outputs['Fac'], (0.36, 0.31, 0.23), (0.52, 0.46, 0.35))
    waves = t.node('ShaderNodeTexWave', Scale=1.6, Distortion=6.0, Detail=3.0)
    waves.wave_type = 'BANDS'
    t.link(co, waves.inputs['Vector'])
    grain = t.noise(co, 40.0, 2.0)
    sand_h = t.math('ADD', t.math('MULTIPLY', waves.outputs['Fac'], 0.6),
                    t.math('MULTIPLY', grain.outputs['Fac'], 0.4))
    # rock: fractal bumps, strata-like colour bands, sparse thin cracks in warped space
    bumps = t.noise(co, 2.0, 10.0, 0.62)
    warp = t.noise(co, 0.8, 3.0)
    warped = t.node('ShaderNodeVectorMath', _operation='MULTIPLY_ADD')
    t.link(warp.outputs['Color'], warped.inputs[0])
    warped.inputs[1].default_value = (1.5, 1.5, 1.5)
    t.link(co, warped.inputs[2])
    cracks = t.node('ShaderNodeTexVoronoi', Scale=0.7)
    cracks.feature = 'DISTANCE_TO_EDGE'
    t.link(warped.outputs['Vector'], cracks.inputs['Vector'])
    tone = t.noise(co, 0.5, 4.0)
    rock_col = t.mix_color(tone.outputs['Fac'], (0.12, 0.11, 0.10), (0.33, 0.30, 0.26))
    rock_col = t.mix_color(bumps.outputs['Fac'], (0.09, 0.085, 0.08), rock_col)
    crack_dark = t.map_range(cracks.outputs['Distance'], 0.0, 0.015)
    rock_col = t.mix_color(t.math('SUBTRACT', 1.0, crack_dark), rock_col, (0.06, 0.055, 0.05))
    rock_h = t.math('ADD', bumps.outputs['Fac'], t.math('MULTIPLY', crack_dark, 0.3))
    t.link(t.mix_color(sand_mask, rock_col, sand_col), t.bsdf.inputs['Base Color'])
    t.link(t.mix_float(sand_mask, 0.8, 0.95), t.bsdf.inputs['Roughness'])
    t.bump(t.mix_float(sand_mask, rock_h, sand_h), t.mix_float(sand_mask, 0.7, 0.3), 0.05)
    return t.material


def _pipe_paint():
    t = _Tree('pipe_paint')
    co = t.coords()
    snap = t.node('ShaderNodeVectorMath', _operation='SNAP')
    t.link(co, snap.inputs[0])
    snap.inputs[1].default_value = (0.25, 0.25, 0.25)
    blocky = t.noise(snap.outputs['Vector'], 0.7, 2.0)
    edge = t.noise(co, 6.0, 6.0, 0.6)
    block_mask = t.map_range(blocky.outputs['Fac'], 0.52, 0.56)
    rust_mask = t.math('MULTIPLY', block_mask, t.map_range(edge.outputs['Fac'], 0.42, 0.5))
    rust_tone = t.noise(co, 15.0, 4.0)
    rust_col = t.mix_color(rust_tone.outputs['Fac'], (0.18, 0.07, 0.02), (0.42, 0.2, 0.06))
    rough = t.noise(co, 4.0, 2.0)
    paint_rough = t.map_range(rough.outputs['Fac'], 0.3, 0.7, 0.3, 0.45)
    t.link(t.mix_color(rust_mask, (0.78, 0.5, 0.04), rust_col), t.bsdf.inputs['Base Color'])
    t.link(t.mix_float(rust_mask, paint_rough, 0.9), t.bsdf.inputs['Roughness'])
    t.bump(t.math('MULTIPLY', rust_mask, rust_tone.outputs['Fac']), 0.5, 0.01)
    return t.material


def _concrete():
    t = _Tree('concrete')
    co = t.coords()
    tex = t.node('ShaderNodeTexCoord')
    split = t.node('ShaderNodeSeparateXYZ')
    t.link(tex.outputs['Object'], split.inputs[0])
    foot = t.map_range(split.outputs['Z'], 0.5, -1.0)        # 0 at the top, 1 at the foot
    variation = t.noise(co, 8.0, 6.0, 0.6)
    dirt_noise = t.noise(co, 2.5, 5.0)
    dirt = t.math('MULTIPLY', foot, t.map_range(dirt_noise.outputs['Fac'], 0.35, 0.65))
    base = t.mix_color(variation.outputs['Fac'], (0.32, 0.32, 0.30), (0.5, 0.5, 0.47))
    t.link(t.mix_color(dirt, base, (0.12, 0.1, 0.07)), t.bsdf.inputs['Base Color'])
    t.bsdf.inputs['Roughness'].default_value = 0.9
    grain = t.noise(co, 60.0, 2.0)
    t.bump(grain.outputs['Fac'], 0.3, 0.005)
    return t.material


def _bolt_metal():
    t = _Tree('bolt_metal')
    co = t.coords()
    patches = t.noise(co, 25.0, 4.0)
    rust = t.map_range(patches.outputs['Fac'], 0.5, 0.6)
    t.link(t.mix_color(rust, (0.55, 0.55, 0.56), (0.3, 0.13, 0.04)), t.bsdf.inputs['Base Color'])
    t.link(t.mix_float(rust, 1.0, 0.0), t.bsdf.inputs['Metallic'])
    t.link(t.mix_float(rust, 0.35, 0.85), t.bsdf.inputs['Roughness'])
    return t.material


def _platform():
    t = _Tree('platform')
    t.bsdf.inputs['Base Color'].default_value = (0.3, 0.3, 0.3, 1.0)
    t.bsdf.inputs['Roughness'].default_value = 0.8
    return t.material


def _barnacle():
    t = _Tree('barnacle')
    co = t.coords()
    tone = t.noise(co, 40.0, 3.0)
    t.link(t.mix_color(tone.outputs['Fac'], (0.42, 0.4, 0.34), (0.62, 0.6, 0.52)),
           t.bsdf.inputs['Base Color'])
    t.bsdf.inputs['Roughness'].default_value = 0.85
    return t.material


def fouled(material, cover: float) -> None:
    """Lay an algae film over ``cover`` (0 ... 1) of a material's surface (its base colour)."""
    tree = material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == 'BSDF_PRINCIPLED')
    socket = bsdf.inputs['Base Color']
    source = socket.links[0].from_socket if socket.links else None
    coords = tree.nodes.new('ShaderNodeTexCoord')      # object space, metres: not stretched
    noise = tree.nodes.new('ShaderNodeTexNoise')
    noise.inputs['Scale'].default_value = 3.0
    noise.inputs['Detail'].default_value = 6.0
    tree.links.new(coords.outputs['Object'], noise.inputs['Vector'])
    ramp = tree.nodes.new('ShaderNodeMapRange')   # film where the noise is above 1 - cover
    ramp.inputs['From Min'].default_value = 0.5 - 0.2 * (2.0 * cover - 1.0) - 0.03
    ramp.inputs['From Max'].default_value = 0.5 - 0.2 * (2.0 * cover - 1.0) + 0.03
    tree.links.new(noise.outputs['Fac'], ramp.inputs['Value'])
    mix = tree.nodes.new('ShaderNodeMix')
    mix.data_type = 'RGBA'
    if source is not None:
        tree.links.new(source, mix.inputs['A'])
    else:
        mix.inputs['A'].default_value = tuple(socket.default_value)
    mix.inputs['B'].default_value = (0.07, 0.14, 0.04, 1.0)
    tree.links.new(ramp.outputs['Result'], mix.inputs['Factor'])
    tree.links.new(mix.outputs['Result'], socket)


def build_materials(sand_rock_threshold: float, growth: dict | None = None) -> dict:
    """Create every scene material; returns them by name.

    With ``growth`` (the resolved ``scene.growth``): the barnacles' material, and an
    algae film over ``algae_cover`` of the materials of the kinds it grows on.
    """
    seafloor = _seafloor(sand_rock_threshold)
    out = {'seafloor': seafloor, 'rock': seafloor,
           'pipe_paint': _pipe_paint(), 'concrete': _concrete(),
           'bolt_metal': _bolt_metal(), 'platform': _platform()}
    if growth:
        out['barnacle'] = _barnacle()
        if float(growth.get('algae_cover', 0.0)) > 0.0:
            for name in growth.get('materials', []):
                if name in out and name not in ('seafloor', 'rock'):
                    fouled(out[name], float(growth['algae_cover']))
    return out


def translucent_material(name: str, color, translucency: float, variation: float = 0.0):
    """Diffuse and translucent mixed: thin scatterers the lamps light through (snow, leaves).

    ``variation`` > 0 darkens or brightens each instance's colour by up to that share
    (Object Info's per-instance random), so no two blades of a meadow look alike.
    """
    import bpy
    material = bpy.data.materials.new(name)
    use_nodes(material)
    tree = material.node_tree
    tree.nodes.clear()
    diffuse = tree.nodes.new('ShaderNodeBsdfDiffuse')
    translucent = tree.nodes.new('ShaderNodeBsdfTranslucent')
    for node in (diffuse, translucent):
        node.inputs['Color'].default_value = (*color, 1.0)
    if variation > 0.0:
        info = tree.nodes.new('ShaderNodeObjectInfo')
        tone = tree.nodes.new('ShaderNodeMapRange')
        tone.inputs['To Min'].default_value = 1.0 - variation
        tone.inputs['To Max'].default_value = 1.0 + variation
        tree.links.new(info.outputs['Random'], tone.inputs['Value'])
        scale = tree.nodes.new('ShaderNodeVectorMath')
        scale.operation = 'SCALE'
        scale.inputs[0].default_value = tuple(color)
        tree.links.new(tone.outputs['Result'], scale.inputs['Scale'])
        for node in (diffuse, translucent):
            tree.links.new(scale.outputs['Vector'], node.inputs['Color'])
    mix = tree.nodes.new('ShaderNodeMixShader')
    mix.inputs['Fac'].default_value = translucency
    output = tree.nodes.new('ShaderNodeOutputMaterial')
    tree.links.new(diffuse.outputs[0], mix.inputs[1])
    tree.links.new(translucent.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], output.inputs['Surface'])
    return material


def image_material(name: str, image_path: str):
    """Make a matte material showing an image (nearest-pixel lookup: crisp marker edges)."""
    import bpy
    t = _Tree(name)
    texture = t.node('ShaderNodeTexImage')
    texture.image = bpy.data.images.load(str(image_path))
    texture.interpolation = 'Closest'
    t.link(texture.outputs['Color'], t.bsdf.inputs['Base Color'])
    t.bsdf.inputs['Roughness'].default_value = 1.0
    return t.material

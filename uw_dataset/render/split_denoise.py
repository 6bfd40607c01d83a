# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Split denoising of the water image A: the water's light apart from the surfaces'.

Cycles' own denoiser sees the sum of everything a pixel receives. In water that
sum has two parts of very different character: the light of the surfaces (seen
through the water, textured, its edges told by the albedo and normal guides) and
the light the water itself scatters towards the camera (Cycles' Volume Direct
and Volume Indirect passes, thesis types F and G: smooth, but noisy -- G at 32
samples has 17x more noise than signal -- and not described by the guides at
all). Here the A render runs with Cycles' denoiser off and the compositor
denoises the three parts separately with OpenImageDenoise: surface = noisy
image - F - G, guided as the preset says (DENOISE_GUIDING); F and G unguided
(measured better than guided, 320x180: relative error 1.7e-4 vs 3.8e-4 for F,
0.012 vs 0.013 for G). OpenImageDenoise takes G's sparse bright samples for noise
and loses 5-8 % of its energy (measured: image mean 5.5 % below the references'
at 96 samples, 7.9 % at 32), so denoised G is scaled per channel to the raw
pass's image mean (an unbiased estimate; Levels node). A is their sum.

The compositor also writes the frame's passes file (one multilayer half-float
EXR): ``Combined`` (the split-denoised A), ``Noisy Image``, the raw ``Volume
Direct`` / ``Volume Indirect`` passes and their denoised versions under
DENOISED_PASSES. The other renders of a frame (E, B, C/D) run without the
compositor.
"""
from __future__ import annotations

import contextlib
from pathlib import Path

__all__ = ['DENOISED_PASSES', 'build_tree', 'split_denoising', 'store_guides']

# raw Cycles pass -> the name of its denoised version in the passes EXR
DENOISED_PASSES = {'Volume Direct': 'Volume Direct Denoised',
                   'Volume Indirect': 'Volume Indirect Denoised'}

_TREE = 'uw_split_denoise'


class _Tree:
    """The node-making steps of one split-denoising compositor tree."""

    def __init__(self, tree, guiding: str) -> None:
        self.nodes, self.links = tree.nodes, tree.links
        self.layer = self.nodes.new('CompositorNodeRLayers').outputs
        self.guiding = guiding

    def vector_math(self, operation: str, a, b):
        """Return ``a <operation> b`` per channel."""
        node = self.nodes.new('ShaderNodeVectorMath')
        node.operation = operation
        self.links.new(a, node.inputs[0])
        self.links.new(b, node.inputs[1])
        return node.outputs[0]

    def denoised(self, image, guides: bool):
        """Return ``image`` through OIDN (with the guides of ``guiding`` where ``guides``)."""
        node = self.nodes.new('CompositorNodeDenoise')
        self.links.new(image, node.inputs['Image'])
        if guides and self.guiding in ('albedo', 'albedo_normal'):
            self.links.new(self.layer['Denoising Albedo'], node.inputs['Albedo'])
        if guides and self.guiding == 'albedo_normal':
            self.links.new(self.layer['Denoising Normal'], node.inputs['Normal'])
        return node.outputs['Image']

    def mean_kept(self, image, raw):
        """Return ``image`` scaled per channel so that its image mean is the raw pass's."""
        nodes, links = self.nodes, self.links
        combine = nodes.new('CompositorNodeCombineColor')
        for channel in ('Red', 'Green', 'Blue'):
            means = []
            for source in (raw, image):
                levels = nodes.new('CompositorNodeLevels')
                levels.inputs['Channel'].default_value = channel
                links.new(source, levels.inputs['Image'])
                means.append(levels.outputs['Mean'])
            ratio = nodes.new('ShaderNodeMath')
            ratio.operation = 'DIVIDE'                  # safe: 0 where the image mean is 0
            links.new(means[0], ratio.inputs[0])
            links.new(means[1], ratio.inputs[1])
            links.new(ratio.outputs[0], combine.inputs[channel])
        return self.vector_math('MULTIPLY', image, combine.outputs['Image'])

    def passes_output(self, sockets: dict) -> None:
        """Add the File Output node ``passes`` writing ``sockets`` as one EXR."""
        output = self.nodes.new('CompositorNodeOutputFile')
        output.name = 'passes'
        output.format.file_format = 'OPEN_EXR_MULTILAYER'
        output.format.color_depth = '16'
        output.save_as_render = False               # linear values, no view transform
        for item, socket in sockets.items():
            output.file_output_items.new('RGBA', item)
            self.links.new(socket, output.inputs[item])


def build_tree(guiding: str):
    """Return the compositor node group (made once per guiding) that denoises A split.

    ``guiding`` (a key of presets.DENOISE_GUIDING) selects the surface part's guides.
    Its File Output node (named ``passes``) writes the passes EXR.
    """
    import bpy
    name = f'{_TREE}_{guiding}'
    tree = bpy.data.node_groups.get(name)
    if tree is not None:
        return tree
    tree = bpy.data.node_groups.new(name, 'CompositorNodeTree')
    tree.interface.new_socket('Image', in_out='OUTPUT', socket_type='NodeSocketColor')
    t = _Tree(tree, guiding)
    layer = t.layer
    volume = {raw: t.denoised(layer[raw], guides=False) for raw in DENOISED_PASSES}
    volume['Volume Indirect'] = t.mean_kept(volume['Volume Indirect'], layer['Volume Indirect'])
    surface = t.vector_math('SUBTRACT', layer['Image'],
                            t.vector_math('ADD', layer['Volume Direct'], layer['Volume Indirect']))
    combined = t.vector_math('ADD', t.denoised(surface, guides=True),
                             t.vector_math('ADD', *volume.values()))
    tree.links.new(combined, tree.nodes.new('NodeGroupOutput').inputs[0])
    t.passes_output({'Combined': combined, 'Noisy Image': layer['Image'],
                     **{raw: layer[raw] for raw in DENOISED_PASSES},
                     **{DENOISED_PASSES[raw]: socket for raw, socket in volume.items()}})
    return tree


@contextlib.contextmanager
def split_denoising(scene, guiding: str, passes_path: Path):
    """While rendering A: Cycles' denoiser off, the split-denoising compositor on.

    The composite (the render result) is the denoised A; the passes EXR is written
    to ``passes_path`` (which must end in ``.exr``). Raises RuntimeError if the
    compositor wrote no such file.
    """
    import bpy
    layer = bpy.context.view_layer
    if not layer.cycles.denoising_store_passes:
        raise RuntimeError('split denoising needs the denoising passes stored (set once, '
                           'see store_guides)')
    saved = (scene.cycles.use_denoising, scene.compositing_node_group,
             scene.render.use_compositing)
    try:
        scene.cycles.use_denoising = False
        tree = build_tree(guiding)
        output = tree.nodes['passes']
        output.directory = str(passes_path.parent)
        output.file_name = passes_path.name[:-len('.exr')]  # Blender adds the extension
        scene.compositing_node_group = tree
        scene.render.use_compositing = True
        yield
        if not passes_path.exists():
            raise RuntimeError(f'{passes_path}: the split-denoising compositor wrote no '
                               'passes file')
    finally:
        scene.cycles.use_denoising, scene.compositing_node_group, \
            scene.render.use_compositing = saved


def store_guides(view_layer) -> None:
    """Store Cycles' denoising passes (the guides) in every render of the job.

    Once, for the whole job: toggled on for each A render and off for the others,
    the second A render of a process was denoised with guides that differed from a
    fresh process's (measured: frame 2 of a two-frame job vs the same frame alone),
    i.e. the output depended on what the process had rendered before.
    """
    view_layer.cycles.denoising_store_passes = True

# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The procedural underwater world as numpy meshes (terrain, rocks, pipeline, layout).

Blender's Python imports this package (render/scene_builder.py), so it may import only
numpy, the standard library and ``uw_dataset.base``; test/test_world_imports.py runs it
where nothing else can be imported.
"""

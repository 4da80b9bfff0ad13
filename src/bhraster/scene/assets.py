"""Adapters: the geometry of bhraster.assets (PointSet, LineSet, TriMesh) as scene objects; the
paper's scenes are assembled from them in bhraster.scene.builtin.paper.

Conventions bridged: TriMesh UVs have v = 0 at the image's bottom row (OpenGL), Mesh UVs at the top
row; TriMesh.texture is a path (loaded here); PointSet.brightness multiplies the sprite colour.
"""

from __future__ import annotations

import numpy as np

from .objects import Lines, Material, Mesh, Points


def to_object(kind: str, geom, size_px: float = 2.0, width_px: float = 1.0):
    """One asset geometry as a scene object; kind: 'points', 'lines' or 'mesh'."""
    if kind == "points":
        return Points(geom.positions, temperature=geom.temperature, size_px=size_px,
                      brightness=geom.brightness)
    if kind == "lines":
        return Lines(geom.positions, geom.segments, temperature=geom.temperature, width_px=width_px)
    if kind == "mesh":
        texture = None
        if geom.texture is not None:
            from PIL import Image

            with Image.open(geom.texture) as im:
                texture = np.asarray(im.convert("RGB"))
        uvs = None
        if geom.uvs is not None:
            uvs = np.array(geom.uvs, dtype=float)
            uvs[:, 1] = 1.0 - uvs[:, 1]
        temps, colors = geom.temperature, geom.colors
        base_t = None if (texture is not None or colors is not None or temps is not None) else 6500.0
        material = Material(temperature=base_t, texture=texture, emissive=geom.emissive)
        # moving matter with a world line (the disc's Rotation): the renderers take its velocity from it
        return Mesh(geom.positions, geom.indices, material, normals=geom.normals, uvs=uvs, temperatures=temps,
                    colors=colors, velocities=None if geom.flow is not None else geom.velocity_static,
                    motion=geom.flow)
    raise ValueError(f"unknown asset kind {kind!r}")

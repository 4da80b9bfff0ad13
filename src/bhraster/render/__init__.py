"""GPU renderer: projection -> adaptive subdivision -> raster, one wgpu device per process.

    from bhraster.render import Renderer
    image = Renderer(flat=False).render(scene, camera)     # (H, W, 3) float32, linear RGB

Modules follow the data through a frame: gpu (device), projection (project.wgsl), subdivision
(subdivide_*.wgsl), raster (mesh/lines/points/shadow.wgsl), renderer (the frame), bench (frame times).
"""

from .renderer import FrameStats, Renderer, encode_srgb, render_to_png, write_png

__all__ = ["Renderer", "FrameStats", "render_to_png", "write_png", "encode_srgb"]

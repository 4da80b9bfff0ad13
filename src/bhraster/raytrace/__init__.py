"""Ground truth: an independent CPU ray tracer of bhraster scenes, and image comparisons.

`raytrace(scene, camera)` traces, for every pixel centre, the exact light ray back from the viewer
(static, or moving: the pixel's direction is turned into the static frame by the inverse aberration and
its light gets the viewer's Doppler factor; objects on world lines other than stationary flows such as
the disc's are refused with InputError) (the orbit equation u'' = −u + (3/2)u² integrated with RK4 in the azimuth, not the renderer's
tables), intersects the straight chords between orbit points with the scene (triangles through a small
numba BVH, lines and point sprites by their exact on-screen images, below) and shades the first hit
with the rasterizer's material and colour model (kernel.py, tracer.py). `raytrace(..., coverage=True)`
adds each boundary pixel's coverage by 4 × 4 stratified exact rays, the reference of `compare(scene,
camera)`, which renders both and measures how far apart they are (compare.py, docs/ground-truth.md;
traces kept on disk by cache.py; CLI: `bhraster raytrace`, `bhraster compare`, `bhraster bench
compare`, bench.py).

Lines and point sprites have screen sizes (width_px, size_px): the chord's local ray-bundle map (Jacobi
field + camera Jacobian) only selects candidates near the chord; whether a pixel is covered is decided
on the exact image of the primitive (physics.solver.solve_one, order of the chord): a pixel centre is a
line pixel when it lies within width/2 (+0.01, the rasterizer's hw) of the exact image curve of a
segment, with square ends extended by hw like lines.wgsl; a sprite is the rasterizer's disc around the
exact image of its point, with the exact magnification. Primitives are clipped to the valid radii
1.01 <= r <= 500 where they cross them (the rasterizer subdivides towards the boundary).

Limitations:
- The depth of a line hit (against triangles) is the chord nearest to the segment in world space.
- Point sprites with magnification on, next to an Einstein ring: the rasterizer's disc of clamped
  radius around one image point is what both draw, not the physical ring.
- Single-sided materials are culled with the chord direction (not the exact local view vector).
- Up to 8 sprites are accumulated per pixel.
"""

from .tracer import TraceResult, raytrace, trace_directions

__all__ = ["raytrace", "trace_directions", "TraceResult"]

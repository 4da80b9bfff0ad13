"""Ground truth: an independent CPU ray tracer of bhraster scenes, and image comparisons.

`raytrace(scene, camera)` traces, for every pixel centre, the exact light ray back from the static
viewer (the orbit equation u'' = −u + (3/2)u² integrated with RK4 in the azimuth, not the renderer's
tables), intersects the straight chords between orbit points with the scene (triangles through a small
numba BVH, lines as tubes and point sprites as discs of their on-screen size) and shades the first hit
with the rasterizer's material and colour model (kernel.py, tracer.py). `compare(scene, camera)`
renders both and measures how far apart they are (compare.py; CLI: `bhraster raytrace`, `bhraster
compare`).

Limitations:
- Line widths and sprite sizes are in screen pixels; the tracer converts a world offset across the ray
  to pixels with the exact first-order map of the ray bundle (Jacobi field + camera Jacobian), at the
  pixel's own ray. Where an image is strongly demagnified (secondary images: one pixel spans several
  world units) that linearisation is only approximate (sprites come out up to ~30 % narrower
  radially); lines are tubes around the segments, their ends round caps (the rasterizer: square ends
  extended by half the width).
- Point sprites with magnification on: the disc radius and gain follow the rasterizer's clamp rules
  with the magnification of the local ray bundle, but near Einstein rings (where the linearisation
  fails) the image is not the rasterizer's round disc. Compare with `magnification = false`, or meshes
  and lines only.
- Single-sided materials are culled with the chord direction (not the exact local view vector).
- Up to 8 sprites are accumulated per pixel.
"""

from .tracer import TraceResult, raytrace, trace_directions

__all__ = ["raytrace", "trace_directions", "TraceResult"]

"""What the ray tracer and the comparison with the rasterizer share: the geometry frame's thresholds
and the moving viewer's directions in the static frame.

The geometry frame (compare.py) draws every object white: meshes emissive, lines and sprites as black
bodies at T_MASK without Doppler velocities; a pixel is object where its light exceeds TOL.
"""

from __future__ import annotations

import numpy as np

from ..colour import LUT_T_MAX

#: light (linear, white objects) above which a pixel of the geometry frame is object
TOL = 1e-3
#: rest temperature (K) of lines and sprites in the geometry frame: visible down to f = LUT_T_MIN/T_MASK
T_MASK = LUT_T_MAX


def static_directions(camera, d) -> np.ndarray:
    """Unit directions d (..., 3) in the moving viewer's frame -> the static frame at V (the inverse
    boost by the viewer's velocity β, units of c; identity for a static viewer): aberration."""
    if not camera.moving:
        return d
    beta, g = camera.velocity, camera.gamma
    bd = -(d @ beta)[..., None]
    return (d - (g * g / (g + 1.0) * bd + g) * beta) / (g * (1.0 + bd))

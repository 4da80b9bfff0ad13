"""What the ray tracer and the comparison with the rasterizer share: the geometry frame's thresholds.

The geometry frame (compare.py) draws every object white: meshes emissive, lines and sprites as black
bodies at T_MASK without Doppler velocities; a pixel is object where its light exceeds TOL.
"""

from __future__ import annotations

from ..colour import LUT_T_MAX

#: light (linear, white objects) above which a pixel of the geometry frame is object
TOL = 1e-3
#: rest temperature (K) of lines and sprites in the geometry frame: visible down to f = LUT_T_MIN/T_MASK
T_MASK = LUT_T_MAX


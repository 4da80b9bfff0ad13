"""bhraster: rasterize ordinary 3D scenes as seen near a Schwarzschild black hole.

Units: lengths in Schwarzschild radii (a = 2GM/c^2 = 1); the horizon is r = 1.
World frame: Cartesian, right-handed, black hole at the origin, z up.
"""

__version__ = "0.1.0"

#: Valid radii for the viewer and every vertex (the paper's a + epsilon and R_max).
R_MIN = 1.01
R_MAX = 500.0

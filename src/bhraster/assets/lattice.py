"""x-y equatorial lattice lines (the paper's Fig. 12; Table 3 scene 3, 1,300 lines).

Fig. 12 camera: horizontal field of view 60 deg, viewer at ``v = 30``. The caption gives no
elevation; a viewer slightly above the plane shows the lensed far side of the lattice, e.g.
``position = (30 cos 20deg, 0, 30 sin 20deg) = (28.19, 0, 10.26)``, ``look_at = (0, 0, 0)``,
``up = (0, 0, 1)``. (Fig. 13 is the same lattice with the viewer almost in the plane.)

Construction: an ``n x n`` grid of vertices at ``-half_extent .. +half_extent`` in x and y (z = 0);
every grid edge is one segment: ``2 n (n - 1)`` segments; ``n = 26`` gives exactly 1,300 (26 lines
along x and 26 along y, each split at its 25 crossings into 25 segments). With the default
``half_extent = 25`` the spacing is 2 and the lines lie on the odd integers x, y = -25, -23, ..., 25,
so no vertex is within r = sqrt(2) of the hole and none is below the valid radius 1.01 (vertices
with r < ``r_min`` would be dropped together with their segments; with these defaults none is).
"""

from __future__ import annotations

import numpy as np

from ..scene.geometry import Geometry
from ..scene.objects import LineMaterial, Lines

FIG12_VIEWER = (28.190778623577252, 0.0, 10.260604299770062)  # v = 30, 20 deg above the plane


def xy_lattice(n_lines: int = 26, half_extent: float = 25.0, z: float = 0.0,
               temperature: float = 6500.0, r_min: float = 1.01) -> Lines:
    """Square lattice in the plane ``z`` (default the equator): ``2 n (n-1)`` segments (1,300)."""
    n = int(n_lines)
    c = np.linspace(-half_extent, half_extent, n)
    x, y = np.meshgrid(c, c, indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.full(n * n, float(z))], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    seg_x = np.stack([idx[:-1, :].ravel(), idx[1:, :].ravel()], axis=1)  # along x
    seg_y = np.stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()], axis=1)  # along y
    seg = np.concatenate([seg_x, seg_y])
    r = np.linalg.norm(pos, axis=1)
    ok = r >= r_min
    seg = seg[ok[seg].all(axis=1)]
    return Lines(Geometry(pos, seg), LineMaterial(temperature=temperature))

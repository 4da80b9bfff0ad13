"""Spiral galaxy billboard (part of the paper's Fig. 17; Table 3 scene 6, 20,000 triangles).

Fig. 17 camera: horizontal field of view 60 deg, viewer at ``v = 10`` (default
``FIG17_VIEWER = (9.85, 0, 1.74)``, 10 deg above the disc plane, looking at the hole). The galaxy is a background image "mapped onto polygons": here a flat square
of side ``size`` (default 240) made of a ``n x n`` grid of cells, two triangles each (default
100 x 100 -> 20,000 triangles), carrying the image of M83 (``data/m83.jpg``, 512 x 512,
credit "ESO/TRAPPIST/E. Jehin", CC BY 4.0; the paper used an illustration by S. Numazawa).

Default placement: centre ``(-390, -120, -30)`` (|centre| = 409, far behind the hole and outside the
star sphere of radius 200; seen from the Fig. 17 viewer ``(9.85, 0, 1.74)`` - v = 10, 10 deg above
the plane, looking at the hole - it is 17 deg left of and 6 deg above the image centre), facing
``face_towards`` (default the Fig. 17 viewer), its image "up" along +z as far as possible, turned by ``roll_deg`` and tilted by
``tilt_deg`` about its horizontal axis. All vertices must stay within the valid radius 500.
The subdivision into many triangles is what the paper's renderer needs (each triangle is then
tessellated further near the hole); the image is emissive (self-luminous).
"""

from __future__ import annotations

import numpy as np

from ..scene.geometry import Geometry, normalize
from ..scene.objects import Material, Mesh
from . import DATA_DIR, load_texture

GALAXY_TEXTURE = DATA_DIR / "m83.jpg"
FIG17_GALAXY_CENTER = (-390.0, -120.0, -30.0)
#: Fig. 17 viewer: v = 10, 10 deg above the equatorial plane.
FIG17_VIEWER = (10.0 * np.cos(np.radians(10.0)), 0.0, 10.0 * np.sin(np.radians(10.0)))


def galaxy_billboard(center=FIG17_GALAXY_CENTER, size: float = 240.0, n: int = 100,
                     face_towards=FIG17_VIEWER, tilt_deg: float = 0.0, roll_deg: float = 0.0,
                     texture=GALAXY_TEXTURE, r_max: float = 500.0) -> Mesh:
    """Emissive textured square: ``2 n^2`` triangles (default 20,000), ``(n+1)^2`` vertices, UVs in
    [0, 1] (v = 0 at the top of the image), normals towards ``face_towards``, CCW seen from there."""
    c = np.asarray(center, dtype=np.float64)
    nrm = normalize(np.asarray(face_towards, dtype=np.float64) - c)
    up0 = np.array([0.0, 0.0, 1.0]) if abs(nrm[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    right = normalize(np.cross(up0, nrm))  # image right as seen from the front
    up = np.cross(nrm, right)
    rr = np.radians(roll_deg)
    right, up = np.cos(rr) * right + np.sin(rr) * up, -np.sin(rr) * right + np.cos(rr) * up
    tt = np.radians(tilt_deg)
    up, nrm = np.cos(tt) * up + np.sin(tt) * nrm, -np.sin(tt) * up + np.cos(tt) * nrm
    s = np.linspace(0.0, 1.0, n + 1)
    U, V = np.meshgrid(s, s, indexing="ij")
    pos = c + size * ((U - 0.5)[..., None] * right + (V - 0.5)[..., None] * up)
    pos = pos.reshape(-1, 3)
    rmax = np.linalg.norm(pos, axis=1).max()
    if rmax > r_max:
        raise ValueError(f"galaxy vertices reach r = {rmax:.1f} > {r_max}")
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).ravel()
    b = ((i + 1) * (n + 1) + j).ravel()
    cc = ((i + 1) * (n + 1) + j + 1).ravel()
    d = (i * (n + 1) + j + 1).ravel()
    idx = np.concatenate([np.stack([a, b, cc], 1), np.stack([a, cc, d], 1)])
    uv = np.stack([U.ravel(), 1.0 - V.ravel()], 1)
    return Mesh(Geometry(pos, idx, normals=np.tile(nrm, (len(pos), 1)), uvs=uv),
                Material(temperature=None, texture=load_texture(texture), emissive=True))

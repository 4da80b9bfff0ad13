"""Simple shapes: the textured Earth sphere (Fig. 15) and the single large triangle (Fig. 14).

Fig. 15 (Table 3 scene 5, 9,800 triangles): horizontal field of view 17 deg, viewer at ``v = 30``,
Earth centre at ``p_o = 20``, radius ``s_o = 5``. Default placement: viewer ``(30, 0, 0)`` looking at
the hole, Earth centre ``(-20, 0, 0)`` (behind the hole on the line of sight, so that its image is an
Einstein ring around the hole's shadow; use ``center`` for an off-axis "orbiting" position, any point
with ``|center| = 20``). The Earth's axis is +z, the prime meridian (texture u = 0.5) faces
``prime_meridian`` (default +x, i.e. towards the viewer).

Fig. 14 (one triangle): horizontal field of view 30 deg, viewer at ``v = 50``, triangle centre at
``p_o = 200``, size ``s_o = 200``. The caption shows the primary image on the right and the smaller
secondary image on the left of the hole, so the triangle lies behind the hole and to the right of
the line of sight. Default placement: viewer ``(50, 0, 0)``, ``look_at = (0, 0, 0)``, ``up = +z``
(the image's right is then +y); the triangle is equilateral with side ``size = 200``, in the plane
facing +x, centroid ``(-160, 120, 0)`` (``|centroid| = 200``) with one vertex pointing towards the
line of sight (at y = 120 - 115.5 = 4.5).
"""

from __future__ import annotations

import numpy as np

from ..scene.geometry import Geometry, normalize
from ..scene.objects import Material, Mesh
from . import DATA_DIR, load_texture

EARTH_TEXTURE = DATA_DIR / "earth_1024x512.jpg"

FIG15_CENTER = (-20.0, 0.0, 0.0)
FIG15_RADIUS = 5.0
FIG14_CENTER = (-160.0, 120.0, 0.0)
FIG14_SIZE = 200.0


def earth(center=FIG15_CENTER, radius: float = FIG15_RADIUS, n_lon: int = 70, n_lat: int = 71,
          prime_meridian=(1.0, 0.0, 0.0), texture=EARTH_TEXTURE) -> Mesh:
    """The textured Earth: Geometry.sphere with ``2 n_lon (n_lat - 1)`` triangles (default 70 x 71 ->
    9,800), its prime meridian (texture u = 0.5) facing ``prime_meridian``, the equirectangular map
    ``texture`` (an image file) as its colour."""
    return Mesh(Geometry.sphere(center, radius, n_lat=n_lat, n_lon=n_lon, prime_meridian=prime_meridian),
                Material(temperature=None, texture=load_texture(texture)))


def big_triangle(center=FIG14_CENTER, size: float = FIG14_SIZE, normal=(1.0, 0.0, 0.0),
                 point_to=(0.0, 0.0, 0.0), temperature: float = 6500.0) -> Mesh:
    """One equilateral triangle (Fig. 14) of side ``size`` with centroid ``center`` in the plane
    through ``center`` perpendicular to ``normal``; one vertex points from the centroid towards the
    projection of ``point_to`` onto that plane (default: towards the hole / line of sight).
    UVs are barycentric corners (0,0), (1,0), (0,1); the material an emissive black body at
    ``temperature``. Winding is CCW seen from the side ``normal``
    points to."""
    c = np.asarray(center, dtype=np.float64)
    n = normalize(np.asarray(normal, dtype=np.float64))
    d = np.asarray(point_to, dtype=np.float64) - c
    d = d - np.dot(d, n) * n
    if np.linalg.norm(d) < 1e-9:
        d = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [1.0, 0.0, 0.0])
    e1 = normalize(d)
    e2 = np.cross(n, e1)
    rc = size / np.sqrt(3.0)  # circumradius
    ang = np.radians([0.0, 120.0, 240.0])
    pos = c + rc * (np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2)
    idx = np.array([[0, 1, 2]])
    if np.dot(np.cross(pos[1] - pos[0], pos[2] - pos[0]), n) < 0:
        idx = idx[:, ::-1]
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    return Mesh(Geometry(pos, idx, normals=np.tile(n, (3, 1)), uvs=uv),
                Material(temperature=temperature, emissive=True))

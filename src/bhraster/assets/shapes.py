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

from pathlib import Path

import numpy as np

from ._types import TriMesh, normalize

DATA_DIR = Path(__file__).resolve().parent / "data"
EARTH_TEXTURE = DATA_DIR / "earth_1024x512.jpg"

FIG15_CENTER = (-20.0, 0.0, 0.0)
FIG15_RADIUS = 5.0
FIG14_CENTER = (-160.0, 120.0, 0.0)
FIG14_SIZE = 200.0


def uv_sphere(center=FIG15_CENTER, radius: float = FIG15_RADIUS, n_lon: int = 70, n_lat: int = 71,
              prime_meridian=(1.0, 0.0, 0.0), texture=EARTH_TEXTURE,
              temperature: float | None = None) -> TriMesh:
    """Latitude-longitude sphere with equirectangular UVs: ``2 n_lon (n_lat - 1)`` triangles
    (default 70 x 71 -> 9,800): one triangle per longitude step in each polar cap and two in each of
    the ``n_lat - 2`` inner bands.

    ``uvs``: u = (longitude + 180 deg) / 360 deg (longitude measured east from ``prime_meridian``),
    v = (latitude + 90 deg) / 180 deg (v = 1 at the north pole, OpenGL convention: image row 0 is
    v = 1). The seam (u = 0 / 1) has duplicated vertices, and each cap triangle has its own pole
    vertex at the centre of its u interval, so the mesh is watertight once vertices are merged by
    position. Winding is counter-clockwise seen from outside; normals are radial."""
    n_lon, n_lat = int(n_lon), int(n_lat)
    pm = normalize(np.asarray(prime_meridian, dtype=np.float64))
    pm = normalize(pm - pm[2] * np.array([0.0, 0.0, 1.0]))  # keep it equatorial
    east = np.cross([0.0, 0.0, 1.0], pm)
    lat = np.linspace(-np.pi / 2, np.pi / 2, n_lat + 1)  # ring latitudes incl. poles
    lon = np.linspace(-np.pi, np.pi, n_lon + 1)  # incl. seam duplicate
    # inner rings: 1 .. n_lat - 1
    la, lo = np.meshgrid(lat[1:-1], lon, indexing="ij")  # (n_lat-1, n_lon+1)
    dirs = (np.cos(la)[..., None] * (np.cos(lo)[..., None] * pm + np.sin(lo)[..., None] * east)
            + np.sin(la)[..., None] * np.array([0.0, 0.0, 1.0]))
    ring_dirs = dirs.reshape(-1, 3)
    ring_uv = np.stack([(lo.ravel() + np.pi) / (2 * np.pi), (la.ravel() + np.pi / 2) / np.pi], 1)
    nr = n_lat - 1  # number of inner rings
    w = n_lon + 1
    ring_id = lambda i, j: i * w + j  # noqa: E731
    # pole vertices: one per longitude step
    umid = (np.arange(n_lon) + 0.5) / n_lon
    south = np.tile([0.0, 0.0, -1.0], (n_lon, 1))
    north = np.tile([0.0, 0.0, 1.0], (n_lon, 1))
    s0 = len(ring_dirs)
    n0 = s0 + n_lon
    dirs_all = np.concatenate([ring_dirs, south, north])
    uv_all = np.concatenate([ring_uv, np.stack([umid, np.zeros(n_lon)], 1),
                             np.stack([umid, np.ones(n_lon)], 1)])
    j = np.arange(n_lon)
    tris = []
    # south cap: pole, ring0[j+1], ring0[j]  (CCW seen from outside = from below)
    tris.append(np.stack([s0 + j, ring_id(0, j + 1), ring_id(0, j)], 1))
    for i in range(nr - 1):
        a = ring_id(i, j)
        b = ring_id(i, j + 1)
        c = ring_id(i + 1, j + 1)
        d = ring_id(i + 1, j)
        tris.append(np.stack([a, b, c], 1))
        tris.append(np.stack([a, c, d], 1))
    tris.append(np.stack([n0 + j, ring_id(nr - 1, j), ring_id(nr - 1, j + 1)], 1))
    idx = np.concatenate(tris)
    pos = np.asarray(center, dtype=np.float64) + radius * dirs_all
    temp = None if temperature is None else np.full(len(pos), temperature)
    return TriMesh(pos, idx, dirs_all, uvs=uv_all, temperature=temp,
                   texture=texture if texture is not None else None)


def big_triangle(center=FIG14_CENTER, size: float = FIG14_SIZE, normal=(1.0, 0.0, 0.0),
                 point_to=(0.0, 0.0, 0.0), temperature: float = 6500.0) -> TriMesh:
    """One equilateral triangle (Fig. 14) of side ``size`` with centroid ``center`` in the plane
    through ``center`` perpendicular to ``normal``; one vertex points from the centroid towards the
    projection of ``point_to`` onto that plane (default: towards the hole / line of sight).
    UVs are barycentric corners (0,0), (1,0), (0,1). Winding is CCW seen from the side ``normal``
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
    return TriMesh(pos, idx, np.tile(n, (3, 1)), uvs=uv, temperature=np.full(3, temperature))

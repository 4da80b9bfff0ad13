"""A checkered celestial sphere: the classic backdrop that shows how a hole bends the sky.

``checker_sky()`` is an emissive latitude–longitude sphere (bhraster.scene.geometry.Geometry.sphere),
axis +z, radius 150 around the hole, textured with ``n_lon × n_lat`` squares in two colours and thin
meridian and parallel lines between them, seen from inside (double-sided, no black body: the colours
are not shifted). Lensing draws each square and line where the light from it reaches the viewer, so
the picture shows the Einstein ring, the displaced and dragged images around a spinning hole and the
shadow against the sky.
"""

from __future__ import annotations

import numpy as np

from ..scene.geometry import Geometry
from ..scene.objects import Material, Mesh

#: Texture pixels per checker square (the texture is n_lon·SQUARE_PX × n_lat·SQUARE_PX).
SQUARE_PX = 16


def checker_texture(n_lon: int = 24, n_lat: int = 12, colors=((235, 170, 60), (40, 70, 150)),
                    line=(250, 250, 250)) -> np.ndarray:
    """(n_lat·16, n_lon·16, 3) uint8 sRGB: n_lon × n_lat squares alternating between the two colours,
    with one-pixel lines of colour `line` along their edges."""
    h, w = n_lat * SQUARE_PX, n_lon * SQUARE_PX
    i, j = np.mgrid[0:h, 0:w]
    odd = ((i // SQUARE_PX) + (j // SQUARE_PX)) % 2 == 1
    tex = np.where(odd[..., None], np.array(colors[1], np.uint8), np.array(colors[0], np.uint8))
    edge = (i % SQUARE_PX == 0) | (j % SQUARE_PX == 0)
    tex[edge] = line
    return tex.astype(np.uint8)


def checker_sky(radius: float = 150.0, n_lon: int = 24, n_lat: int = 12) -> Mesh:
    """The checkered celestial sphere (module docstring): 2 · 96 · 47 = 9,024 triangles."""
    g = Geometry.sphere(radius=radius, n_lat=48, n_lon=96)
    return Mesh(g, Material(temperature=None, texture=checker_texture(n_lon, n_lat), emissive=True))

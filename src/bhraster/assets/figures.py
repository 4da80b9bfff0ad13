"""The paper's figure scenes as data: a camera (the TOML ``[camera]`` keys of docs/conventions.md) and the
geometry of each object, built lazily from the generators of this package.

Only the captions are given in the paper (horizontal field of view, viewer radius v, object
centre p_o and size s_o); directions are this package's choice, stated in each generator's
docstring: the viewer sits on the +x axis (raised above the equatorial plane where the scene has
planar content) and looks at the hole, with +z up, so the image's right is +y.

>>> fig = FIGURES["fig11"]
>>> fig.camera["fov_deg"], [kind for kind, _ in fig.objects()]
(50.0, ['lines'])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


def _cam(position, fov_deg, look_at=(0.0, 0.0, 0.0), width=1280, height=720):
    return {"position": [float(x) for x in position], "look_at": [float(x) for x in look_at],
            "up": [0.0, 0.0, 1.0], "fov_deg": float(fov_deg), "width": width, "height": height}


def _elevated(v, deg):
    a = np.radians(deg)
    return (v * np.cos(a), 0.0, v * np.sin(a))


@dataclass(frozen=True)
class Figure:
    name: str
    caption: str
    camera: dict
    build: Callable[[], list]  # -> [(kind, geometry)], kind in {"points", "lines", "mesh"}
    orders: tuple = (0, 1)

    def objects(self) -> list:
        return self.build()


def _fig8():
    from .stars import star_field
    return [("points", star_field())]


def _fig11():
    from .teapot import teapot_wireframe
    return [("lines", teapot_wireframe())]


def _teapot_polys():
    from .teapot import teapot_mesh
    return [("mesh", teapot_mesh())]


def _fig12():
    from .lattice import xy_lattice
    return [("lines", xy_lattice())]


def _fig14():
    from .shapes import big_triangle
    return [("mesh", big_triangle())]


def _fig15():
    from .shapes import uv_sphere
    return [("mesh", uv_sphere())]


def _fig16():
    from .shuttle import space_shuttle
    return [("mesh", space_shuttle())]


from .galaxy import FIG17_VIEWER  # noqa: E402  (v = 10, 10 deg above the plane)
#: Fig. 17 train centre: |c| = 5, lifted 0.5 above the disc plane so the two do not intersect.
FIG17_TRAIN_CENTER = (-float(np.sqrt(25.0 - 0.25)), 0.0, 0.5)


def _fig17():
    from .disc import accretion_disc
    from .galaxy import galaxy_billboard
    from .stars import star_field
    from .train import space_train
    return [("points", star_field()),
            ("mesh", galaxy_billboard()),
            ("mesh", accretion_disc(r_out=8.0)),
            ("mesh", space_train(center=FIG17_TRAIN_CENTER))]


FIGURES: dict[str, Figure] = {
    "fig8": Figure("fig8", "star field, v = 30, fov 60, celestial sphere 200", _cam((30, 0, 0), 60),
                   _fig8),
    "fig11": Figure("fig11", "teapot wireframe, v = 10, fov 50, p_o = 5, s_o = 2",
                    _cam((10, 0, 0), 50), _fig11),
    "teapot": Figure("teapot", "teapot polygons (Table 3 #4), as Fig. 11",
                     _cam((10, 0, 0), 50), _teapot_polys),
    "fig12": Figure("fig12", "x-y lattice, v = 30, fov 60", _cam(_elevated(30.0, 20.0), 60),
                    _fig12),
    "fig14": Figure("fig14", "one triangle, v = 50, fov 30, p_o = 200, s_o = 200",
                    _cam((50, 0, 0), 30), _fig14),
    "fig15": Figure("fig15", "Earth, v = 30, fov 17, p_o = 20, radius 5", _cam((30, 0, 0), 17),
                    _fig15),
    "fig16": Figure("fig16", "space shuttle, v = 10, fov 38, p_o = 5, s_o = 2",
                    _cam((10, 0, 0), 38), _fig16),
    "fig17": Figure("fig17", "stars, galaxy, accretion disc (r 3..8), train (p_o = 5, length 18, "
                    "width 0.2); v = 10, fov 60", _cam(FIG17_VIEWER, 60), _fig17),
}

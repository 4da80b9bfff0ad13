"""Built-in scenes around a spinning (Kerr) hole: `bhraster raytrace NAME`.

    kerr-disc    the accretion disc of a χ = 0.9 hole (r from its prograde ISCO, 1.16, to 15; Page–Thorne
                 flux of that spin for the accretion rate of disc-classic, whose disc peaks at 10,000 K:
                 22,300 K at its peak r = 1.72; prograde Keplerian gas) from the classic view
                 (r = 30, 80° from the spin axis): the shadow displaced towards the receding side and
                 flattened on the approaching one, the disc's inner edge much closer than at χ = 0
    kerr-teapot  a χ = 0.9 hole against a checkered celestial sphere (assets/sky.py), with the teapot of
                 Fig. 11 at r = 6 beside it, seen from r = 15 just above the equatorial plane: the shadow
                 flattened on the approaching side and pushed towards the receding one, the sky's rings
                 dragged round with the hole

Spin axis world +z, counter-clockwise seen from +z; the viewer is the ZAMO at its place (Scene.spin).
"""

from __future__ import annotations

import numpy as np

from ...assets.disc import F_MAX, accretion_disc, peak_flux
from ...assets.sky import checker_sky
from ...assets.teapot import teapot_mesh
from ..camera import Camera
from ..registry import builtin_scene
from .paper import CLASSIC_VIEW_INCLINATION_DEG, CLASSIC_VIEW_R, DISC_EXPOSURE, _scene, figure_camera, physical_disc

#: The spin of the built-in Kerr scenes (dimensionless J/M²).
KERR_SCENE_SPIN = 0.9
#: kerr-teapot: the teapot's centre (r = 6, 130° round from the viewer's side) and the viewer.
KERR_TEAPOT_CENTER = (6.0 * np.cos(np.radians(130.0)), 6.0 * np.sin(np.radians(130.0)), 0.0)
KERR_TEAPOT_VIEW = ((15.0, 0.0, 1.5), 60.0)


@builtin_scene("kerr-disc", family="kerr")
def kerr_disc(width=1280, height=720):
    """The accretion disc of a χ = 0.9 hole from the classic view (module docstring)."""
    i = np.radians(CLASSIC_VIEW_INCLINATION_DEG)
    cam = Camera((CLASSIC_VIEW_R * np.sin(i), 0.0, CLASSIC_VIEW_R * np.cos(i)), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0),
                 60.0, width, height)
    # the same accretion rate as disc-classic: T scales as the flux's fourth root
    t_peak = 10000.0 * (peak_flux(KERR_SCENE_SPIN)[1] / F_MAX) ** 0.25
    m = physical_disc(accretion_disc(r_out=15.0, spin=KERR_SCENE_SPIN, t_peak=t_peak))
    return _scene([m], lights=False, exposure=DISC_EXPOSURE, tonemap="aces", spin=KERR_SCENE_SPIN), cam


@builtin_scene("kerr-teapot", family="kerr")
def kerr_teapot(width=1280, height=720):
    """A χ = 0.9 hole against a checkered sky, the teapot beside it (module docstring)."""
    objs = [teapot_mesh(center=KERR_TEAPOT_CENTER), checker_sky()]
    return _scene(objs, spin=KERR_SCENE_SPIN), figure_camera(*KERR_TEAPOT_VIEW, width, height)

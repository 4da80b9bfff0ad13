"""Built-in scenes with relativistic motion: `bhraster render NAME`, `bhraster video NAME`.

    fall         the default scene seen by a viewer falling freely from rest at r = 30, seen at r = 5
                 (0.43 c); `bhraster video fall --path fall` plays the whole fall from 30 to 1.05
    orbit-ship   the space shuttle on the circular geodesic orbit at r = 3.5 (0.45 c, period 58 a/c),
                 nose forwards, seen from r = 20 with its light delay and Doppler colour (a 6500 K body)
    teapot-fast  a 12,000 K teapot crossing behind the hole at 0.87 c, heading to the viewer's side: its
                 Einstein arcs, light delay and Doppler shift
"""

from __future__ import annotations

import math

import numpy as np

from ...assets.shuttle import space_shuttle
from ...assets.teapot import teapot_mesh
from ..camera import Camera
from ..motion import Linear, Orbit
from ..objects import DirectionalLight, Material, Mesh, Scene
from ..registry import builtin_scene
from .default import default_scene, star_field

#: orbit-ship: orbit radius (units of a), between the photon sphere (1.5) and the ISCO (3).
SHIP_ORBIT_RADIUS = 3.5
#: teapot-fast: coordinate velocity (units of c, 0.87 c), heading towards the viewer's side, and where
#: the teapot is at t = 0 (behind the hole, r = 12).
TEAPOT_VELOCITY = (0.45, 0.75, 0.0)
TEAPOT_X = -12.0


@builtin_scene("fall", family="motion")
def fall_scene(width: int = 1280, height: int = 720) -> tuple[Scene, Camera]:
    scene, cam = default_scene(width, height)
    pos = 5.0 * np.asarray(cam.position) / np.linalg.norm(cam.position)
    return scene, Camera(pos, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 100.0, width, height, motion="fall",
                         fall_from=30.0)


@builtin_scene("orbit-ship", family="motion")
def orbit_ship(width: int = 1280, height: int = 720) -> tuple[Scene, Camera]:
    r = SHIP_ORBIT_RADIUS
    a = math.radians(-75.0)  # azimuth of the ship at t = 0: coming towards the viewer
    center = (r * math.cos(a), r * math.sin(a), 0.0)
    ahead = (-math.sin(a), math.cos(a), 0.0)  # prograde about +z
    ship = space_shuttle(center=center, size=1.2, direction=ahead, up=(0.0, 0.0, 1.0), detail=0.5)
    ship = Mesh(ship.geometry, ship.material, motion=Orbit())
    scene = Scene(orders=(0, 1), objects=[ship], lights=[DirectionalLight(direction=(-0.6, -0.3, -0.5))])
    scene.add(star_field(n=800))
    # t_obs: the light from the ship's t = 0 position reaches r = 20 about 21 units of time later
    cam = Camera((20.0, 0.0, 2.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 30.0, width, height, time=21.0)
    return scene, cam


@builtin_scene("teapot-fast", family="motion")
def teapot_fast(width: int = 1280, height: int = 720) -> tuple[Scene, Camera]:
    pot = teapot_mesh(center=(TEAPOT_X, 0.0, 0.0), size=2.5)
    pot = Mesh(pot.geometry, Material(temperature=6500.0, emissive=True),
               motion=Linear(velocity=TEAPOT_VELOCITY, t_start=-30.0, t_end=30.0))
    scene = Scene(orders=(0, 1), objects=[pot], exposure=0.6)
    # light from behind the hole reaches the viewer at r = 30 about 47 units of time after it left:
    # t_obs = 47 shows the teapot as it passes behind the hole (an Einstein ring)
    cam = Camera((30.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 60.0, width, height, time=47.0)
    return scene, cam

"""The built-in scene `default` and its pieces (small: a few thousand primitives, quick on lavapipe)."""

from __future__ import annotations

import numpy as np

from ..camera import Camera
from ..geometry import Geometry
from ..objects import DirectionalLight, LineMaterial, Lines, Material, Mesh, Points, PointsMaterial, Scene
from ..registry import builtin_scene


def lattice(half: float = 20.0, step: float = 2.0, pieces: int = 8, temperature: float = 6500.0,
            hole_radius: float = 2.0) -> Lines:
    """The paper's Fig. 12: x–y equatorial mesh lines (z = 0), each line a polyline of `pieces` segments;
    lines through the hole's neighbourhood stop short of r = hole_radius on both sides."""
    pos, seg = [], []
    ticks = np.arange(-half, half + 1e-9, step)
    def polyline(a, b):
        t = np.linspace(0.0, 1.0, pieces + 1)
        pts = a[None, :] + t[:, None] * (b - a)[None, :]
        start = len(pos)
        pos.extend(pts)
        seg.extend([start + i, start + i + 1] for i in range(pieces))
    for c in ticks:
        for axis in (0, 1):
            if abs(c) < hole_radius:
                e = np.sqrt(hole_radius ** 2 - c ** 2)
                runs = ((-half, -e), (e, half))
            else:
                runs = ((-half, half),)
            for lo, hi in runs:
                a = np.array([lo, c, 0.0]) if axis == 0 else np.array([c, lo, 0.0])
                b = np.array([hi, c, 0.0]) if axis == 0 else np.array([c, hi, 0.0])
                polyline(a, b)
    return Lines(Geometry(np.array(pos), np.array(seg)), LineMaterial(width_px=1.0, temperature=temperature))


def star_field(n: int = 1500, radius: float = 200.0, seed: int = 7) -> Points:
    """Stars on a celestial sphere of `radius` with temperatures 3000–20000 K (the paper's Fig. 8)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t = 3000.0 * (20000.0 / 3000.0) ** rng.random(n)
    return Points(Geometry(radius * d, temperatures=t), PointsMaterial(size_px=2.0))


@builtin_scene("default", family="default")
def default_scene(width: int = 1280, height: int = 720) -> tuple[Scene, Camera]:
    """A lattice around the hole, a black-body sphere behind it (Einstein-ring lensing), a hot sphere
    in front, a star field; viewer at r ≈ 30 slightly above the equator."""
    scene = Scene(orders=(0, 1), subdivision_px=1.0, background=(0.0, 0.0, 0.0))
    scene.add(lattice(),
              Mesh(Geometry.sphere(center=(-14.0, 1.5, 1.0), radius=2.5, n_lat=16, n_lon=32),
                   Material(temperature=5000.0)),
              Mesh(Geometry.sphere(center=(6.0, -8.0, 1.5), radius=1.5, n_lat=12, n_lon=24),
                   Material(temperature=12000.0)),
              star_field(),
              DirectionalLight(direction=(-0.6, -0.5, -0.6)))
    camera = Camera(position=(30.0, 0.0, 2.5), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=60.0,
                    width=width, height=height)
    return scene, camera


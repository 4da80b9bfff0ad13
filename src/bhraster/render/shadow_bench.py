"""`bhraster bench shadow`: the hole's shadow in a bright shell against theory.

Scene: a static viewer at r = 30 inside an emissive sphere of radius 400 (UV sphere, `subdivisions`
latitude rings and twice as many meridians) that fills every direction of every image order, so the
only dark region of the picture is the shadow (plus, with orders 0..n, the sliver inside order n's
ring that higher orders would fill: about +0.12 % of radius for n = 2, +0.005 % for n = 3).

Measurement: the picture is rendered `supersample` times larger in each direction and a sample counts
as dark when its luminance is below DARK_FRACTION of the brightest; the dark disc is the connected dark
region at the shadow's centre, its area in pixels = dark samples / supersample² (a pixel partly covered
counts by the dark fraction of its samples). Equivalent radius r_eq = sqrt(area / π). Gaps: dark samples
outside that region (hairlines between ring images), in pixels.

Theory (computed here, independently of the renderer): the static shadow is the cone of half-angle
psi_c about the hole, sin psi_c = (3√3/2)(1/v)sqrt(1 − 1/v). A moving viewer (velocity β in the static
frame) sees it aberrated, cos θ' = (cos θ + β)/(1 + β cos θ) for a direction at θ from β̂. The cone's
boundary is mapped through the camera's pinhole formula and its image's area taken as a polygon of
BOUNDARY_POINTS vertices (an ellipse off-axis, a circle on-axis: exact to ~1e-6). `sampled` counts the
sample centres whose directions lie inside the cone: the area that a perfect renderer would give on
this sample grid (free of the grid's ±√r counting noise).
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

VIEWER_R = 30.0
SHELL_R = 400.0
DARK_FRACTION = 1e-3
BOUNDARY_POINTS = 4096


def shadow_psi(v: float) -> float:
    """Static viewer at radius v (> 1.5): the shadow's angular radius psi_c (radians)."""
    return math.asin(1.5 * math.sqrt(3.0) / v * math.sqrt(1.0 - 1.0 / v))


def aberrate(d: np.ndarray, beta: np.ndarray, inverse: bool = False) -> np.ndarray:
    """Sky directions d (..., 3, unit; where an image is seen) of the static observer -> those of an
    observer moving at velocity beta (3, units of c): the angle θ from β̂ goes to θ' with
    cos θ' = (cos θ + β)/(1 + β cos θ), in the plane (β̂, d); inverse: the moving observer's -> static."""
    b = float(np.linalg.norm(beta))
    if b == 0.0:
        return d
    bh = beta / b
    if inverse:
        b = -b
    c = d @ bh
    perp = d - c[..., None] * bh
    n = np.linalg.norm(perp, axis=-1, keepdims=True)
    perp = np.where(n > 0, perp / np.where(n > 0, n, 1.0), 0.0)
    c2 = (c + b) / (1.0 + b * c)
    return c2[..., None] * bh + np.sqrt(np.clip(1.0 - c2 * c2, 0.0, None))[..., None] * perp


def _basis(camera):
    right, up, fwd = (np.asarray(a, float) for a in camera.basis)
    return right, up, fwd


def theory_area_px(camera, psi: float, beta: np.ndarray) -> float:
    """Area (pixels²) of the image on the pinhole plane of the static cone of half-angle psi about the
    hole, seen by a viewer moving at beta (0: static): polygon through BOUNDARY_POINTS boundary points."""
    V = np.asarray(camera.position, float)
    axis = -V / np.linalg.norm(V)
    a = np.cross(axis, [0.0, 0.0, 1.0])
    if np.linalg.norm(a) < 1e-6:
        a = np.cross(axis, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(axis, a)
    t = np.linspace(0.0, 2.0 * math.pi, BOUNDARY_POINTS, endpoint=False)
    d = math.cos(psi) * axis + math.sin(psi) * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)
    d = aberrate(d, beta)
    right, up, fwd = _basis(camera)
    x, y, z = d @ right, d @ up, d @ fwd
    if np.any(z <= 0):
        raise ValueError("the shadow's boundary leaves the camera's front half-space")
    f = camera.tan_half_fov
    px = (1.0 + x / (z * f)) * camera.width / 2.0
    py = (1.0 - y / (z * f) * camera.width / camera.height) * camera.height / 2.0
    return 0.5 * abs(np.dot(px, np.roll(py, -1)) - np.dot(py, np.roll(px, -1)))


def inside_cone(camera, psi: float, beta: np.ndarray, supersample: int) -> np.ndarray:
    """(H·s, W·s) bool: sample centres (s = supersample per pixel side) whose sky direction, brought to
    the static frame, lies within psi of the hole's direction."""
    s = supersample
    h, w = camera.height * s, camera.width * s
    yy, xx = np.mgrid[0:h, 0:w].astype(float) + 0.5
    f = camera.tan_half_fov
    x = (2.0 * xx / w - 1.0) * f
    y = (1.0 - 2.0 * yy / h) * f * camera.height / camera.width
    right, up, fwd = _basis(camera)
    d = x[..., None] * right + y[..., None] * up + fwd
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    d = aberrate(d, beta, inverse=True)
    V = np.asarray(camera.position, float)
    return d @ (-V / np.linalg.norm(V)) >= math.cos(psi)


def bright_shell(orders, subdivisions: int = 256, subdivision_px: float = 1.0):
    """The bright-shell scene: an emissive 6500 K sphere of radius SHELL_R about the hole."""
    from ..scene import Geometry, Material, Mesh, Scene

    shell = Mesh(Geometry.sphere(radius=SHELL_R, n_lat=subdivisions, n_lon=2 * subdivisions),
                 Material(temperature=6500.0, emissive=True))
    return Scene(orders=tuple(orders), subdivision_px=subdivision_px).add(shell)


def shell_camera(width: int, height: int, speed: float = 0.0, fov_deg: float = 60.0):
    """Viewer at (VIEWER_R, 0, 0); static, looking at the hole, or moving at `speed` (c) along +y,
    looking 8° beside the aberrated shadow's centre (so that its image is an off-axis ellipse)."""
    from ..scene import Camera

    V = np.array([VIEWER_R, 0.0, 0.0])
    if speed == 0.0:
        return Camera(position=V, look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=fov_deg,
                      width=width, height=height)
    beta = np.array([0.0, speed, 0.0])
    c = aberrate(-V / VIEWER_R, beta)
    a = math.radians(-8.0)
    rot = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
    return Camera(position=V, look_at=V + 10.0 * (rot @ c), up=(0.0, 0.0, 1.0), fov_deg=fov_deg,
                  width=width, height=height, velocity=tuple(beta))


def measure(renderer, orders, width: int, height: int, speed: float = 0.0, supersample: int = 2,
            subdivisions: int = 256, subdivision_px: float = 1.0) -> dict:
    """Render the bright shell (orders, viewer static or moving at `speed` along +y) and compare its dark
    disc with theory; returns the figures (radii in pixels of the width × height picture)."""
    from scipy import ndimage

    s = int(supersample)
    # Δ is in pixels of the final picture: s× finer in the supersampled render
    scene = bright_shell(orders, subdivisions, subdivision_px * s)
    cam = shell_camera(width * s, height * s, speed)
    t0 = time.perf_counter()
    img = renderer.render(scene, cam)
    seconds = time.perf_counter() - t0
    lum = img.sum(axis=2)
    dark = lum < DARK_FRACTION * max(float(lum.max()), 1e-30)
    psi = shadow_psi(VIEWER_R)
    beta = np.asarray(cam.beta, float)
    cone = inside_cone(cam, psi, beta, 1)
    labels, _ = ndimage.label(dark)
    ids = np.unique(labels[cone & dark])
    disc = np.isin(labels, ids[ids > 0]) if len(ids) else np.zeros_like(dark)
    area = disc.sum() / s**2
    gaps = (dark & ~disc).sum() / s**2
    area_theory = theory_area_px(cam, psi, beta) / s**2
    area_sampled = cone.sum() / s**2
    r_eq, r_th, r_sa = (math.sqrt(a / math.pi) for a in (area, area_theory, area_sampled))
    st = renderer.last_stats
    return {"orders": list(orders), "speed": speed, "width": width, "height": height, "supersample": s,
            "subdivision_px": subdivision_px, "r_eq_px": r_eq, "r_theory_px": r_th, "r_sampled_px": r_sa,
            "error_pct": 100.0 * (r_eq / r_th - 1.0), "error_vs_sampled_pct": 100.0 * (r_eq / r_sa - 1.0),
            "gap_px": gaps, "primitives_out": st.primitives_out, "levels": st.levels, "seconds": seconds}


def run_shadow_bench(args) -> int:
    """CLI entry (cli/bench.py): orders --orders (default 0,1,2 and 0,1,2,3), static and --velocity."""
    from ..errors import InputError
    from . import gpu
    from .renderer import Renderer

    try:
        if args.orders:
            order_sets = [tuple(int(k) for k in args.orders.split(","))]
        else:
            order_sets = [(0, 1, 2), (0, 1, 2, 3)]
    except ValueError:
        raise InputError(f"--orders must be comma-separated image orders, got {args.orders!r}") from None
    if any(not (0 <= k <= 3) for ks in order_sets for k in ks):
        raise InputError("--orders: image orders are 0..3")
    speed = float(args.velocity)
    if not (0.0 <= speed < 1.0):
        raise InputError(f"--velocity must be in [0, 1) (units of c), got {speed}")
    if args.supersample not in (1, 2, 3, 4):
        raise InputError(f"--supersample must be 1..4, got {args.supersample}")
    speeds = [0.0] + ([speed] if speed > 0.0 else [])
    r = Renderer()
    rows = [measure(r, ks, args.width, args.height, sp, args.supersample, args.subdivisions)
            for ks in order_sets for sp in speeds]
    res = {"device": gpu.adapter_description(),
           "viewer_r": VIEWER_R, "shell_r": SHELL_R, "subdivisions": args.subdivisions, "results": rows}
    if not args.json:
        print(f"shadow in a bright shell (r = {SHELL_R:g}, {args.subdivisions} rings), viewer at r = "
              f"{VIEWER_R:g}, {args.width}x{args.height}, 60°, supersampled {args.supersample}x")
        print(f"{'orders':>9} {'speed':>5} {'r_eq px':>9} {'theory':>9} {'err %':>8} {'sampled':>9} "
              f"{'err %':>8} {'gaps px':>8} {'prims':>9} {'s':>6}")
        for x in rows:
            print(f"{','.join(map(str, x['orders'])):>9} {x['speed']:5.2f} {x['r_eq_px']:9.3f} "
                  f"{x['r_theory_px']:9.3f} {x['error_pct']:8.3f} {x['r_sampled_px']:9.3f} "
                  f"{x['error_vs_sampled_pct']:8.3f} {x['gap_px']:8.2f} {x['primitives_out']:9d} "
                  f"{x['seconds']:6.1f}")
    print(json.dumps(res))
    return 0

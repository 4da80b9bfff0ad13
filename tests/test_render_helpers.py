"""Independent reference arithmetic for the render tests (written from docs/conventions.md, not from
the renderer), imported by the other test_render_* modules; its own test checks the camera formula."""

from __future__ import annotations

import math

import numpy as np


def camera_frame(position, look_at, up):
    """Camera components (docs/conventions.md): right, up, forward unit vectors (world)."""
    f = np.subtract(look_at, position).astype(float)
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    return r, u, f


def brief_pixel(direction, position, look_at, up, fov_deg, width, height):
    """docs/conventions.md: px = (1 + x/(z·tan(fov/2)))·W/2, py = (1 − y/(z·tan(fov/2))·W/H)·H/2."""
    r, u, f = camera_frame(position, look_at, up)
    d = np.asarray(direction, float)
    x, y, z = d @ r, d @ u, d @ f
    t = math.tan(math.radians(fov_deg) / 2)
    return np.stack([(1 + x / (z * t)) * width / 2, (1 - y / (z * t) * width / height) * height / 2], -1)


def sky_direction(P, V, psi, order):
    """Direction of the image of P on V's sky: in the plane O–V–P at angle psi from −V̂, on P's side of
    the line O–V for even order, the other side for odd order (docs/conventions.md)."""
    P, V = np.asarray(P, float), np.asarray(V, float)
    vh = V / np.linalg.norm(V)
    w = P - (P @ vh) * vh
    w /= np.linalg.norm(w)
    s = 1.0 if order % 2 == 0 else -1.0
    return math.cos(psi) * (-vh) + s * math.sin(psi) * w


def blobs(image, threshold=0.02):
    """Intensity-weighted centroids (pixel coordinates, pixel i centred at i + 0.5) of connected blobs."""
    from scipy import ndimage

    lum = image.sum(axis=2)
    lab, n = ndimage.label(lum > threshold)
    cents = ndimage.center_of_mass(lum, lab, range(1, n + 1))
    sizes = ndimage.sum(np.ones_like(lum), lab, range(1, n + 1))
    return [(c[1] + 0.5, c[0] + 0.5, s) for c, s in zip(cents, sizes)]


def test_brief_pixel_reference_itself():
    """The reference camera formula: forward lands at the image centre, right/up move right/up."""
    cam = dict(position=(30.0, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=90.0,
               width=200, height=100)
    assert np.allclose(brief_pixel([-1.0, 0.0, 0.0], **cam), [100.0, 50.0])
    # 45° to the right (+y seen from +x looking at the origin) = the right edge (tan 45° = 1)
    assert np.allclose(brief_pixel([-1.0, 1.0, 0.0], **cam), [200.0, 50.0])
    # up by the same angle moves up by width/2 pixels (square pixels)
    assert np.allclose(brief_pixel([-1.0, 0.0, 0.5], **cam), [100.0, 0.0])

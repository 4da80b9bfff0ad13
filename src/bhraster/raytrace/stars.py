"""Stars by flux in the reference renderer: the rasterizer's point-source model (points.wgsl) at the
exact images of the solver.

A `Points` object with `radiance = "blackbody"` is a set of point sources. Each star Q and each image
order k of the scene gives one image: its exact pixel position and magnification from the solver
(kernel._image_pixel, the viewer's aberration included), and the direction its light leaves Q
(kernel._image_view, for the Doppler factor of its velocity). The image sends the flux

    F = color × brightness × magnification × Y(g·T)/Y(T)   (linear image units × pixels, before exposure)

(the colour-only black body of tracer.blackbody carries Y(g·T)/Y(T) and the colour of g·T; the
magnification is clamped to [0, 1e4] as on the GPU, and is 1 when the scene turns it off), spread over
a pixel-integrated Gaussian of σ = max(PSF_SIGMA_PER_SIZE × size_px, 0.3) px: pixel (col, row), which
spans [col, col + 1] × [row, row + 1] in image pixel coordinates (docs/conventions.md), receives
(Φ((col + 1 − x)/σ) − Φ((col − x)/σ)) × (Φ((row + 1 − y)/σ) − Φ((row − y)/σ)) of it, within 4σ + 1 px
of the image as the rasterizer's quad. The weights sum to 1 (the star's pixel sum is F).

Occlusion: a pixel's share is dropped where that pixel's own ray meets a surface (triangle or line)
at a smaller swept azimuth than the star's image, i.e. in front of the star along the light's path
(the swept azimuth of the order-k image of a point at angle φ from the viewer's direction is kπ + φ for
even k and (k + 1)π − φ for odd k).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ndtr

from ..render.packing import DrawKind, object_kind
from . import kernel as K

#: Gaussian PSF σ of a star by flux per pixel of size_px (points.wgsl PSF_SIGMA_PER_SIZE), and its floor.
PSF_SIGMA_PER_SIZE = 0.25
PSF_SIGMA_MIN_PX = 0.3
#: The magnification's clamp (points.wgsl: infinite on an Einstein ring).
MAG_MAX = 1e4


@K._jit
def _star_images(P, orders, cam, params, magnify, out):
    """Exact images of the world points P (N, 3) for each image order in `orders`: out (N, len(orders),
    7) = (x, y, magnification, γ, ok, swept azimuth, 0) in image pixel coordinates; ok = 0 where the
    order has no image, lies on the axis or behind the camera."""
    sol = np.empty(6)
    V = cam[0:3]
    for i in range(P.shape[0]):
        q = P[i]
        cx = q[1] * V[2] - q[2] * V[1]
        cy = q[2] * V[0] - q[0] * V[2]
        cz = q[0] * V[1] - q[1] * V[0]
        phi = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), q[0] * V[0] + q[1] * V[1] + q[2] * V[2])
        for j in range(orders.shape[0]):
            k = orders[j]
            px, py, ok = K._image_pixel(q[0], q[1], q[2], k, cam, params, sol, magnify)
            out[i, j, 0] = px
            out[i, j, 1] = py
            out[i, j, 2] = sol[4] if magnify else 1.0
            out[i, j, 3] = sol[1]
            out[i, j, 4] = 1.0 if ok else 0.0
            out[i, j, 5] = k * math.pi + phi if k % 2 == 0 else (k + 1) * math.pi - phi


def flux_star_image(scene, camera, out_f, kind, dop, blackbody, shift, velocity) -> np.ndarray:
    """(H, W, 3) linear RGB (before exposure) of the scene's stars by flux (module docstring).

    out_f, kind: the kernel's per-pixel outputs
    (swept azimuth out_f[..., 8] and class of each pixel's surface hit, for occlusion); dop (H, W): the
    moving viewer's Doppler factor; blackbody(T, f), shift(p, v, vel, view), velocity(o, P, interp):
    the tracer's colour-only black body, frequency ratio and emitter velocity."""
    from .tracer import _cam_array, _valid

    H, W = kind.shape
    cam = _cam_array(camera)
    params = np.zeros(6)  # what _image_pixel reads: [3] width, [4] tan(fov/2), [5] height
    params[3], params[4], params[5] = camera.width, camera.tan_half_fov, camera.height
    img = np.zeros((H, W, 3))
    v = float(np.linalg.norm(camera.position))
    magnify = bool(scene.magnification)
    orders = np.array(sorted(scene.orders), np.int64)
    surface_swept = np.where((kind == K.TRIANGLE) | (kind == K.LINE), out_f[..., 8], np.inf)
    for o in scene.objects:
        if object_kind(o).draw is not DrawKind.POINT or o.material.radiance != "blackbody":
            continue
        idx = np.nonzero(_valid(o.geometry.positions))[0]
        if len(idx) == 0:
            continue
        P = np.ascontiguousarray(o.geometry.positions[idx], np.float64)
        res = np.zeros((len(idx), len(orders), 7))
        _star_images(P, orders, cam, params, magnify, res)
        sigma = max(PSF_SIGMA_PER_SIZE * o.material.size_px, PSF_SIGMA_MIN_PX)
        reach = int(math.ceil(4.0 * sigma + 1.0))
        for j, k in enumerate(orders):
            ok = res[:, j, 4] > 0.5
            x, y = res[ok, j, 0], res[ok, j, 1]
            on = (x > -reach) & (x < W + reach) & (y > -reach) & (y < H + reach)
            if not on.any():
                continue
            sel = idx[ok][on]
            x, y, gam, swept = x[on], y[on], res[ok, j, 3][on], res[ok, j, 5][on]
            mag = np.nan_to_num(res[ok, j, 2][on], nan=MAG_MAX)
            mag = np.clip(mag, 0.0, MAG_MAX)
            Q = o.geometry.positions[sel]
            view = np.empty((len(sel), 3))
            for n in range(len(sel)):
                K._image_view(Q[n, 0], Q[n, 1], Q[n, 2], int(k), cam, gam[n], view[n])
            vel = velocity(o, Q, lambda: o.geometry.velocities[sel])
            col = np.clip(np.floor(x).astype(np.int64), 0, W - 1)
            row = np.clip(np.floor(y).astype(np.int64), 0, H - 1)
            f = shift(np.linalg.norm(Q, axis=1), v, vel, view) * dop[row, col]
            flux = (np.asarray(o.material.color, float) * o.brightness[sel][:, None] * blackbody(o.temperatures[sel], f)
                    * mag[:, None])
            _splat(img, x, y, sigma, reach, flux, swept, surface_swept)
    return img


def _splat(img, x, y, sigma, reach, flux, swept, surface_swept) -> None:
    """Adds each star's flux (N, 3) at image pixel position (x, y) (N,) over the pixel-integrated Gaussian
    of σ px into img (H, W, 3), except in pixels whose surface hit lies at a smaller swept azimuth."""
    H, W = img.shape[:2]
    off = np.arange(-reach, reach + 1)
    cols = np.floor(x).astype(np.int64)[:, None] + off[None, :]  # (N, M)
    rows = np.floor(y).astype(np.int64)[:, None] + off[None, :]
    wx = ndtr((cols + 1 - x[:, None]) / sigma) - ndtr((cols - x[:, None]) / sigma)
    wy = ndtr((rows + 1 - y[:, None]) / sigma) - ndtr((rows - y[:, None]) / sigma)
    inx = (cols >= 0) & (cols < W)
    iny = (rows >= 0) & (rows < H)
    for n in range(len(x)):
        c, r = cols[n][inx[n]], rows[n][iny[n]]
        if len(c) == 0 or len(r) == 0:
            continue
        w = wy[n][iny[n]][:, None] * wx[n][inx[n]][None, :]
        w = w * (surface_swept[np.ix_(r, c)] > swept[n])
        img[np.ix_(r, c)] += w[..., None] * flux[n]

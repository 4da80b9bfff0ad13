"""The reference renderer around a spinning hole: every pixel's Kerr light ray traced back from a ZAMO
viewer (kerr_kernel.py), shaded like the Schwarzschild tracer (tracer._shade) with the ZAMO-to-ZAMO
frequency ratio at the hit in place of the static observers'.

What it draws: triangle meshes (textured, lit or emissive, black bodies, rotating flows such as the
accretion disc) and the shadow; the background where a ray escapes. Point sprites and lines (screen
sizes decided on the exact image of each point, which needs the two-point solver per primitive) and
objects moving on other world lines (tracer.check_static) are refused with a one-line InputError, as
is a camera on an orbit or a fall (Schwarzschild world lines). The viewer is the ZAMO at V, or moves at `camera.velocity`
relative to it (the Schwarzschild tracer's aberration and Doppler factor, with the ZAMO in place of
the static observer).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from .. import R_MAX, R_MIN
from ..errors import InputError
from ..render.packing import DrawKind, object_kind
from . import kerr_kernel as KK
from .kernel import TRIANGLE

#: outputs per ray of kerr_kernel.trace_ray
N_F, N_I = 10, 4
#: rays per kernel call (progress bar)
BLOCK = 16384


def check_kerr_scene(scene, camera) -> None:
    """InputError (one line) for what the Kerr ray tracer does not draw (module docstring)."""
    from ..scene.motion import Rotation

    for o in scene.objects:
        kind = object_kind(o).draw
        name = type(o).__name__.lower()
        if kind is not DrawKind.TRI:
            raise InputError(f"the ray tracer draws only triangle meshes around a spinning hole; this scene has "
                             f"{name} (spin {scene.spin}); remove them or set spin = 0")
        m = o.motion  # (other moving objects: tracer.check_static, through _Prepared)
        if isinstance(m, Rotation) and m.spin != scene.spin:
            raise InputError(f"a {name}'s rotating flow was built for spin {m.spin}, the scene's spin is "
                             f"{scene.spin}: build it with keplerian_flow(spin={scene.spin})")
    if camera.motion not in (None, "static"):
        raise InputError(f"camera motion {camera.motion!r} follows a Schwarzschild world line; around a "
                         f"spinning hole give the camera a velocity relative to its ZAMO instead")


class KerrTracer:
    """The scene's triangles flattened for kerr_kernel, and a function from viewer directions to hits."""

    def __init__(self, scene, camera, h: float):
        from .tracer import _Prepared, order_mask

        check_kerr_scene(scene, camera)
        self.prep = _Prepared(scene)
        self.chi = float(scene.spin)
        self.V = np.asarray(camera.position, np.float64)
        self.params = np.array([h, (max(scene.orders) + 1) * math.pi, self.prep.tri_rmax, R_MIN, R_MAX], np.float64)
        self.omask = order_mask(scene)
        self.camera = camera
        self.scene = scene

    def trace(self, dirs, progress: bool = False, desc: str = "raytrace") -> tuple[np.ndarray, np.ndarray]:
        """(out_f (N, 10), out_i (N, 4)) of kerr_kernel.trace_ray for ZAMO-frame world directions (N, 3)."""
        from tqdm import tqdm

        dirs = np.ascontiguousarray(dirs, np.float64).reshape(-1, 3)
        out_f = np.full((len(dirs), N_F), np.nan)
        out_i = np.zeros((len(dirs), N_I), np.int64)
        p = self.prep
        bar = tqdm(total=len(dirs), desc=desc, unit="ray", unit_scale=True, file=sys.stderr, disable=not progress,
                   leave=False)
        for i0 in range(0, len(dirs), BLOCK):
            i1 = min(len(dirs), i0 + BLOCK)
            KK.trace_dirs(self.chi, self.V, dirs[i0:i1], self.params, self.omask, p.tri_p, p.tri_n, p.tri_single,
                          p.tb, out_f[i0:i1], out_i[i0:i1])
            bar.update(i1 - i0)
        bar.close()
        return out_f, out_i

    def centres(self, progress: bool = False):
        """The TraceResult (tracer.TraceResult) of every pixel centre of the camera, shaded."""
        from .kernel import N_POINT_SLOTS
        from .tracer import _shade

        cam = self.camera
        W, H = cam.width, cam.height
        out_f, out_i = self.trace(cam.to_static(cam.pixel_directions().reshape(-1, 3)), progress)
        out_f = out_f.reshape(H, W, N_F)
        out_i = out_i.reshape(H, W, N_I)
        NP = N_POINT_SLOTS
        return _shade(self.scene, cam, self.prep, out_f[..., :9], out_i, -np.ones((H, W, NP), np.int64),
                      np.zeros((H, W, NP)), np.zeros((H, W, NP, 3)), fgrav=out_f[..., 9])

    def geometry(self, px, py) -> np.ndarray:
        """(N,) bool: an object covers the sky points at image pixel coordinates (px, py) (N,)."""
        from .tracer import viewer_directions

        dirs = self.camera.to_static(viewer_directions(self.camera, px, py))
        return self.trace(dirs)[1][:, 0] == TRIANGLE


def trace_directions_kerr(scene, camera, directions, h) -> dict:
    """tracer.trace_directions for scene.spin > 0 (its docstring)."""
    tr = KerrTracer(scene, camera, h)
    dirs = np.asarray(directions, np.float64).reshape(-1, 3)
    out_f, out_i = tr.trace(dirs / np.linalg.norm(dirs, axis=1, keepdims=True))
    kind = out_i[:, 0]
    hit = kind == TRIANGLE
    obj = np.full(len(kind), -1)
    obj[hit] = tr.prep.tri_obj[out_i[hit, 1]]
    return {"kind": kind, "position": np.where(hit[:, None], out_f[:, 2:5], np.nan), "view": out_f[:, 5:8],
            "order": np.where(hit, out_i[:, 2], -1), "object_id": obj, "phi": out_f[:, 8],
            "redshift": np.where(hit, out_f[:, 9], np.nan)}

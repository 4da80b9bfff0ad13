"""The BRIEF pinhole camera carried by a static viewer."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import R_MAX, R_MIN
from ..errors import InputError


def _vec3(value, name: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"camera {name} must be 3 numbers, got {value!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"camera {name} must be 3 finite numbers, got {value!r}")
    return a


@dataclass
class Camera:
    """Pinhole camera of a static viewer at `position` V (world, units of a), looking at `look_at`, with
    `up` and a horizontal field of view `fov_deg` across `width` × `height` pixels (BRIEF). Directions
    are taken in the viewer's static frame, identified with world directions at V.
    Raises InputError unless 1.01 <= |V| <= 500 and the frame is well defined."""

    position: tuple = (30.0, 0.0, 0.0)
    look_at: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 0.0, 1.0)
    fov_deg: float = 60.0
    width: int = 1280
    height: int = 720
    _basis: tuple = field(init=False, repr=False, default=None)

    def __post_init__(self):
        self.position = _vec3(self.position, "position")
        self.look_at = _vec3(self.look_at, "look_at")
        self.up = _vec3(self.up, "up")
        r = float(np.linalg.norm(self.position))
        if not (R_MIN <= r <= R_MAX):
            raise InputError(f"camera position has r = {r:.6g}, outside the valid range {R_MIN} <= r <= {R_MAX}")
        try:
            self.fov_deg = float(self.fov_deg)
            w, h = int(self.width), int(self.height)
        except (TypeError, ValueError):
            raise InputError("camera fov_deg, width and height must be numbers") from None
        if w != self.width or h != self.height:
            raise InputError(f"camera width and height must be integers, got {self.width!r} x {self.height!r}")
        self.width, self.height = w, h
        if not (0.0 < self.fov_deg < 180.0):
            raise InputError(f"camera fov_deg must be in (0, 180), got {self.fov_deg}")
        if not (1 <= w <= 16384 and 1 <= h <= 16384):
            raise InputError(f"image size {w}x{h} must be between 1 and 16384 pixels per side")
        self._basis = self._make_basis()

    def _make_basis(self):
        fwd = self.look_at - self.position
        n = np.linalg.norm(fwd)
        if n == 0.0:
            raise InputError("camera look_at must differ from position")
        fwd = fwd / n
        right = np.cross(fwd, self.up)
        n = np.linalg.norm(right)
        if n < 1e-9:
            raise InputError("camera up must not be parallel to the viewing direction")
        right /= n
        return right, np.cross(right, fwd), fwd

    @property
    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, up, forward): orthonormal world unit vectors, right-handed (right × up = −forward...
        i.e. camera components (x, y, z) = (right, up, forward) as in BRIEF)."""
        return self._basis

    @property
    def tan_half_fov(self) -> float:
        return math.tan(math.radians(self.fov_deg) / 2.0)

    def pixel_of_direction(self, d) -> np.ndarray:
        """BRIEF formula: pixel coordinates (px, py) of world directions d (..., 3) with z > 0."""
        right, up, fwd = self._basis
        d = np.asarray(d, float)
        x, y, z = d @ right, d @ up, d @ fwd
        t = self.tan_half_fov
        px = (1.0 + x / (z * t)) * self.width / 2.0
        py = (1.0 - y / (z * t) * self.width / self.height) * self.height / 2.0
        return np.stack([px, py], axis=-1)

    def with_size(self, width: int | None = None, height: int | None = None) -> "Camera":
        return Camera(self.position, self.look_at, self.up, self.fov_deg, width or self.width, height or self.height)

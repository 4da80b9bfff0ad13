"""The pinhole camera of docs/conventions.md, carried by a static viewer or by a moving one.

A moving viewer at V has a 3-velocity β (units of c) measured in the static orthonormal frame at V,
world axes; its 4-velocity in that frame is (γ, γβ), γ = 1/sqrt(1 − β²). Its camera frame (right, up,
forward from look_at and up) is taken in the viewer's own rest frame, whose spatial axes are the
static ones boosted by β (no rotation); directions and frequencies seen by it follow from the static
frame's by the special-relativistic aberration and Doppler formulas (render/shaders/project.wgsl).
"""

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


MOTIONS = ("static", "orbit", "fall")


def orbit_velocity(position, axis=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Static-frame 3-velocity (units of c) of a circular geodesic orbit through V = `position`: the
    great circle through V moving along axis × V̂ (prograde about `axis`), local speed
    β = sqrt(1 / (2 (r − 1))) (units a = 1: β² = M/(r − 2M)); needs r > 1.5 (photon sphere)."""
    V = np.asarray(position, float)
    r = float(np.linalg.norm(V))
    if r <= 1.5:
        raise InputError(f"a circular orbit needs r > 1.5 (outside the photon sphere), the camera is at r = {r:.6g}")
    d = np.cross(_vec3(axis, "orbit_axis"), V / r)
    n = np.linalg.norm(d)
    if n < 1e-9:
        raise InputError("camera orbit_axis must not be parallel to the camera position")
    return math.sqrt(0.5 / (r - 1.0)) * d / n


def fall_velocity(position, fall_from=None) -> np.ndarray:
    """Static-frame 3-velocity (units of c) of radial free fall through V = `position`, from rest at
    infinity (fall_from None: β = sqrt(1/r)) or from rest at r = fall_from (β² = (1/r − 1/R)/(1 − 1/R)),
    pointing towards the hole."""
    V = np.asarray(position, float)
    r = float(np.linalg.norm(V))
    if fall_from is None:
        b2 = 1.0 / r
    else:
        try:
            R = float(fall_from)
        except (TypeError, ValueError):
            raise InputError(f"camera fall_from must be a radius (number), got {fall_from!r}") from None
        if not (math.isfinite(R) and R >= r * (1.0 - 1e-9)):
            raise InputError(f"camera fall_from = {fall_from!r} must be a radius >= the camera's r = {r:.6g}")
        b2 = (1.0 / r - 1.0 / R) / (1.0 - 1.0 / R) if R > r else 0.0
    return -math.sqrt(max(b2, 0.0)) * V / r


@dataclass
class Camera:
    """Pinhole camera of a viewer at `position` V (world, units of a), looking at `look_at`, with
    `up` and a horizontal field of view `fov_deg` across `width` × `height` pixels.

    Motion of the viewer (default static; directions are then taken in the static frame at V,
    identified with world directions): `velocity` = 3-velocity β in the static frame at V (world axes,
    units of c, |β| < 1), or `motion` = "orbit" (circular geodesic orbit through V, prograde about
    `orbit_axis`, default z) or "fall" (radial free fall from rest at infinity, or at r = `fall_from`).
    The camera axes are then those of the moving viewer's rest frame. `time`: Schwarzschild coordinate
    time t of the frame at the viewer (moving objects are seen where they were when their light left).
    Raises InputError unless 1.01 <= |V| <= 500, |β| < 1 and the frame is well defined."""

    position: tuple = (30.0, 0.0, 0.0)
    look_at: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 0.0, 1.0)
    fov_deg: float = 60.0
    width: int = 1280
    height: int = 720
    velocity: tuple | None = None
    motion: str | None = None
    fall_from: float | None = None
    orbit_axis: tuple = (0.0, 0.0, 1.0)
    time: float = 0.0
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
        self.velocity = self._make_velocity()
        try:
            self.time = float(self.time)
        except (TypeError, ValueError):
            raise InputError(f"camera time must be a number (coordinate time), got {self.time!r}") from None
        if not math.isfinite(self.time):
            raise InputError(f"camera time must be finite, got {self.time}")

    def _make_velocity(self) -> np.ndarray:
        """Resolve velocity / motion into the static-frame 3-velocity β (np array, units of c)."""
        m = self.motion
        if m is not None and m not in MOTIONS:
            raise InputError(f"camera motion must be one of {', '.join(MOTIONS)}, got {m!r}")
        if m not in (None, "static") and self.velocity is not None:
            raise InputError("camera: give either velocity or motion, not both")
        if m == "orbit":
            b = orbit_velocity(self.position, self.orbit_axis)
        elif m == "fall":
            b = fall_velocity(self.position, self.fall_from)
        elif self.velocity is None:
            b = np.zeros(3)
        else:
            b = _vec3(self.velocity, "velocity")
        speed = float(np.linalg.norm(b))
        if not speed < 1.0:
            raise InputError(f"camera velocity has |β| = {speed:.6g}: a viewer must move slower than light (|β| < 1)")
        return b

    @property
    def beta(self) -> np.ndarray:
        """3-velocity β of the viewer in the static frame at V (world axes, units of c)."""
        return self.velocity

    @property
    def gamma(self) -> float:
        """Lorentz factor 1/sqrt(1 − β²) of the viewer relative to the static observer at V."""
        return 1.0 / math.sqrt(1.0 - float(self.velocity @ self.velocity))

    @property
    def four_velocity(self) -> np.ndarray:
        """4-velocity (γ, γβx, γβy, γβz) of the viewer in the static orthonormal frame at V."""
        return np.concatenate([[self.gamma], self.gamma * self.velocity])

    @property
    def moving(self) -> bool:
        return bool(np.any(self.velocity != 0.0))

    def _boost(self, d, sign: float) -> np.ndarray:
        """Unit directions d (..., 3) boosted by sign·β: the Lorentz transformation of a photon's
        direction (aberration) between the static frame at V and the viewer's frame."""
        d = np.asarray(d, float)
        if not self.moving:
            return d
        beta, g = self.velocity, self.gamma
        bd = sign * (d @ beta)[..., None]
        return (d + sign * (g * g / (g + 1.0) * bd + g) * beta) / (g * (1.0 + bd))

    def to_static(self, d) -> np.ndarray:
        """Unit directions d (..., 3) on the moving viewer's sky -> the static frame at V (project.wgsl
        to_static; identity for a static viewer)."""
        return self._boost(d, -1.0)

    def from_static(self, d) -> np.ndarray:
        """Unit directions d (..., 3) in the static frame at V -> the moving viewer's sky (the inverse of
        to_static)."""
        return self._boost(d, 1.0)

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
        i.e. camera components (x, y, z) = (right, up, forward) as in docs/conventions.md)."""
        return self._basis

    @property
    def tan_half_fov(self) -> float:
        return math.tan(math.radians(self.fov_deg) / 2.0)

    def pixel_of_direction(self, d) -> np.ndarray:
        """Pixel formula (docs/conventions.md): pixel coordinates (px, py) of world directions d (..., 3) with z > 0."""
        right, up, fwd = self._basis
        d = np.asarray(d, float)
        x, y, z = d @ right, d @ up, d @ fwd
        t = self.tan_half_fov
        px = (1.0 + x / (z * t)) * self.width / 2.0
        py = (1.0 - y / (z * t) * self.width / self.height) * self.height / 2.0
        return np.stack([px, py], axis=-1)

    def pixel_directions(self) -> np.ndarray:
        """(height, width, 3) unit world directions of the pixel centres (the inverse of
        pixel_of_direction at px = i + 0.5, py = j + 0.5), in the viewer's own (moving) frame."""
        right, up, fwd = self._basis
        t = self.tan_half_fov
        xs = (2.0 * (np.arange(self.width) + 0.5) / self.width - 1.0) * t
        ys = (1.0 - 2.0 * (np.arange(self.height) + 0.5) / self.height) * t * self.height / self.width
        d = xs[None, :, None] * right + ys[:, None, None] * up + fwd
        return d / np.linalg.norm(d, axis=2, keepdims=True)

    def with_size(self, width: int | None = None, height: int | None = None) -> "Camera":
        """A copy with another image size (None keeps that side)."""
        return self.moved(width=width or self.width, height=height or self.height)

    def moved(self, **changes) -> "Camera":
        """A copy with some fields changed (position, look_at, up, fov_deg, width, height, velocity,
        time); the viewer's velocity is kept as the resolved β unless `velocity` or `motion` is given
        (fall_from is kept too: the video's fall path starts there)."""
        kw = dict(position=self.position, look_at=self.look_at, up=self.up, fov_deg=self.fov_deg,
                  width=self.width, height=self.height, velocity=self.velocity, time=self.time,
                  fall_from=self.fall_from)
        if "motion" in changes:
            kw.pop("velocity")
        kw.update(changes)
        return Camera(**kw)

"""Camera paths for videos: functions of time (seconds) -> Camera.

Units: time `t` in seconds of video time; positions in units of the Schwarzschild radius a;
angles in degrees. `orbit` and keyframe paths give *static* viewers at their positions (the documented
camera: the path tours the scene, its pace is not a physical speed). `fall` gives the viewer of a
radial free fall: each camera carries the geodesic's velocity at its radius (aberration and Doppler
shift, scene/camera.py) and its coordinate time.

    orbit(camera, seconds)            circle about the z axis, one revolution over the video
    fall(camera, seconds)             free fall from rest at the start radius down to r = 1.05, looking
                                      at the hole
    load_keyframes(file, camera)      [[keyframe]] tables of a TOML file, interpolated linearly

A CameraPath knows its `duration` and whether it is `closed` (its end equals its start, as for the
orbit): `path.frame_times(fps)` gives the times of the video's frames accordingly.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .. import R_MAX, R_MIN
from ..errors import InputError
from ..scene.camera import Camera

#: Where the `fall` path ends (units of a): just outside the horizon, inside the valid range.
FALL_END_RADIUS = 1.05
#: Where `fall` starts when the scene camera is already at or below FALL_END_RADIUS.
FALL_DEFAULT_START = 30.0

PATH_NAMES = ("orbit", "fall")


@dataclass
class CameraPath:
    """A camera as a function of time: `path(t)` -> Camera for 0 <= t <= duration (seconds; clamped
    outside). `closed`: the path returns to its start at t = duration (the last frame is then left
    out of a video so that it loops without a repeated frame)."""

    name: str
    duration: float
    at: Callable[[float], Camera]
    closed: bool = False

    def __call__(self, t: float) -> Camera:
        return self.at(min(max(float(t), 0.0), self.duration))

    def frame_count(self, fps: float) -> int:
        """round(duration × fps), at least 1 (at least 2 for an open path, so that it reaches its end)."""
        n = max(1, int(round(self.duration * fps)))
        return n if self.closed or self.duration <= 0 else max(2, n)

    def frame_times(self, fps: float) -> np.ndarray:
        """Times (s) of the frames: i·duration/n for a closed path (i < n), i·duration/(n − 1) for an
        open one, so that its first and last frames show its two ends."""
        n = self.frame_count(fps)
        if self.closed or n == 1:
            return np.arange(n) * (self.duration / n)
        return np.linspace(0.0, self.duration, n)


def _seconds(seconds) -> float:
    s = float(seconds)
    if not (math.isfinite(s) and s > 0.0):
        raise InputError(f"video length must be a positive number of seconds, got {seconds!r}")
    return s


def _camera_like(camera: Camera, position, look_at, up=None, fov_deg=None, velocity=None, time=0.0) -> Camera:
    return Camera(position, look_at, camera.up if up is None else up,
                  camera.fov_deg if fov_deg is None else fov_deg, camera.width, camera.height,
                  velocity=velocity, time=time)


def _up_for(forward: np.ndarray, up: np.ndarray) -> np.ndarray:
    """`up`, or if it is (nearly) parallel to `forward`, another axis that is not."""
    f = forward / np.linalg.norm(forward)
    for cand in (up, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])):
        c = np.asarray(cand, float)
        n = np.linalg.norm(c)
        if n > 0 and np.linalg.norm(np.cross(f, c / n)) > 1e-6:
            return c
    return np.array([0.0, 1.0, 0.0])


def orbit(camera: Camera, seconds: float) -> CameraPath:
    """A circular orbit of `camera.position` about the z axis, counter-clockwise seen from +z.

    The cylindrical radius ρ = √(x² + y²) and the height z of the scene camera are kept (so is the
    distance r from the hole); the azimuth grows by 360° over `seconds`: φ(t) = φ₀ + 360° · t / seconds.
    The camera keeps looking at `camera.look_at` with the same up, field of view and image size.
    Raises InputError for a camera on the z axis (ρ = 0: there is no circle).
    """
    seconds = _seconds(seconds)
    x, y, z = (float(c) for c in camera.position)
    rho = math.hypot(x, y)
    if rho < 1e-9:
        raise InputError("the orbit path needs a scene camera off the z axis (its x and y are 0)")
    phi0 = math.atan2(y, x)
    up = _up_for(camera.look_at - camera.position, camera.up)

    def at(t: float) -> Camera:
        phi = phi0 + 2.0 * math.pi * t / seconds
        pos = (rho * math.cos(phi), rho * math.sin(phi), z)
        return _camera_like(camera, pos, camera.look_at, _up_for(camera.look_at - np.asarray(pos), up))

    return CameraPath("orbit", seconds, at, closed=True)


def fall_radius(t: float, seconds: float, r_start: float, r_end: float = FALL_END_RADIUS) -> float:
    """Radius (units of a) of the `fall` path at time t (s): the height above the horizon r − 1
    shrinks by the same factor every second, r(t) = 1 + (r_start − 1) · ((r_end − 1)/(r_start − 1))^(t/seconds),
    so the approach slows down near the hole (as much video time from r = 30 to 2.2 as from 2.2 to 1.05
    for the defaults) and ends exactly at r_end at t = seconds."""
    t = min(max(float(t), 0.0), seconds)
    if t >= seconds:
        return float(r_end)
    return 1.0 + (r_start - 1.0) * ((r_end - 1.0) / (r_start - 1.0)) ** (t / seconds)


def fall(camera: Camera, seconds: float, r_start: float | None = None,
         r_end: float = FALL_END_RADIUS, moving: bool = True) -> CameraPath:
    """A radial fall towards the hole along the direction of `camera.position`, looking at the hole
    (look_at = origin), from `r_start` (default: the scene camera's `fall_from` if it has one, else its
    radius, or 30 if that is not above r_end) down to `r_end` = 1.05 (units of a) at t = `seconds`; the radius at video time t is
    `fall_radius` (the video slows down near the hole).

    With `moving` (default) each frame is seen by the freely falling viewer released from rest at
    r_start: velocity β = −sqrt((1/r − 1/r_start)/(1 − 1/r_start)) r̂ in the static frame (0.975 c at
    r = 1.05 from 30), camera time = the geodesic's coordinate time since the release, so the sky
    crowds into a shrinking window ahead and blueshifts. moving=False: static viewers at r(t).
    """
    seconds = _seconds(seconds)
    pos = np.asarray(camera.position, float)
    r_cam = float(np.linalg.norm(pos))
    if r_start is None and camera.fall_from is not None and camera.fall_from > r_end:
        r_start = float(camera.fall_from)  # a camera already falling from rest there (scene `fall`)
    if r_start is None:
        r_start = r_cam if r_cam > r_end else FALL_DEFAULT_START
    r_start, r_end = float(r_start), float(r_end)
    if not (R_MIN <= r_end < r_start <= R_MAX):
        raise InputError(f"the fall path needs {R_MIN} <= r_end < r_start <= {R_MAX}, got r_start = {r_start:g}, "
                         f"r_end = {r_end:g}")
    n = pos / r_cam
    origin = np.zeros(3)
    up = _up_for(-n, camera.up)

    def at(t: float) -> Camera:
        r = fall_radius(t, seconds, r_start, r_end)
        if not moving:
            return _camera_like(camera, r * n, origin, up)
        from ..scene.camera import fall_velocity
        from ..scene.motion import fall_time

        return _camera_like(camera, r * n, origin, up, velocity=fall_velocity(r * n, r_start),
                            time=float(fall_time(r, r_start, r_start)))

    return CameraPath("fall", seconds, at, closed=False)


# -- keyframe files --------------------------------------------------------------------------------

_KEYFRAME_KEYS = {"t", "position", "look_at", "up", "fov_deg"}


def _vec(value, where: str, key: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {key} must be 3 numbers, got {value!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"{where}: {key} must be 3 finite numbers, got {value!r}")
    return a


def _closest_radius(a: np.ndarray, b: np.ndarray) -> float:
    """Smallest distance from the origin of the segment a–b."""
    d = b - a
    dd = float(d @ d)
    s = 0.0 if dd == 0.0 else min(1.0, max(0.0, -float(a @ d) / dd))
    return float(np.linalg.norm(a + s * d))


def keyframes_from_dict(doc: dict, camera: Camera, name: str = "keyframes") -> CameraPath:
    """The CameraPath of a parsed keyframe document (see `load_keyframes`)."""
    frames = doc.get("keyframe")
    unknown = sorted(set(doc) - {"keyframe"})
    if unknown:
        raise InputError(f"{name}: unknown top-level key {unknown[0]!r} (expected [[keyframe]] tables)")
    if frames is None:
        raise InputError(f"{name}: no [[keyframe]] tables (a path needs at least two)")
    if not isinstance(frames, list) or not all(isinstance(f, dict) for f in frames):
        raise InputError(f"{name}: 'keyframe' must be an array of tables, written [[keyframe]]")
    if len(frames) < 2:
        raise InputError(f"{name}: a path needs at least two [[keyframe]] tables, found {len(frames)}")
    ts, pos, look, ups, fovs = [], [], [], [], []
    up, fov = np.asarray(camera.up, float), float(camera.fov_deg)
    for i, f in enumerate(frames, start=1):
        where = f"{name}: keyframe {i}"
        bad = sorted(set(f) - _KEYFRAME_KEYS)
        if bad:
            raise InputError(f"{where}: unknown key {bad[0]!r} (known: t, position, look_at, up, fov_deg)")
        for key in ("t", "position", "look_at"):
            if key not in f:
                raise InputError(f"{where}: missing {key!r}")
        t = f["t"]
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t):
            raise InputError(f"{where}: t must be a number of seconds, got {t!r}")
        if ts and not t > ts[-1]:
            raise InputError(f"{where}: t = {t:g} s must be greater than keyframe {i - 1}'s t = {ts[-1]:g} s "
                             f"(times must increase)")
        p = _vec(f["position"], where, "position")
        r = float(np.linalg.norm(p))
        if not (R_MIN <= r <= R_MAX):
            raise InputError(f"{where}: position has r = {r:.6g}, outside the valid range {R_MIN} <= r <= {R_MAX}")
        if pos:
            rmin = _closest_radius(pos[-1], p)
            if rmin < R_MIN:
                raise InputError(f"{where}: the straight move from keyframe {i - 1} passes r = {rmin:.4g}, "
                                 f"inside r = {R_MIN} (add a keyframe to go around the hole)")
        la = _vec(f["look_at"], where, "look_at")
        if "up" in f:
            up = _vec(f["up"], where, "up")
        if "fov_deg" in f:
            fov = f["fov_deg"]
        try:
            Camera(p, la, up, fov, camera.width, camera.height)  # validates look_at, up and fov_deg
        except InputError as e:
            raise InputError(f"{where}: {e}") from None
        ts.append(float(t))
        pos.append(p)
        look.append(la)
        ups.append(np.asarray(up, float))
        fovs.append(float(fov))
    ts_a = np.array(ts)
    t0 = ts_a[0]

    def at(t: float) -> Camera:
        tau = t0 + t
        j = int(np.clip(np.searchsorted(ts_a, tau, side="right") - 1, 0, len(ts_a) - 2))
        s = min(max((tau - ts_a[j]) / (ts_a[j + 1] - ts_a[j]), 0.0), 1.0)
        p = (1 - s) * pos[j] + s * pos[j + 1]
        la = (1 - s) * look[j] + s * look[j + 1]
        u = (1 - s) * ups[j] + s * ups[j + 1]
        if np.linalg.norm(u) < 1e-9:
            u = ups[j]
        fov_t = (1 - s) * fovs[j] + s * fovs[j + 1]
        try:
            return Camera(p, la, _up_for(la - p, u), fov_t, camera.width, camera.height)
        except InputError as e:
            raise InputError(f"{name}: at t = {tau:g} s between keyframes {j + 1} and {j + 2}: {e}") from None

    return CameraPath(name, float(ts_a[-1] - t0), at, closed=False)


def load_keyframes(path, camera: Camera) -> CameraPath:
    """A camera path from a TOML file of `[[keyframe]]` tables::

        [[keyframe]]
        t = 0.0                        # seconds (must increase from one keyframe to the next)
        position = [30.0, 0.0, 3.0]    # the static viewer, units of a, 1.01 <= r <= 500
        look_at = [0.0, 0.0, 0.0]
        up = [0.0, 0.0, 1.0]           # optional: default the previous keyframe's (the first: the scene camera's)
        fov_deg = 60.0                 # optional, same default

    Between two keyframes position, look_at, up and fov_deg are interpolated linearly in time; the
    straight move between two keyframes must stay outside r = 1.01. The path starts at the first
    keyframe's t (video time 0) and lasts until the last one's. Image size comes from `camera`.
    Every problem raises InputError with a one-line message naming the file, the keyframe and the problem.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise InputError(f"cannot read keyframe file {path}: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise InputError(f"keyframe file {path} is not UTF-8 text") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path.name}: TOML syntax error: {str(e).splitlines()[0]}") from None
    return keyframes_from_dict(doc, camera, name=path.name)


def scaled(path: CameraPath, seconds: float) -> CameraPath:
    """The same path played over `seconds` instead of path.duration (faster or slower)."""
    seconds = _seconds(seconds)
    if path.duration <= 0:
        return path
    k = path.duration / seconds
    return CameraPath(path.name, seconds, lambda t: path.at(t * k), path.closed)


def camera_path(spec: str, camera: Camera, seconds: float | None = None) -> CameraPath:
    """'orbit', 'fall' or a keyframe .toml file -> CameraPath. `seconds`: the video length (default 10 s
    for orbit and fall; for a keyframe file its own span, or the keyframes' times rescaled to fit)."""
    if spec in PATH_NAMES:
        s = 10.0 if seconds is None else seconds
        return orbit(camera, s) if spec == "orbit" else fall(camera, s)
    p = Path(spec)
    if p.suffix.lower() == ".toml" or p.is_file():
        if not p.is_file():
            raise InputError(f"keyframe file not found: {spec}")
        kp = load_keyframes(p, camera)
        return kp if seconds is None else scaled(kp, seconds)
    raise InputError(f"unknown camera path {spec!r} (use orbit, fall or a keyframe .toml file)")

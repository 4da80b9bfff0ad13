"""Scene objects (pygfx / three.js style): geometry + material, lights, and the Scene itself.

Positions are world coordinates in units of a = 2GM/c²; temperatures in kelvin (rest frame of a static
emitter); colours linear RGB.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError


def _finite_array(value, shape_tail: tuple, name: str, dtype=np.float64) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers") from None
    if a.ndim != 1 + len(shape_tail) or tuple(a.shape[1:]) != shape_tail:
        want = "N×" + "×".join(str(s) for s in shape_tail) if shape_tail else "N"
        raise InputError(f"{name} must have shape {want}, got {tuple(a.shape)}")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        bad = int(np.argwhere(~np.all(np.isfinite(a.reshape(len(a), -1)), axis=1))[0, 0])
        raise InputError(f"{name}: entry {bad} is not finite (NaN or inf)")
    return a


def _per_vertex(value, n: int, name: str, positive: bool = True) -> np.ndarray:
    """A scalar broadcast to (n,), or an (n,) array; finite (and > 0 if positive)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number or one number per vertex") from None
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,) or not np.all(np.isfinite(a)) or (positive and not np.all(a > 0)):
        raise InputError(f"{name} must be one {'positive ' if positive else ''}finite number or one per vertex "
                         f"({n})")
    return a


def _velocities(value, n: int, name: str):
    """Optional (n, 3) 3-velocities in units of c in the local static frame, |β| < 1."""
    if value is None:
        return None
    v = _finite_array(value, (3,), name)
    if len(v) != n or not np.all(np.linalg.norm(v, axis=1) < 1.0):
        raise InputError(f"{name} must be one 3-velocity per vertex with |v| < 1 (units of c)")
    return v


def _motion(motion, positions: np.ndarray, velocities, name: str):
    """Bind an optional world line (bhraster.scene.motion: Orbit, Fall, Linear, Keyframes) to the object's
    vertices at t = 0 and check that it stays slower than light."""
    if motion is None:
        return None
    if not hasattr(motion, "bind"):
        raise InputError(f"{name} motion must be an Orbit, Fall, Linear, Keyframes or Rotation world line "
                         f"(bhraster.scene.motion)")
    if velocities is not None:
        raise InputError(f"{name}: give either per-vertex velocities or a motion (world line), not both")
    return motion.bind(positions, f"{name} motion")


def _temperature(t, name="temperature") -> float:
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number of kelvin, got {t!r}") from None
    if not (np.isfinite(t) and t > 0.0):
        raise InputError(f"{name} must be a positive finite number of kelvin, got {t}")
    return t


def _radiance(value, name: str) -> str:
    """A radiance mode name (bhraster.colour.RADIANCE_CODES): "color" or "blackbody"."""
    from ..colour import RADIANCE_CODES

    if value not in RADIANCE_CODES:
        raise InputError(f"{name} must be one of {', '.join(map(repr, RADIANCE_CODES))}, got {value!r}")
    return value


#: Tone curves of the PNG stage (bhraster.render.tonemap).
TONE_CURVES = ("clip", "aces")


def _color(value, name: str) -> tuple:
    c = _finite_array(value, (), name)
    if c.shape != (3,):
        raise InputError(f"{name} must be 3 numbers (linear RGB)")
    return tuple(float(x) for x in c)


@dataclass
class Material:
    """Surface appearance. Base colour = `color` × texture(uv) (if `texture`, an H×W×3/4 uint8 sRGB image)
    × black body at T' = f·`temperature` (if `temperature` is set; f = redshift). `emissive`: drawn as
    is, no shading (the paper's §2.1 first case); otherwise Phong: ambient + diffuse·(N·L) + specular·
    (R·V)^shininess per light. `double_sided = False`: a surface point is drawn only where the ray to
    the viewer leaves it on the side its (interpolated) normal points to. `radiance`: "color" (the
    black body at unit luminance at rest, colour and relative shift only) or "blackbody" (physical: the
    observed specific intensity B_ν(f·T), luminance relative to a 6500 K black body at rest;
    docs/photometry.md)."""

    temperature: float | None = 6500.0
    color: tuple = (1.0, 1.0, 1.0)
    texture: np.ndarray | None = None
    emissive: bool = False
    ambient: float = 0.08
    diffuse: float = 0.92
    specular: float = 0.1
    shininess: float = 32.0
    double_sided: bool = True
    radiance: str = "color"

    def __post_init__(self):
        self.radiance = _radiance(self.radiance, "material radiance")
        if self.temperature is not None:
            self.temperature = _temperature(self.temperature)
        self.color = _color(self.color, "material color")
        if self.texture is not None:
            tex = np.asarray(self.texture)
            if tex.ndim != 3 or tex.shape[2] not in (3, 4) or tex.dtype != np.uint8:
                raise InputError("texture must be an H×W×3 or H×W×4 uint8 image")
            self.texture = tex


def BlackbodyMaterial(temperature: float = 6500.0, **kw) -> Material:
    """A material whose colour is a black body at `temperature` (kelvin), shifted by the redshift."""
    return Material(temperature=temperature, **kw)


@dataclass
class Points:
    """Point sprites: `positions` (N, 3); `temperature` (scalar or (N,) kelvin); `size_px` diameter;
    `brightness` (scalar or (N,)) multiplies the colour; optional `velocities` (N, 3) (Doppler) or
    `motion` (a world line, bhraster.scene.motion; `positions` at t = 0). `radiance = "blackbody"`:
    stars by flux — each point is a point source of flux `brightness` (linear image units × pixels, at
    rest and unlensed), times the magnification and Y(f·T)/Y(T), spread over a normalised Gaussian PSF
    of σ = size_px / 4 (docs/photometry.md)."""

    positions: np.ndarray
    temperature: float | np.ndarray = 6500.0
    size_px: float = 3.0
    color: tuple = (1.0, 1.0, 1.0)
    brightness: float | np.ndarray = 1.0
    velocities: np.ndarray | None = None
    motion: object | None = None
    radiance: str = "color"

    def __post_init__(self):
        self.radiance = _radiance(self.radiance, "points radiance")
        self.positions = _finite_array(self.positions, (3,), "points positions")
        n = len(self.positions)
        self.temperature = _per_vertex(self.temperature, n, "points temperature")
        self.brightness = _per_vertex(self.brightness, n, "points brightness", positive=False)
        self.velocities = _velocities(self.velocities, n, "points velocities")
        self.motion = _motion(self.motion, self.positions, self.velocities, "points")
        self.color = _color(self.color, "points color")
        self.size_px = float(self.size_px)
        if not (0.0 < self.size_px <= 256.0):
            raise InputError(f"points size_px must be in (0, 256], got {self.size_px}")

    @property
    def n_primitives(self) -> int:
        return len(self.positions)


@dataclass
class Lines:
    """Line segments: `positions` (N, 3), `segments` (M, 2) vertex indices, `width_px` (>= 1 drawn),
    `temperature` (scalar or per vertex), optional `velocities` (N, 3) (Doppler) or `motion`;
    `radiance` as for Material."""

    positions: np.ndarray
    segments: np.ndarray
    temperature: float | np.ndarray = 6500.0
    width_px: float = 1.0
    color: tuple = (1.0, 1.0, 1.0)
    velocities: np.ndarray | None = None
    motion: object | None = None
    radiance: str = "color"

    def __post_init__(self):
        self.radiance = _radiance(self.radiance, "lines radiance")
        self.positions = _finite_array(self.positions, (3,), "lines positions")
        seg = _finite_array(self.segments, (2,), "lines segments", dtype=np.int64)
        if seg.size and (seg.min() < 0 or seg.max() >= len(self.positions)):
            raise InputError(f"lines segments index a vertex outside 0..{len(self.positions) - 1}")
        self.segments = seg
        self.temperature = _per_vertex(self.temperature, len(self.positions), "lines temperature")
        self.velocities = _velocities(self.velocities, len(self.positions), "lines velocities")
        self.motion = _motion(self.motion, self.positions, self.velocities, "lines")
        self.color = _color(self.color, "lines color")
        self.width_px = float(self.width_px)
        if not (0.0 < self.width_px <= 256.0):
            raise InputError(f"lines width_px must be in (0, 256], got {self.width_px}")

    @property
    def n_primitives(self) -> int:
        return len(self.segments)


@dataclass
class Mesh:
    """Triangle mesh: `positions` (N, 3), `faces` (M, 3), optional per vertex: `normals` (N, 3), `uvs`
    (N, 2, v = 0 at the image's top row), `temperatures` (N,) kelvin (replace the material's),
    `colors` (N, 3) linear factors, `velocities` (N, 3) static-frame 3-velocities / c (Doppler), or
    `motion`: a world line (bhraster.scene.motion) moving the whole mesh, `positions` being at t = 0."""

    positions: np.ndarray
    faces: np.ndarray
    material: Material = field(default_factory=Material)
    normals: np.ndarray | None = None
    uvs: np.ndarray | None = None
    temperatures: np.ndarray | None = None
    colors: np.ndarray | None = None
    velocities: np.ndarray | None = None
    motion: object | None = None

    def __post_init__(self):
        self.positions = _finite_array(self.positions, (3,), "mesh vertices")
        f = _finite_array(self.faces, (3,), "mesh faces", dtype=np.int64)
        if f.size and (f.min() < 0 or f.max() >= len(self.positions)):
            raise InputError(f"mesh faces index a vertex outside 0..{len(self.positions) - 1}")
        self.faces = f
        if self.normals is not None:
            self.normals = _finite_array(self.normals, (3,), "mesh normals")
            if len(self.normals) != len(self.positions):
                raise InputError("mesh normals must have one row per vertex")
        if self.uvs is not None:
            self.uvs = _finite_array(self.uvs, (2,), "mesh uvs")
            if len(self.uvs) != len(self.positions):
                raise InputError("mesh uvs must have one row per vertex")
        n = len(self.positions)
        if self.temperatures is not None:
            self.temperatures = _per_vertex(self.temperatures, n, "mesh temperatures", positive=False)
            if np.any(self.temperatures < 0):
                raise InputError("mesh temperatures must not be negative")
        if self.colors is not None:
            self.colors = _finite_array(self.colors, (3,), "mesh colors")
            if len(self.colors) != n:
                raise InputError("mesh colors must have one row per vertex")
        self.velocities = _velocities(self.velocities, n, "mesh velocities")
        self.motion = _motion(self.motion, self.positions, self.velocities, "mesh")

    @property
    def n_primitives(self) -> int:
        return len(self.faces)

    @classmethod
    def sphere(cls, center=(0.0, 0.0, 0.0), radius=1.0, n_lat=24, n_lon=48, material=None) -> "Mesh":
        """A closed UV sphere with normals and equirectangular UVs (u = longitude / 2π, v = colatitude / π).
        The seam and pole vertices are duplicated for their UVs, at bit-identical positions, so the
        surface stays watertight (the subdivision decides every edge from its end points' positions)."""
        lat = np.linspace(0.0, np.pi, n_lat + 1)
        lon = np.linspace(0.0, 2.0 * np.pi, n_lon + 1)
        th, ph = np.meshgrid(lat, lon, indexing="ij")
        n = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], axis=-1)
        n[:, -1] = n[:, 0]  # seam
        n[0, :] = (0.0, 0.0, 1.0)  # poles
        n[-1, :] = (0.0, 0.0, -1.0)
        uv = np.stack([ph / (2 * np.pi), th / np.pi], axis=-1).reshape(-1, 2)
        n = n.reshape(-1, 3)
        idx = np.arange((n_lat + 1) * (n_lon + 1)).reshape(n_lat + 1, n_lon + 1)
        a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
        t1 = np.stack([a, b, c], -1)[:-1].reshape(-1, 3)  # (a, b, c) is degenerate at the south pole
        t2 = np.stack([a, c, d], -1)[1:].reshape(-1, 3)   # (a, c, d) is degenerate at the north pole
        faces = np.concatenate([t1, t2])
        pos = np.asarray(center, float) + radius * n
        return cls(pos, faces, material or Material(), normals=n, uvs=uv)


@dataclass
class DirectionalLight:
    """Parallel light from infinity travelling along `direction` (world; towards the lit objects)."""

    direction: tuple = (-1.0, -0.5, -1.0)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    def __post_init__(self):
        d = _finite_array(self.direction, (), "light direction")
        if d.shape != (3,) or not np.any(d != 0.0):
            raise InputError("light direction must be 3 numbers, not all zero")
        d = d / np.max(np.abs(d))  # first to the order of 1: the norm of |x| ~ 1e200 would overflow
        self.direction = d / np.linalg.norm(d)
        c = _finite_array(self.color, (), "light color")
        if c.shape != (3,):
            raise InputError("light color must be 3 numbers")
        self.color = c
        self.intensity = float(self.intensity)


@dataclass
class Scene:
    """Objects and lights plus render settings: image `orders`, `subdivision_px` (Δ), linear RGB
    `background`, `magnification` (False: point sprites keep size and brightness), `exposure` (a
    factor on the linear image), and the tone-map stage that turns the linear image into the PNG
    (bhraster.render.tonemap): `tonemap` ("clip": clipped to [0, 1]; "aces": the fitted ACES filmic
    curve), `auto_exposure` (scale the image so that the log-average luminance of its lit pixels is
    0.18), `bloom` (in [0, 1]: that share of the light spread into a wide Gaussian halo)."""

    objects: list = field(default_factory=list)
    lights: list = field(default_factory=list)
    orders: tuple = (0, 1)
    subdivision_px: float = 1.0
    background: tuple = (0.0, 0.0, 0.0)
    magnification: bool = True
    exposure: float = 1.0
    tonemap: str = "clip"
    auto_exposure: bool = False
    bloom: float = 0.0

    def __post_init__(self):
        try:
            self.orders = tuple(sorted(set(int(k) for k in self.orders)))
        except (TypeError, ValueError):
            raise InputError(f"render orders must be a list of integers, got {self.orders!r}") from None
        if not self.orders or min(self.orders) < 0 or max(self.orders) > 3:
            raise InputError(f"render orders must be a non-empty subset of 0..3, got {list(self.orders)}")
        self.subdivision_px = float(self.subdivision_px)
        if not (0.05 <= self.subdivision_px <= 1000.0):
            raise InputError(f"render subdivision_px must be in [0.05, 1000], got {self.subdivision_px}")
        bg = _finite_array(self.background, (), "render background")
        if bg.shape != (3,):
            raise InputError("render background must be 3 numbers (linear RGB)")
        self.background = tuple(float(x) for x in bg)
        self.magnification = bool(self.magnification)
        try:
            self.exposure = float(self.exposure)
        except (TypeError, ValueError):
            raise InputError(f"render exposure must be a number, got {self.exposure!r}") from None
        if not (np.isfinite(self.exposure) and self.exposure > 0):
            raise InputError(f"render exposure must be a positive number, got {self.exposure}")
        if self.tonemap not in TONE_CURVES:
            raise InputError(f"render tonemap must be one of {', '.join(map(repr, TONE_CURVES))}, "
                             f"got {self.tonemap!r}")
        if not isinstance(self.auto_exposure, (bool, np.bool_)):
            raise InputError(f"render auto_exposure must be true or false, got {self.auto_exposure!r}")
        self.auto_exposure = bool(self.auto_exposure)
        try:
            self.bloom = float(self.bloom)
        except (TypeError, ValueError):
            raise InputError(f"render bloom must be a number, got {self.bloom!r}") from None
        if not (0.0 <= self.bloom <= 1.0):
            raise InputError(f"render bloom must be in [0, 1], got {self.bloom}")

    def add(self, *objs) -> "Scene":
        """Add objects (Points, Lines, Mesh) and DirectionalLights; returns the scene (chainable)."""
        for o in objs:
            (self.lights if isinstance(o, DirectionalLight) else self.objects).append(o)
        return self

    @property
    def n_primitives(self) -> int:
        return sum(o.n_primitives for o in self.objects)

"""Scene objects (pygfx / three.js style), lights and the Scene itself. Each object is a Geometry
(bhraster.scene.geometry: its vertex data) plus a material: Points + PointsMaterial, Lines +
LineMaterial, Mesh + Material; the renderers dispatch on the object's class through one registry
(bhraster.render.packing.KINDS).

Positions are world coordinates in units of a = 2GM/c²; temperatures in kelvin (rest frame of a static
emitter); colours linear RGB.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .geometry import Geometry, finite_array


def _motion(motion, geometry: Geometry, name: str):
    """Bind an optional world line (bhraster.scene.motion: Orbit, Fall, Linear, Keyframes) to the object's
    vertices at t = 0 and check that it stays slower than light."""
    if motion is None:
        return None
    if not hasattr(motion, "bind"):
        raise InputError(f"{name} motion must be an Orbit, Fall, Linear, Keyframes or Rotation world line "
                         f"(bhraster.scene.motion)")
    if geometry.velocities is not None:
        raise InputError(f"{name}: give either per-vertex velocities or a motion (world line), not both")
    return motion.bind(geometry.positions, f"{name} motion")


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
    c = finite_array(value, (), name)
    if c.shape != (3,):
        raise InputError(f"{name} must be 3 numbers (linear RGB)")
    return tuple(float(x) for x in c)


@dataclass
class Material:
    """A mesh's surface appearance. Base colour = `color` × texture(uv) (if `texture`, an H×W×3/4 uint8 sRGB image)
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
class PointsMaterial:
    """Point sprites' appearance: `size_px` diameter in pixels; colour = `color` × the black body at
    T' = f·T (T: the geometry's temperatures, else `temperature`; f = redshift) × the geometry's
    brightness. `radiance = "blackbody"`: stars by flux — each point is a point source of flux
    `brightness` (linear image units × pixels, at rest and unlensed), times the magnification and
    Y(f·T)/Y(T), spread over a normalised Gaussian PSF of σ = size_px / 4 (docs/photometry.md)."""

    size_px: float = 3.0
    color: tuple = (1.0, 1.0, 1.0)
    temperature: float = 6500.0
    radiance: str = "color"

    def __post_init__(self):
        self.radiance = _radiance(self.radiance, "points radiance")
        self.temperature = _temperature(self.temperature, "points temperature")
        self.color = _color(self.color, "points color")
        self.size_px = _pixels(self.size_px, "points size_px")


@dataclass
class LineMaterial:
    """Line segments' appearance: `width_px` (at least 1 drawn); colour = `color` × the black body at
    T' = f·T (T: the geometry's temperatures, else `temperature`); `radiance` as for Material."""

    width_px: float = 1.0
    color: tuple = (1.0, 1.0, 1.0)
    temperature: float = 6500.0
    radiance: str = "color"

    def __post_init__(self):
        self.radiance = _radiance(self.radiance, "lines radiance")
        self.temperature = _temperature(self.temperature, "lines temperature")
        self.color = _color(self.color, "lines color")
        self.width_px = _pixels(self.width_px, "lines width_px")


def _pixels(value, name: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number of pixels, got {value!r}") from None
    if not (0.0 < value <= 256.0):
        raise InputError(f"{name} must be in (0, 256], got {value}")
    return value


def _geometry(geometry, kind: str, index_width: int | None) -> Geometry:
    """`geometry` checked for an object of `kind`: a Geometry with indices of `index_width` columns (None:
    no indices, point sprites)."""
    if not isinstance(geometry, Geometry):
        raise InputError(f"{kind} geometry must be a bhraster.scene.Geometry, got {type(geometry).__name__}")
    if index_width is None:
        if geometry.indices is not None:
            raise InputError(f"{kind} geometry must have no indices (point sprites are its vertices)")
    elif geometry.indices is None or geometry.indices.shape[1] != index_width:
        raise InputError(f"{kind} geometry must have indices of shape M×{index_width}")
    return geometry


def _check_black_body_vertices(obj, kind: str, index_width: int | None) -> None:
    """Checks a Points or Lines `obj` of `kind` in place: its geometry (indices of index_width columns;
    None: none), its temperatures positive (each vertex is a black body), its motion bound."""
    obj.geometry = _geometry(obj.geometry, kind, index_width)
    if obj.geometry.temperatures is not None and not np.all(obj.geometry.temperatures > 0):
        raise InputError(f"{kind} temperatures must be positive")
    obj.motion = _motion(obj.motion, obj.geometry, kind)


def _vertex_temperatures(obj) -> np.ndarray:
    """(N,) kelvin of a Points or Lines: its geometry's temperatures, else its material's at every vertex."""
    g = obj.geometry
    return g.temperatures if g.temperatures is not None else np.full(g.n_vertices, obj.material.temperature)


@dataclass
class Points:
    """Point sprites at the vertices of `geometry` (no indices), drawn with `material` (PointsMaterial);
    `motion`: a world line (bhraster.scene.motion) moving them all, the positions being those at t = 0."""

    geometry: Geometry
    material: PointsMaterial = field(default_factory=PointsMaterial)
    motion: object | None = None

    def __post_init__(self):
        _check_black_body_vertices(self, "points", None)

    temperatures = property(_vertex_temperatures)

    @property
    def brightness(self) -> np.ndarray:
        """(N,): the geometry's brightness, else 1 for every point."""
        g = self.geometry
        return g.brightness if g.brightness is not None else np.ones(g.n_vertices)

    @property
    def n_primitives(self) -> int:
        return self.geometry.n_vertices


@dataclass
class Lines:
    """Line segments between the vertex pairs of `geometry` (indices M×2), drawn with `material`
    (LineMaterial); `motion` as for Points."""

    geometry: Geometry
    material: LineMaterial = field(default_factory=LineMaterial)
    motion: object | None = None

    def __post_init__(self):
        _check_black_body_vertices(self, "lines", 2)

    temperatures = property(_vertex_temperatures)

    @property
    def n_primitives(self) -> int:
        return len(self.geometry.indices)


@dataclass
class Mesh:
    """A triangle mesh: `geometry` (indices M×3) drawn with `material` (Material); the geometry's
    temperatures replace the material's, its colours multiply the base colour; `motion` as for Points."""

    geometry: Geometry
    material: Material = field(default_factory=Material)
    motion: object | None = None

    def __post_init__(self):
        self.geometry = _geometry(self.geometry, "mesh", 3)
        if not isinstance(self.material, Material):
            raise InputError(f"mesh material must be a bhraster.scene.Material, got {type(self.material).__name__}")
        self.motion = _motion(self.motion, self.geometry, "mesh")

    @property
    def black_body(self) -> bool:
        """Whether the base colour includes a black body (geometry or material temperatures)."""
        return self.material.temperature is not None or self.geometry.temperatures is not None

    @property
    def n_primitives(self) -> int:
        return len(self.geometry.indices)


@dataclass
class DirectionalLight:
    """Parallel light from infinity travelling along `direction` (world; towards the lit objects)."""

    direction: tuple = (-1.0, -0.5, -1.0)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    def __post_init__(self):
        d = finite_array(self.direction, (), "light direction")
        if d.shape != (3,) or not np.any(d != 0.0):
            raise InputError("light direction must be 3 numbers, not all zero")
        d = d / np.max(np.abs(d))  # first to the order of 1: the norm of |x| ~ 1e200 would overflow
        self.direction = d / np.linalg.norm(d)
        c = finite_array(self.color, (), "light color")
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
    0.18), `bloom` (in [0, 1]: that share of the light spread into a wide Gaussian halo).

    `spin`: the spacetime, the hole's dimensionless spin χ = J/M² (0 ≤ χ ≤ 0.998, axis world +z; 0 is
    the Schwarzschild hole). Around a spinning hole every "static" observer — the viewer, an emitter
    without motion — is the zero-angular-momentum observer (ZAMO) at its place, and velocities are
    measured by it (docs/conventions.md)."""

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
    spin: float = 0.0

    def __post_init__(self):
        from ..physics.kerr import check_spin

        self.spin = check_spin(self.spin, "spacetime spin")  # the physics' own range of spins
        try:
            self.orders = tuple(sorted(set(int(k) for k in self.orders)))
        except (TypeError, ValueError):
            raise InputError(f"render orders must be a list of integers, got {self.orders!r}") from None
        if not self.orders or min(self.orders) < 0 or max(self.orders) > 3:
            raise InputError(f"render orders must be a non-empty subset of 0..3, got {list(self.orders)}")
        self.subdivision_px = float(self.subdivision_px)
        if not (0.05 <= self.subdivision_px <= 1000.0):
            raise InputError(f"render subdivision_px must be in [0.05, 1000], got {self.subdivision_px}")
        bg = finite_array(self.background, (), "render background")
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

"""World lines of moving scene objects: rigid motions in Schwarzschild coordinate time t.

An object's `positions` are its vertices at t = 0 (world, units of a); a world line maps each of them
to P(t). Three kinds, evaluated the same way on the GPU (render/shaders/project.wgsl, `wl_*`):

    Orbit(omega=None)            rigid rotation about the z axis, P(t) = Rz(Ω t) P(0); default Ω is the
                                 circular geodesic's, Ω = sqrt(1/(2 ρ³)) at the cylindrical radius ρ
                                 of the object's centroid (units a = 1: Ω² = M/r³, M = 1/2)
    Fall(from_radius=None, end_radius=1.1)
                                 the centroid falls radially along a geodesic, from rest at infinity
                                 (None) or at r = from_radius; every vertex is translated with it,
                                 P = P(0) + (r_c − r_c(0)) n̂. Before its release (from rest) the object
                                 is at rest at from_radius; after r_c reaches end_radius it is gone
    Linear(velocity, t_start, t_end)
                                 constant coordinate velocity U = dP/dt (units of c) for
                                 t_start <= t <= t_end, at rest before and after: P = P(0) + U·clamp(t)
    Keyframes(times, translations)
                                 a rigid translation X(t) interpolated linearly between keyframes
                                 (t_i, X_i), at rest at X_0 before t_0 and at X_n after t_n: P = P(0) + X(t)
    Rotation(omega1=sqrt(1/2), power=1.5, direction=1)
                                 differentially rotating matter (the accretion disc): every point turns
                                 about +z at its own Ω(ρ) = direction · omega1 · ρ^(−power), ρ its
                                 cylindrical radius (default: Keplerian, Ω² = M/ρ³ with M = 1/2, the
                                 circular geodesics of the equatorial plane). The flow is stationary and
                                 axisymmetric: the mesh is the pattern the matter streams through
                                 (Eulerian), so every vertex's emission event is at its own position and
                                 the retarded-time solve is exact in one step (t_e = t_obs − T(P)); only the
                                 emitter's 4-velocity comes from the flow. (A Lagrangian mesh would wind
                                 up: its rings turn by different angles.)

The speed of each vertex is measured by the static observer at P: with u = dP/dt split into its radial
and tangential parts, β = u_r/(1 − 1/p) r̂ + u_t/sqrt(1 − 1/p) (proper length over proper time). A world
line whose β reaches 1 at a vertex inside the valid radii is rejected with InputError.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from .. import R_MAX, R_MIN
from ..errors import InputError
from ..wgsl_layout import array_length, shader_const, shader_text, struct_layout

#: Most moving objects in one scene (their world lines live in the Frame uniform).
MAX_WORLDLINES = array_length(struct_layout("Frame", shader_text("project.wgsl")).field("lines").type)
#: Most keyframes of all Keyframes world lines of one scene (they share a pool in the Frame uniform).
MAX_KEYFRAMES = array_length(struct_layout("Frame", shader_text("project.wgsl")).field("keys").type)
#: The slowest-than-light check samples the world line at this many times / radii.
CHECK_SAMPLES = 257


def static_beta(P: np.ndarray, u: np.ndarray, flat: bool = False) -> np.ndarray:
    """3-velocity (units of c) measured by the static observer at P (N, 3) of coordinate velocity
    u = dP/dt (N, 3): radial part / (1 − 1/p), tangential part / sqrt(1 − 1/p) (flat: u itself)."""
    P = np.asarray(P, float)
    u = np.asarray(u, float)
    if flat:
        return u
    p = np.linalg.norm(P, axis=-1, keepdims=True)
    n = P / p
    ur = np.sum(u * n, axis=-1, keepdims=True)
    lapse2 = np.clip(1.0 - 1.0 / p, 1e-300, None)
    return ur / lapse2 * n + (u - ur * n) / np.sqrt(lapse2)


def local_beta(P: np.ndarray, u: np.ndarray, spin: float = 0.0) -> np.ndarray:
    """3-velocity (units of c) of coordinate velocity u = dP/dt at P (N, 3) measured by the local static
    observer (static_beta), or by the ZAMO around a hole of spin χ = spin > 0 (physics.kerr.zamo_beta,
    which equals static_beta at χ = 0 up to rounding)."""
    if spin:
        from ..physics.kerr import zamo_beta

        return zamo_beta(spin, P, u)
    return static_beta(P, u)


def _check_speed(P: np.ndarray, u: np.ndarray, what: str, when: str, spin: float = 0.0) -> None:
    """InputError when some vertex of P (N, 3) with R_MIN <= p <= R_MAX moves at |β| >= 1 (measured by
    the static observer, or by the ZAMO around a hole of spin χ = spin > 0)."""
    p = np.linalg.norm(P, axis=-1)
    ok = (p >= R_MIN) & (p <= R_MAX)
    if not np.any(ok):
        return
    b = np.linalg.norm(local_beta(P[ok], u[ok], spin), axis=-1)
    j = int(np.argmax(b))
    if not b[j] < 1.0:
        raise InputError(f"{what}: a vertex at r = {p[ok][j]:.4g} would move at {b[j]:.4g} c {when}; "
                         f"world lines must stay slower than light (lower the speed or keep the object "
                         f"farther from the hole)")


def _number(value, name: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {value!r}")
    return x


def _fall_F(x):
    s = np.sqrt(x)
    return (2.0 / 3.0) * x * s + 2.0 * s - np.log((s + 1.0) / (s - 1.0))


def _fall_G(x, R: float):
    q = math.sqrt(R - 1.0)
    eta = np.arccos(np.clip(2.0 * np.asarray(x, float) / R - 1.0, -1.0, 1.0))
    th = np.tan(0.5 * eta)
    return np.log(np.abs((q + th) / (q - th))) + q * (eta + 0.5 * R * (eta + np.sin(eta)))


def fall_time(r, r0: float, from_radius: float | None):
    """Coordinate time t(r) of radial geodesic fall with t(r0) = 0 (units a = 1, 2M = 1).
    From rest at infinity: t = F(r0) − F(r), F(r) = (2/3) r^(3/2) + 2 sqrt(r) − ln((√r + 1)/(√r − 1))
    (dt/dr = −r^(3/2)/(r − 1)). From rest at R, cycloid r = (R/2)(1 + cos η):
    t = G(r) − G(r0), G = ln|(q + tan(η/2))/(q − tan(η/2))| + q (η + (R/2)(η + sin η)), q = sqrt(R − 1)
    (MTW 31.10)."""
    r = np.asarray(r, float)
    if from_radius is None:
        return _fall_F(r0) - _fall_F(r)
    return _fall_G(r, from_radius) - _fall_G(r0, from_radius)


def fall_speed(r, from_radius: float | None):
    """Local speed (units of c) of radial free fall at r measured by the static observer there:
    β² = 1/r from rest at infinity, (1/r − 1/R)/(1 − 1/R) from rest at R."""
    r = np.asarray(r, float)
    if from_radius is None:
        return np.sqrt(1.0 / r)
    R = float(from_radius)
    return np.sqrt(np.clip((1.0 / r - 1.0 / R) / (1.0 - 1.0 / R), 0.0, None))


class WorldLine:
    """What every world line tells the renderers: `kind` (its code in the Frame, project.wgsl),
    `stationary` (the picture does not change with t), `keys` ((N, 4) rows (t_i, X_i) of the shared
    keyframe pool, or None) and `pack(first_key)` (its 8 floats in the Frame)."""

    kind = 0
    stationary = False
    keys = None


@dataclass
class Orbit(WorldLine):
    """Rigid rotation about +z at angular velocity `omega` (radians per unit coordinate time; None: the
    circular geodesic's Ω = sqrt(1/(2 ρ³)) at the mean cylindrical radius ρ of the vertices, set by
    `bind`)."""

    omega: float | None = None
    kind = shader_const("project.wgsl", "WORLD_LINE_ORBIT")

    def bind(self, positions: np.ndarray, what: str = "orbit") -> "Orbit":
        self = copy.copy(self)  # one world line object may move several meshes
        P = np.asarray(positions, float)
        if self.omega is None:
            rho = float(np.mean(np.hypot(P[:, 0], P[:, 1])))
            if rho <= 1.5:
                raise InputError(f"{what}: a circular geodesic orbit needs the vertices at a mean ρ > 1.5 from "
                                 f"the z axis, got {rho:.4g} (or give omega)")
            self.omega = math.sqrt(0.5 / rho ** 3)
        self.omega = _number(self.omega, f"{what} omega")
        # a rigid rotation keeps |P| and ρ: checking t = 0 checks the whole world line
        _check_speed(P, self.omega * np.cross([0.0, 0.0, 1.0], P), what, "on this orbit")
        return self

    def position(self, P0, t):
        a = self.omega * t
        c, s = math.cos(a), math.sin(a)
        P0 = np.asarray(P0, float)
        return np.stack([c * P0[..., 0] - s * P0[..., 1], s * P0[..., 0] + c * P0[..., 1], P0[..., 2]], -1)

    def pack(self, first_key: int = 0) -> np.ndarray:
        return np.array([self.kind, self.omega, 0, 0, 0, 0, 0, 0], np.float32)


@dataclass
class Fall(WorldLine):
    """Radial geodesic fall of the centroid (rigid translation of all vertices), from rest at infinity
    (`from_radius` None) or at r = from_radius (>= the centroid's radius at t = 0), until `end_radius`."""

    from_radius: float | None = None
    end_radius: float = 1.1
    kind = shader_const("project.wgsl", "WORLD_LINE_FALL")

    def bind(self, positions: np.ndarray, what: str = "fall") -> "Fall":
        self = copy.copy(self)  # one world line object may move several meshes
        P = np.asarray(positions, float)
        c = P.mean(axis=0)
        self.r0 = float(np.linalg.norm(c))
        if self.r0 < 1e-9:
            raise InputError(f"{what}: the object's centroid is at the hole's centre; there is no radial direction")
        self.n = c / self.r0
        self.end_radius = _number(self.end_radius, f"{what} end_radius")
        if self.from_radius is not None:
            self.from_radius = _number(self.from_radius, f"{what} from_radius")
            if not self.from_radius >= self.r0:
                raise InputError(f"{what}: from_radius = {self.from_radius:g} must be >= the centroid's radius "
                                 f"{self.r0:.6g} at t = 0")
        if not (1.0 < self.end_radius < self.r0):
            raise InputError(f"{what}: end_radius = {self.end_radius:g} must lie between the horizon (1) and the "
                             f"centroid's radius {self.r0:.6g}")
        top = self.from_radius if self.from_radius is not None else min(R_MAX, 4.0 * self.r0)
        for rc in np.geomspace(self.end_radius, top, CHECK_SAMPLES):
            u = -fall_speed(rc, self.from_radius) * (1.0 - 1.0 / rc) * self.n
            Pr = P + (rc - self.r0) * self.n
            _check_speed(Pr, np.broadcast_to(u, Pr.shape), what, f"when the centroid is at r = {rc:.4g} "
                         f"(raise end_radius)")
        return self

    def time(self, rc):
        return fall_time(rc, self.r0, self.from_radius)

    def pack(self, first_key: int = 0) -> np.ndarray:
        R = 0.0 if self.from_radius is None else self.from_radius
        ref = _fall_F(self.r0) if self.from_radius is None else _fall_G(self.r0, self.from_radius)
        return np.array([self.kind, R, self.end_radius, self.r0, *self.n, ref], np.float32)


@dataclass
class Linear(WorldLine):
    """Constant coordinate velocity `velocity` = dP/dt (units of c, world axes) for t_start <= t <= t_end,
    at rest before and after (P = P(0) + U·clamp(t, t_start, t_end))."""

    velocity: tuple = (0.0, 0.0, 0.0)
    t_start: float = -1e4
    t_end: float = 1e4
    kind = shader_const("project.wgsl", "WORLD_LINE_LINEAR")

    def bind(self, positions: np.ndarray, what: str = "linear motion") -> "Linear":
        self = copy.copy(self)  # one world line object may move several meshes
        U = np.asarray(self.velocity, float).reshape(-1)
        if U.shape != (3,) or not np.all(np.isfinite(U)):
            raise InputError(f"{what}: velocity must be 3 finite numbers (units of c)")
        self.velocity = U
        self.t_start = _number(self.t_start, f"{what} t_start")
        self.t_end = _number(self.t_end, f"{what} t_end")
        if not self.t_end > self.t_start:
            raise InputError(f"{what}: t_end must be greater than t_start")
        P = np.asarray(positions, float)
        for t in np.linspace(self.t_start, self.t_end, CHECK_SAMPLES):
            Pt = P + U * t
            _check_speed(Pt, np.broadcast_to(U, Pt.shape), what, f"at t = {t:.4g}")
        return self

    def position(self, P0, t):
        return np.asarray(P0, float) + self.velocity * min(max(t, self.t_start), self.t_end)

    def pack(self, first_key: int = 0) -> np.ndarray:
        return np.array([self.kind, self.t_start, self.t_end, 0, *self.velocity, 0], np.float32)


@dataclass
class Keyframes(WorldLine):
    """Rigid translation through keyframes: at coordinate time `times[i]` the object is translated by
    `translations[i]` (3 floats, units of a) from its positions; linear in t in between (constant
    velocity per segment), at rest before the first and after the last keyframe."""

    times: tuple = ()
    translations: tuple = ()
    kind = shader_const("project.wgsl", "WORLD_LINE_KEYFRAMES")

    def bind(self, positions: np.ndarray, what: str = "keyframes") -> "Keyframes":
        self = copy.copy(self)  # one world line object may move several meshes
        try:
            t = np.asarray(self.times, float).reshape(-1)
            X = np.asarray(self.translations, float)
        except (TypeError, ValueError):
            raise InputError(f"{what}: times must be numbers and translations 3 numbers each") from None
        if len(t) < 2 or X.shape != (len(t), 3) or not (np.all(np.isfinite(t)) and np.all(np.isfinite(X))):
            raise InputError(f"{what}: give at least 2 keyframes: times (N numbers) and translations (N × 3 numbers)")
        if len(t) > MAX_KEYFRAMES:
            raise InputError(f"{what}: at most {MAX_KEYFRAMES} keyframes, got {len(t)}")
        if not np.all(np.diff(t) > 0):
            raise InputError(f"{what}: keyframe times must increase")
        self.times, self.translations = t, X
        P = np.asarray(positions, float)
        for i in range(len(t) - 1):
            U = (X[i + 1] - X[i]) / (t[i + 1] - t[i])
            for s in np.linspace(0.0, 1.0, 33):
                Pt = P + (1 - s) * X[i] + s * X[i + 1]
                _check_speed(Pt, np.broadcast_to(U, Pt.shape), what,
                             f"between keyframes {i + 1} and {i + 2} (t = {t[i]:g} .. {t[i + 1]:g})")
        return self

    def position(self, P0, t):
        X = np.array([np.interp(t, self.times, self.translations[:, j]) for j in range(3)])
        return np.asarray(P0, float) + X

    @property
    def keys(self) -> np.ndarray:
        """(N, 4) float32 rows (t_i, X_i) for the Frame's keyframe pool."""
        return np.column_stack([self.times, self.translations]).astype(np.float32)

    def pack(self, first_key: int = 0) -> np.ndarray:
        return np.array([self.kind, first_key, len(self.times), 0, 0, 0, 0, 0], np.float32)


@dataclass
class Rotation(WorldLine):
    """Stationary differential rotation about +z (rotating matter, e.g. the accretion disc): matter at
    cylindrical radius ρ moves at coordinate angular velocity Ω(ρ) = direction · omega1 · ρ^(−power)
    (radians per unit t; default Keplerian: omega1 = sqrt(1/2), power = 3/2, so that in the plane z = 0
    the static observer measures β = 1/sqrt(2 (ρ − 1)), the circular geodesic's). With offset ≠ 0,
    Ω(ρ) = direction · omega1 / (ρ^power + direction · offset): Kerr's Keplerian law for power = 3/2 and
    offset = a_K √M (keplerian_flow). spin: the hole's χ, which fixes the observer `beta_at` measures
    velocities with (the ZAMO; the static observer for χ = 0). The vertices are fixed points of the
    pattern the matter streams through; `beta_at` gives the matter's 3-velocity there."""

    omega1: float = math.sqrt(0.5)
    power: float = 1.5
    direction: int = 1
    offset: float = 0.0
    spin: float = 0.0
    kind = shader_const("project.wgsl", "WORLD_LINE_ROTATION")
    stationary = True  # the picture does not change with t: static renderers may draw it

    def bind(self, positions: np.ndarray, what: str = "rotation") -> "Rotation":
        self = copy.copy(self)  # one world line object may move several meshes
        self.omega1 = _number(self.omega1, f"{what} omega1")
        self.power = _number(self.power, f"{what} power")
        self.offset = _number(self.offset, f"{what} offset")
        from ..physics.kerr import check_spin

        self.spin = check_spin(self.spin)
        if self.direction not in (1, -1):
            raise InputError(f"{what}: direction must be 1 (counter-clockwise seen from +z) or -1")
        P = np.asarray(positions, float)
        if np.any(np.hypot(P[:, 0], P[:, 1]) < 1e-9) and self.power > 0.0:
            raise InputError(f"{what}: a vertex lies on the rotation axis, where Ω = omega1·ρ^(−power) is "
                             f"infinite")
        # stationary flow: checking t = 0 checks the whole world line
        _check_speed(P, self.velocity(P), what, "in this rotating flow (lower omega1 or move the matter out)",
                     self.spin)
        return self

    def omega(self, P) -> np.ndarray:
        """Ω (radians per unit coordinate time) at the points P (N, 3)."""
        P = np.asarray(P, float)
        rho = np.hypot(P[..., 0], P[..., 1])
        if self.offset == 0.0:
            return self.direction * self.omega1 * rho ** (-self.power)
        return self.direction * self.omega1 / (rho ** self.power + self.direction * self.offset)

    def velocity(self, P) -> np.ndarray:
        """Coordinate velocity u = dP/dt = Ω(ρ) ẑ × P (N, 3) of the matter at P."""
        P = np.asarray(P, float)
        w = self.omega(P)[..., None]
        return w * np.stack([-P[..., 1], P[..., 0], np.zeros_like(P[..., 0])], -1)

    def beta_at(self, P, flat: bool = False) -> np.ndarray:
        """3-velocity (units of c) of the matter at P (N, 3) measured by the static observer there, or by
        the ZAMO around a spinning hole (the one definition both renderers use: the GPU's project.wgsl
        `wl_flow` and the ray tracer)."""
        return self.velocity(P) if flat else local_beta(P, self.velocity(P), self.spin)

    def position(self, P0, t):
        return np.asarray(P0, float)  # the pattern is stationary

    def pack(self, first_key: int = 0) -> np.ndarray:
        return np.array([self.kind, self.omega1 * self.direction, self.power, self.offset * self.direction,
                         0, 0, 0, 0], np.float32)


def keplerian_flow(direction: int = 1, spin: float = 0.0) -> Rotation:
    """The accretion disc's flow: circular equatorial geodesics about +z (counter-clockwise for
    direction = 1) around a hole of spin χ, Ω = ±√M / (ρ^{3/2} ± a_K √M) (physics.kerr.keplerian_omega)."""
    from ..physics.kerr import M, check_spin

    chi = check_spin(spin)
    return Rotation(direction=direction, offset=chi * M * math.sqrt(M), spin=chi)


KINDS = {"orbit": Orbit, "fall": Fall, "linear": Linear, "keyframes": Keyframes, "rotation": Rotation}


def worldline_from_dict(t: dict, what: str = "motion"):
    """A world line from a TOML table {kind = "orbit" | "fall" | "linear" | "keyframes" | "rotation", ...its fields}."""
    if not isinstance(t, dict) or "kind" not in t:
        raise InputError(f"{what} must be a table with kind = \"orbit\", \"fall\", \"linear\", \"keyframes\" or "
                         f"\"rotation\"")
    kw = dict(t)
    kind = kw.pop("kind")
    cls = KINDS.get(kind)
    if cls is None:
        raise InputError(f"{what}: unknown kind {kind!r} (known: {', '.join(KINDS)})")
    allowed = {"orbit": {"omega"}, "fall": {"from_radius", "end_radius"},
               "linear": {"velocity", "t_start", "t_end"}, "keyframes": {"times", "translations"},
               "rotation": {"omega1", "power", "direction", "offset", "spin"}}[kind]
    bad = sorted(set(kw) - allowed)
    if bad:
        raise InputError(f"{what}: unknown key {bad[0]!r} for kind {kind!r} (allowed: {', '.join(sorted(allowed))})")
    return cls(**kw)

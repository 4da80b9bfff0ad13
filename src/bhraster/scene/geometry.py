"""Geometry: the vertex data of every scene object (points, lines and meshes alike), as in three.js and
pygfx an object is a Geometry plus a material (bhraster.scene.objects).

Frames and units: positions are world coordinates in Schwarzschild radii (a = 2GM/c² = 1), the hole at
the origin, z up; temperatures are black-body temperatures in kelvin in the emitter's rest frame;
velocities are 3-velocities in units of c in the local static frame; colours are linear RGB factors.
Texture coordinates follow the image: u = 0 at the image's left column, v = 0 at its top row.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError


def finite_array(value, shape_tail: tuple, name: str, dtype=np.float64) -> np.ndarray:
    """value as an array of shape (N, *shape_tail) with finite entries, or a one-line InputError naming `name`."""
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


def per_vertex(value, n: int, name: str, positive: bool = True) -> np.ndarray:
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


def _rows(value, n: int, width: int, name: str):
    """Optional (n, width) per-vertex rows."""
    if value is None:
        return None
    a = finite_array(value, (width,), name)
    if len(a) != n:
        raise InputError(f"{name} must have one row per vertex ({n})")
    return a


@dataclass
class Geometry:
    """Vertex data of one object. Per vertex (N rows): `positions` (N, 3), optional `normals` (N, 3, unit
    length; meshes without them get area-weighted ones), `uvs` (N, 2; v = 0 at the image's top row),
    `colors` (N, 3, linear factors), `temperatures` (N,) kelvin (a number is broadcast; it replaces the
    material's temperature), `brightness` (N,) (point sprites: a factor on the colour, or the flux with
    radiance "blackbody"), `velocities` (N, 3; |v| < 1, Doppler shift) and `ids` (N,) integer labels (a
    catalogue's star numbers; not drawn). `indices`: None for point sprites, (M, 2) vertex pairs for
    line segments, (M, 3) triangles counter-clockwise seen from the side the normals point to.
    `groups`: name -> slice of `indices` rows, for models built from named parts."""

    positions: np.ndarray
    indices: np.ndarray | None = None
    normals: np.ndarray | None = None
    uvs: np.ndarray | None = None
    colors: np.ndarray | None = None
    temperatures: np.ndarray | None = None
    brightness: np.ndarray | None = None
    velocities: np.ndarray | None = None
    ids: np.ndarray | None = None
    groups: dict = field(default_factory=dict)

    def __post_init__(self):
        self.positions = finite_array(self.positions, (3,), "positions")
        n = len(self.positions)
        if self.indices is not None:
            idx = np.asarray(self.indices)
            width = idx.shape[1] if idx.ndim == 2 and idx.shape[1] in (2, 3) else 3
            idx = finite_array(idx, (width,), "indices", dtype=np.int64)
            if idx.size and (idx.min() < 0 or idx.max() >= n):
                raise InputError(f"indices name a vertex outside 0..{n - 1}")
            self.indices = idx
        self.normals = _rows(self.normals, n, 3, "normals")
        self.uvs = _rows(self.uvs, n, 2, "uvs")
        self.colors = _rows(self.colors, n, 3, "colors")
        if self.temperatures is not None:
            self.temperatures = per_vertex(self.temperatures, n, "temperatures", positive=False)
            if np.any(self.temperatures < 0):
                raise InputError("temperatures must not be negative")
        if self.brightness is not None:
            self.brightness = per_vertex(self.brightness, n, "brightness", positive=False)
        if self.velocities is not None:
            v = _rows(self.velocities, n, 3, "velocities")
            if not np.all(np.linalg.norm(v, axis=1) < 1.0):
                raise InputError("velocities must be 3-velocities with |v| < 1 (units of c)")
            self.velocities = v
        if self.ids is not None:
            self.ids = np.ascontiguousarray(self.ids, dtype=np.int64)
            if self.ids.shape != (n,):
                raise InputError(f"ids must have one entry per vertex ({n})")

    @property
    def n_vertices(self) -> int:
        return len(self.positions)

    @classmethod
    def sphere(cls, center=(0.0, 0.0, 0.0), radius: float = 1.0, n_lat: int = 24, n_lon: int = 48,
               prime_meridian=(1.0, 0.0, 0.0)) -> "Geometry":
        """A closed latitude–longitude sphere, axis +z, with radial normals and equirectangular UVs:
        u = (longitude + 180°) / 360°, longitude east of `prime_meridian` (u = 0.5 faces it), v = 0 at the
        north pole. ``2 n_lon (n_lat - 1)`` triangles: one per longitude step in each polar cap (with its
        own pole vertex at the middle of its u interval) and two in each of the n_lat - 2 inner bands. The
        seam and pole vertices are duplicated for their UVs at bit-identical positions, so the surface
        stays watertight (the subdivision decides every edge from its end points' positions)."""
        n_lon, n_lat = int(n_lon), int(n_lat)
        z = np.array([0.0, 0.0, 1.0])
        pm = normalize(np.asarray(prime_meridian, dtype=np.float64))
        pm = normalize(pm - pm[2] * z)  # keep it equatorial
        east = np.cross(z, pm)
        lat = np.linspace(-np.pi / 2, np.pi / 2, n_lat + 1)  # ring latitudes, poles included
        lon = np.linspace(-np.pi, np.pi, n_lon + 1)  # the seam twice
        la, lo = np.meshgrid(lat[1:-1], lon, indexing="ij")  # the inner rings
        dirs = (np.cos(la)[..., None] * (np.cos(lo)[..., None] * pm + np.sin(lo)[..., None] * east)
                + np.sin(la)[..., None] * z)
        dirs[:, -1] = dirs[:, 0]  # the seam: bit-identical positions on both sides
        dirs = dirs.reshape(-1, 3)
        ring_uv = np.stack([(lo.ravel() + np.pi) / (2 * np.pi), (np.pi / 2 - la.ravel()) / np.pi], 1)
        w = n_lon + 1
        j = np.arange(n_lon)
        umid = (j + 0.5) / n_lon
        south, north = len(dirs), len(dirs) + n_lon
        dirs = np.concatenate([dirs, np.tile(-z, (n_lon, 1)), np.tile(z, (n_lon, 1))])
        uv = np.concatenate([ring_uv, np.stack([umid, np.ones(n_lon)], 1), np.stack([umid, np.zeros(n_lon)], 1)])
        tris = [np.stack([south + j, j + 1, j], 1)]  # south cap, counter-clockwise seen from below
        for i in range(n_lat - 2):
            a, b, c, d = i * w + j, i * w + j + 1, (i + 1) * w + j + 1, (i + 1) * w + j
            tris += [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
        top = (n_lat - 2) * w
        tris.append(np.stack([north + j, top + j, top + j + 1], 1))
        pos = np.asarray(center, dtype=np.float64) + float(radius) * dirs
        return cls(pos, np.concatenate(tris), normals=dirs, uvs=uv)

    def to_trimesh(self, process: bool = False):
        """A ``trimesh.Trimesh`` of a triangle geometry (for export and checks)."""
        import trimesh

        return trimesh.Trimesh(self.positions, self.indices, vertex_normals=self.normals, process=process)


def merged(geometries: list[Geometry], names: list[str] | None = None) -> Geometry:
    """The geometries concatenated (indices offset); a per-vertex attribute is kept only if every geometry
    has it. With `names`, each part's rows of indices become the group of that name (the parts' own
    groups are not carried over)."""
    off = np.cumsum([0] + [g.n_vertices for g in geometries])
    rows = np.cumsum([0] + [len(g.indices) for g in geometries])
    groups = {} if names is None else {k: slice(int(rows[i]), int(rows[i + 1])) for i, k in enumerate(names)}

    def cat(attr):
        parts = [getattr(g, attr) for g in geometries]
        return None if any(x is None for x in parts) else np.concatenate(parts)

    return Geometry(cat("positions"), np.concatenate([g.indices + o for g, o in zip(geometries, off)]),
                    normals=cat("normals"), uvs=cat("uvs"), colors=cat("colors"), temperatures=cat("temperatures"),
                    brightness=cat("brightness"), velocities=cat("velocities"), ids=cat("ids"), groups=groups)


def normalize(v: np.ndarray, fallback=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Unit vectors along the last axis; `fallback` where a vector is zero."""
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 1e-300, v / np.where(n > 1e-300, n, 1.0), np.asarray(fallback, dtype=np.float64))


def vertex_normals(positions: np.ndarray, indices: np.ndarray, fallback=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Area-weighted unit vertex normals of a triangle mesh: the sum of the face normals
    (p1 − p0) × (p2 − p0) round each vertex, normalised; `fallback` where that sum is zero."""
    p = np.asarray(positions, dtype=np.float64)
    f = np.asarray(indices)
    fn = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    vn = np.zeros_like(p)
    for k in range(3):
        np.add.at(vn, f[:, k], fn)
    return normalize(vn, fallback)


def save_obj(geometry: Geometry, path, texture: Path | None = None) -> Path:
    """Write a triangle geometry as a Wavefront OBJ (positions, normals, uvs if present; 1-based indices;
    OBJ's v = 0 is the image's bottom row). With `texture` (an image file), a sibling ``.mtl`` referring
    to it by absolute path is written too."""
    path = Path(path)
    head = []
    if texture is not None:
        mtl = path.with_suffix(".mtl")
        mtl.write_text(f"newmtl m0\nKd 1 1 1\nmap_Kd {Path(texture).resolve()}\n")
        head = [f"mtllib {mtl.name}", "usemtl m0"]
    buf = ["\n".join(head)] if head else []
    buf.append("\n".join(f"v {x:.7g} {y:.7g} {z:.7g}" for x, y, z in geometry.positions.astype(np.float32)))
    normals = geometry.normals if geometry.normals is not None else vertex_normals(geometry.positions,
                                                                                   geometry.indices)
    buf.append("\n".join(f"vn {x:.6g} {y:.6g} {z:.6g}" for x, y, z in normals.astype(np.float32)))
    f = geometry.indices + 1
    if geometry.uvs is not None:
        buf.append("\n".join(f"vt {u:.6g} {1.0 - v:.6g}" for u, v in geometry.uvs.astype(np.float32)))
        buf.append("\n".join(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in f))
    else:
        buf.append("\n".join(f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in f))
    path.write_text("\n".join(buf) + "\n")
    return path

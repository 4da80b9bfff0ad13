"""Plain geometry containers returned by the asset generators (numpy only, no GPU code).

All positions are world coordinates in Schwarzschild radii (a = 1), black hole at the origin, z up.
Temperatures are black-body colour temperatures in kelvin (before any redshift).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def _f32(a, shape_tail: tuple[int, ...] | None = None) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float32)
    if shape_tail is not None and a.shape[1:] != shape_tail:
        raise ValueError(f"expected shape (N, {shape_tail}), got {a.shape}")
    return a


def _i32(a, ncol: int) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.int32)
    if a.ndim != 2 or a.shape[1] != ncol:
        raise ValueError(f"expected shape (M, {ncol}), got {a.shape}")
    return a


@dataclass
class PointSet:
    """Point sprites (e.g. stars).

    positions   (N, 3) float32, world coordinates
    temperature (N,)   float32, kelvin
    brightness  (N,)   float32, relative flux (dimensionless, brightest ~ 1)
    ids         optional (N,) int32 labels (e.g. HR numbers)
    """

    positions: np.ndarray
    temperature: np.ndarray
    brightness: np.ndarray
    ids: np.ndarray | None = None

    def __post_init__(self):
        self.positions = _f32(self.positions, (3,))
        n = len(self.positions)
        self.temperature = _f32(np.broadcast_to(self.temperature, (n,)))
        self.brightness = _f32(np.broadcast_to(self.brightness, (n,)))
        if self.ids is not None:
            self.ids = np.ascontiguousarray(self.ids, dtype=np.int32)

    @property
    def count(self) -> int:
        return len(self.positions)


@dataclass
class LineSet:
    """Line segments.

    positions   (N, 3) float32 vertices
    segments    (M, 2) int32 vertex indices, one row per segment
    temperature (N,) float32 per-vertex kelvin (a scalar is broadcast)
    """

    positions: np.ndarray
    segments: np.ndarray
    temperature: np.ndarray | float = 6500.0

    def __post_init__(self):
        self.positions = _f32(self.positions, (3,))
        self.segments = _i32(self.segments, 2)
        self.temperature = _f32(np.broadcast_to(self.temperature, (len(self.positions),)))

    @property
    def count(self) -> int:
        return len(self.segments)


@dataclass
class TriMesh:
    """Indexed triangle mesh.

    positions   (N, 3) float32 vertices, world coordinates
    indices     (M, 3) int32, counter-clockwise seen from outside (normals point outward)
    normals     (N, 3) float32 unit vertex normals
    uvs         (N, 2) float32 texture coordinates in [0, 1] (v = 0 at the bottom of the image,
                OpenGL convention), or None
    temperature (N,) float32 kelvin per vertex, or None (use the texture / a scene default)
    texture     path of the texture image, or None
    velocity_static  (N, 3) float32 per-vertex 3-velocity in units of c in the local static frame
                (only for moving matter, e.g. the accretion disc), or None
    flow        the matter's world line (bhraster.scene.motion, e.g. the disc's Rotation), or None;
                when given, velocity_static is flow.beta_at(positions) and renderers use the flow
    emissive    True for self-luminous geometry (no shading)
    colors      (N, 3) float32 linear-RGB albedo per vertex in [0, 1], or None (an alternative to
                ``temperature`` for painted models such as the train)
    parts       name -> slice of ``indices`` rows, for models built from named parts
    """

    positions: np.ndarray
    indices: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray | None = None
    temperature: np.ndarray | None = None
    texture: Path | None = None
    velocity_static: np.ndarray | None = None
    emissive: bool = False
    colors: np.ndarray | None = None
    parts: dict[str, slice] = field(default_factory=dict)
    flow: object | None = None

    def __post_init__(self):
        self.positions = _f32(self.positions, (3,))
        self.indices = _i32(self.indices, 3)
        self.normals = _f32(self.normals, (3,))
        n = len(self.positions)
        if self.normals.shape[0] != n:
            raise ValueError("normals must have one row per vertex")
        if self.uvs is not None:
            self.uvs = _f32(self.uvs, (2,))
        if self.temperature is not None:
            self.temperature = _f32(np.broadcast_to(self.temperature, (n,)))
        if self.velocity_static is not None:
            self.velocity_static = _f32(self.velocity_static, (3,))
        if self.colors is not None:
            self.colors = _f32(self.colors, (3,))
        if self.texture is not None:
            self.texture = Path(self.texture)

    @property
    def count(self) -> int:
        return len(self.indices)

    def to_trimesh(self, process: bool = False):
        """A ``trimesh.Trimesh`` view (for export / checks); trimesh is imported lazily."""
        import trimesh

        return trimesh.Trimesh(self.positions, self.indices, vertex_normals=self.normals,
                               process=process)


def vertex_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (unit length; falls back to +z for isolated vertices)."""
    p = np.asarray(positions, dtype=np.float64)
    f = np.asarray(indices)
    fn = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    vn = np.zeros_like(p)
    for k in range(3):
        np.add.at(vn, f[:, k], fn)
    return normalize(vn)


def normalize(v: np.ndarray, fallback=(0.0, 0.0, 1.0)) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    out = np.where(n > 1e-300, v / np.where(n > 1e-300, n, 1.0), np.asarray(fallback, dtype=np.float64))
    return out


def merge_meshes(meshes: list[TriMesh], names: list[str] | None = None) -> TriMesh:
    """Concatenate meshes (uvs / temperature / velocity kept only if every mesh has them)."""
    pos, idx, nrm, uv, tmp, vel, col = [], [], [], [], [], [], []
    parts: dict[str, slice] = {}
    off = 0
    toff = 0
    for i, m in enumerate(meshes):
        pos.append(m.positions)
        idx.append(m.indices + off)
        nrm.append(m.normals)
        uv.append(m.uvs)
        tmp.append(m.temperature)
        vel.append(m.velocity_static)
        col.append(m.colors)
        if names is not None:
            parts[names[i]] = slice(toff, toff + len(m.indices))
        off += len(m.positions)
        toff += len(m.indices)

    def cat(lst):
        return None if any(x is None for x in lst) else np.concatenate(lst)

    return TriMesh(np.concatenate(pos), np.concatenate(idx), np.concatenate(nrm), uvs=cat(uv),
                   temperature=cat(tmp), velocity_static=cat(vel), colors=cat(col), parts=parts)


def save_obj(mesh: TriMesh, path, mtl_texture: bool = True) -> Path:
    """Write a Wavefront OBJ (positions, normals, uvs if present; 1-based indices). If the mesh has
    a texture, a sibling ``.mtl`` referring to it (absolute path) is written too."""
    path = Path(path)
    lines = []
    if mesh.texture is not None and mtl_texture:
        mtl = path.with_suffix(".mtl")
        mtl.write_text(f"newmtl m0\nKd 1 1 1\nmap_Kd {Path(mesh.texture).resolve()}\n")
        lines += [f"mtllib {mtl.name}", "usemtl m0"]
    buf = ["\n".join(lines)] if lines else []
    buf.append("\n".join(f"v {x:.7g} {y:.7g} {z:.7g}" for x, y, z in mesh.positions))
    buf.append("\n".join(f"vn {x:.6g} {y:.6g} {z:.6g}" for x, y, z in mesh.normals))
    f = mesh.indices + 1
    if mesh.uvs is not None:
        buf.append("\n".join(f"vt {u:.6g} {v:.6g}" for u, v in mesh.uvs))
        buf.append("\n".join(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in f))
    else:
        buf.append("\n".join(f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in f))
    path.write_text("\n".join(buf) + "\n")
    return path

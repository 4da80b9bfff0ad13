"""Scene objects as the GPU sees them: the kind registry and the vertex packing shared by the renderer,
the web export and the ray tracer.

Every scene object class (bhraster.scene.objects: Points, Lines, Mesh) is registered once in KINDS with
its ObjectKind: the draw kind of the passes (DrawKind: "point", "line", "tri"), its name in the web
export's scene.json ("points", "lines", "mesh"), its glTF primitive mode, and the functions that pack
its vertices, primitives and style. `object_kind(obj)` looks an object's kind up (InputError for
anything else).

Vertex layout (struct WVert of project.wgsl): per vertex 20 float32 = five vec4 —

    0:3   position (world, units of a)     3      temperature (kelvin, emitter's rest frame)
    4:7   normal (world, unit or zero)     7      unused
    8:10  uv (v = 0 at the image's top)    10:12  unused
    12:15 linear colour factor (1 where not given; points: the brightness)
    16:19 velocity (static frame, units of c)    19  world line: 0 none, i follows line i − 1

Primitives: uint32 vertex indices, (M, 2) per line segment, (M, 3) per triangle; points have none.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Callable

import numpy as np

from ..colour import RADIANCE_CODES
from ..errors import InputError
from ..scene.geometry import vertex_normals
from ..scene.objects import Lines, Mesh, Points
from ..wgsl_layout import shader_text, struct_layout

#: float32 per packed vertex (struct WVert of project.wgsl: five vec4).
WVERT_FLOATS = struct_layout("WVert", shader_text("project.wgsl")).size // 4
#: Largest chunk of one object in one Job (vertices / primitives): with the ×4 growth of a level they
#: stay far below one storage binding (128 MiB: 2.2M projected vertices, 8M primitives).
CHUNK_PRIMS = 1 << 18
CHUNK_POINTS = 1 << 20


class DrawKind(str, Enum):
    """How the passes draw an object: point sprites, line segments or triangles (the strings are those of
    the subdivision and raster passes)."""

    POINT = "point"
    LINE = "line"
    TRI = "tri"


def pack_wverts(positions, temperature=None, normals=None, uvs=None, colors=None, velocities=None,
                line_id: int = 0) -> np.ndarray:
    """Pack struct WVert (module docstring): (N, WVERT_FLOATS) float32 from positions (N, 3) world units
    and optional per-vertex temperature (K), normals, uvs (v = 0 at the top), linear colour factors
    (1 where not given) and static-frame velocities (units of c); line_id > 0: the vertices follow world
    line line_id − 1 of the frame (vel.w)."""
    n = len(positions)
    a = np.zeros((n, WVERT_FLOATS), np.float32)
    a[:, 0:3] = positions
    if temperature is not None:
        a[:, 3] = temperature
    if normals is not None:
        a[:, 4:7] = normals
    if uvs is not None:
        a[:, 8:10] = uvs
    a[:, 12:15] = 1.0 if colors is None else colors
    if velocities is not None:
        a[:, 16:19] = velocities
    a[:, 19] = line_id
    return a


def mesh_normals(mesh: Mesh) -> np.ndarray:
    """(N, 3) the normals a Mesh is shaded with, world frame: its geometry's, else the area-weighted
    vertex normals (zero where undefined: shaded as facing the viewer)."""
    g = mesh.geometry
    return g.normals if g.normals is not None else vertex_normals(g.positions, g.indices, fallback=(0.0, 0.0, 0.0))


def morton_order(points: np.ndarray) -> np.ndarray:
    """Indices that sort points (M, 3) along a Z-order (Morton) curve over their bounding box, 10 bits per
    axis: consecutive runs of the result are compact patches (stable for equal codes)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    q = ((points - lo) / np.where(hi > lo, hi - lo, 1.0) * 1023.0).astype(np.uint64)
    code = np.zeros(len(points), np.uint64)
    for bit in range(10):
        for axis in range(3):
            code |= ((q[:, axis] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + axis)
    return np.argsort(code, kind="stable")


def chunks(wv: np.ndarray, prims: np.ndarray | None) -> list:
    """Split an object's packed vertices wv (N, WVERT_FLOATS) and uint32 primitives (M, k) (None: points)
    into pieces [(wv, prims)] of at most CHUNK_PRIMS primitives (CHUNK_POINTS points), each with its own
    compact vertex list. The primitives are taken in the Morton order of their centroids, so that each
    piece is a compact patch of the object (few vertices and edges shared with other pieces, whatever
    the order of the primitive list). Pieces share bit-identical vertices along their borders, so
    per-edge subdivision stays crack-free across them."""
    if prims is None:
        return [(wv[i:i + CHUNK_POINTS], None) for i in range(0, len(wv), CHUNK_POINTS)]
    if len(prims) <= CHUNK_PRIMS:
        return [(wv, prims)]
    prims = prims[morton_order(wv[prims, 0:3].astype(np.float64).mean(axis=1))]
    out = []
    for i in range(0, len(prims), CHUNK_PRIMS):
        part = prims[i:i + CHUNK_PRIMS]
        used, inverse = np.unique(part, return_inverse=True)
        out.append((wv[used], inverse.reshape(part.shape).astype(np.uint32)))
    return out


def _pack_points(obj: Points, line_id: int) -> tuple[np.ndarray, None]:
    """Points: per-vertex temperature, the brightness as colour factor, velocities; no primitives."""
    return pack_wverts(obj.geometry.positions, obj.temperatures, colors=obj.brightness[:, None],
                       velocities=obj.geometry.velocities, line_id=line_id), None


def _pack_lines(obj: Lines, line_id: int) -> tuple[np.ndarray, np.ndarray]:
    """Lines: per-vertex temperature and velocities; the segments (M, 2) as uint32."""
    g = obj.geometry
    return (pack_wverts(g.positions, obj.temperatures, velocities=g.velocities, line_id=line_id),
            g.indices.astype(np.uint32))


def _pack_mesh(obj: Mesh, line_id: int) -> tuple[np.ndarray, np.ndarray]:
    """Mesh: per-vertex temperatures (else the material's, else 0), normals (mesh_normals), uvs, colours,
    velocities; the faces (M, 3) as uint32."""
    g = obj.geometry
    t = g.temperatures if g.temperatures is not None else (obj.material.temperature or 0.0)
    return (pack_wverts(g.positions, t, mesh_normals(obj), g.uvs, g.colors, g.velocities, line_id),
            g.indices.astype(np.uint32))


def _sprite_style(obj: Points) -> np.ndarray:
    """Style of a point draw (points.wgsl): colour, radiance code, sprite diameter (px), 3 unused."""
    m = obj.material
    return np.array([*m.color, RADIANCE_CODES[m.radiance], m.size_px, 0.0, 0.0, 0.0], np.float32)


def _line_style(obj: Lines) -> np.ndarray:
    """Style of a line draw (lines.wgsl): colour, radiance code, line width (px), 3 unused."""
    m = obj.material
    return np.array([*m.color, RADIANCE_CODES[m.radiance], m.width_px, 0.0, 0.0, 0.0], np.float32)


@dataclass(frozen=True)
class ObjectKind:
    """What one scene object class is to the passes: its draw kind, its scene.json name, its glTF
    primitive mode (0 points, 1 lines, 4 triangles), pack(obj, line_id) -> (wverts, uint32 primitives or
    None) and style(obj) -> float32 style of a point or line draw (None: a mesh, drawn with a Material)."""

    draw: DrawKind
    name: str
    gltf_mode: int
    pack: Callable
    style: Callable | None


#: scene object class -> ObjectKind: the one place that says how each kind is drawn and packed.
KINDS: dict[type, ObjectKind] = {
    Points: ObjectKind(DrawKind.POINT, "points", 0, _pack_points, _sprite_style),
    Lines: ObjectKind(DrawKind.LINE, "lines", 1, _pack_lines, _line_style),
    Mesh: ObjectKind(DrawKind.TRI, "mesh", 4, _pack_mesh, None),
}


def object_kind(obj) -> ObjectKind:
    """The ObjectKind of a scene object (its class or nearest registered base class); InputError naming
    the class for anything that is not a registered scene object."""
    for cls in type(obj).__mro__:
        kind = KINDS.get(cls)
        if kind is not None:
            return kind
    raise InputError(f"unknown scene object {type(obj).__name__} (known: "
                     f"{', '.join(c.__name__ for c in KINDS)})")

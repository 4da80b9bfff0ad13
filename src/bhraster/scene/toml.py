"""Scene files (TOML), the core schema of docs/conventions.md plus a few extra keys; see docs/scene-format.md for the whole schema.

    [camera]   position, look_at, up, fov_deg, width, height, velocity*, motion*, fall_from*, orbit_axis*,
               time*
    [render]   orders, subdivision_px, background, magnification, exposure*, tonemap*, auto_exposure*,
               bloom*
    [[points]] positions, temperature (one or one per point), size_px, color*, brightness*, radiance*
    [[lines]]  positions, segments, temperature, width_px, color*, radiance*
    [[mesh]]   file | shape* ("sphere"), translate, scale, texture, temperature, emissive,
               color*, ambient*, diffuse*, specular*, shininess*, subdivisions*, double_sided*, radiance*
    motion*    in [[points]], [[lines]], [[mesh]]: a world line {kind = "orbit" | "fall" | "linear" |
               "keyframes" | "rotation", ...}
    [[lights]]* direction, color, intensity            (* = extra keys, not in that core)
    [spacetime]* spin (the hole's χ = J/M², 0 … 0.998; 0 = Schwarzschild)

Mesh files (OBJ / PLY / STL / glTF / GLB) are read with trimesh; file and texture paths are relative
to the scene file. Every problem raises InputError with a one-line message naming it.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from ..errors import InputError
from .camera import Camera
from .hygiene import Cleaned, drop_unusable, outside_domain, report
from .geometry import Geometry, finite_array
from .objects import DirectionalLight, LineMaterial, Lines, Material, Mesh, Points, PointsMaterial, Scene

_KEYS = {
    "camera": {"position", "look_at", "up", "fov_deg", "width", "height", "velocity", "motion", "fall_from",
               "orbit_axis", "time"},
    "render": {"orders", "subdivision_px", "background", "magnification", "exposure", "tonemap", "auto_exposure",
               "bloom"},
    "points": {"positions", "temperature", "size_px", "color", "brightness", "motion", "radiance"},
    "lines": {"positions", "segments", "temperature", "width_px", "color", "motion", "radiance"},
    "mesh": {"file", "shape", "translate", "scale", "texture", "temperature", "emissive", "color", "ambient",
             "diffuse", "specular", "shininess", "subdivisions", "double_sided", "motion", "radiance"},
    "lights": {"direction", "color", "intensity"},
    "spacetime": {"spin"},
}
_TABLES = {"camera", "render", "spacetime"}
_ARRAYS = {"points", "lines", "mesh", "lights"}


def _check_keys(section: str, table, where: str):
    if not isinstance(table, dict):
        raise InputError(f"{where}: must be a TOML table")
    bad = sorted(set(table) - _KEYS[section])
    if bad:
        raise InputError(f"{where}: unknown key{'s' if len(bad) > 1 else ''} {', '.join(bad)} "
                         f"(allowed: {', '.join(sorted(_KEYS[section]))})")


def load_scene(path) -> tuple[Scene, Camera]:
    """Read a scene file; returns (Scene, Camera)."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InputError(f"scene file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot read scene file {path}: {e}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: invalid TOML: {e}") from None
    return scene_from_dict(doc, path.parent, str(path))


def scene_from_dict(doc: dict, base: Path, name: str = "scene") -> tuple[Scene, Camera]:
    """(Scene, Camera) of a parsed scene document; base: the folder that file paths are relative to;
    name: how messages name the document. Every value is checked after it is computed (finite, in
    range), so numpy's floating-point warnings on absurd input (|x| ~ 1e200 squared in a norm) are
    kept quiet while it is built."""
    with np.errstate(all="ignore"):
        return _scene_from_dict(doc, base, name)


def _scene_from_dict(doc: dict, base: Path, name: str) -> tuple[Scene, Camera]:
    bad = sorted(set(doc) - _TABLES - _ARRAYS)
    if bad:
        raise InputError(f"{name}: unknown section{'s' if len(bad) > 1 else ''} {', '.join(bad)}")
    cam_t = doc.get("camera", {})
    _check_keys("camera", cam_t, f"{name} [camera]")
    camera = _make(Camera, cam_t, f"{name} [camera]")
    rend = doc.get("render", {})
    _check_keys("render", rend, f"{name} [render]")
    from ..physics.kerr import check_spin  # (here: the physics package is not imported with the scene)

    space = doc.get("spacetime", {})
    _check_keys("spacetime", space, f"{name} [spacetime]")
    spin = _make(check_spin, {"chi": space.get("spin", 0.0), "what": "spacetime spin"}, f"{name} [spacetime]")
    scene = _make(Scene, dict(rend, spin=spin), f"{name} [render]")
    for section in ("points", "lines", "mesh", "lights"):
        items = doc.get(section, [])
        if not isinstance(items, list):
            raise InputError(f"{name}: {section} must be an array of tables ([[{section}]])")
        for i, t in enumerate(items):
            where = f"{name} [[{section}]] #{i + 1}"
            _check_keys(section, t, where)
            try:
                obj, cleaned = _build(section, t, base, where, spin)
            except InputError as e:
                raise InputError(f"{where}: {e}") from None
            except (TypeError, ValueError, ArithmeticError) as e:
                raise InputError(f"{where}: bad value ({_first_line(e)})") from None
            if section != "lights":
                label = f"{where} ({t['file']})" if "file" in t else where
                _report(label, section, obj, cleaned)
            if obj is not None:
                scene.add(obj)
    return scene, camera


def _report(where: str, section: str, obj, cleaned: Cleaned | None) -> None:
    """Warn (InputWarning, one line) about the object's dropped and out-of-domain vertices."""
    import warnings

    from ..errors import InputWarning

    outside = int(outside_domain(obj.geometry.positions).sum()) if obj is not None else 0
    if cleaned is None:
        cleaned = drop_unusable(np.zeros((0, 3)))
    text = report(where, cleaned, outside, section, moving=obj is not None and obj.motion is not None)
    if text:
        warnings.warn(text, InputWarning, stacklevel=3)


def _vertex_rows(value):
    """value as an (N, 3) float array, or None when it is not one (the object's own check names it)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return a if a.ndim == 2 and a.shape[1] == 3 else None


def _keep_per_vertex(t: dict, keys, keep: np.ndarray) -> dict:
    """t with the per-vertex lists under `keys` (those with one entry per vertex) cut to `keep`."""
    t = dict(t)
    for k in keys:
        if k in t and np.ndim(t[k]) == 1 and len(t[k]) == len(keep):
            t[k] = [x for x, ok in zip(t[k], keep) if ok]
    return t


def _first_line(e: Exception) -> str:
    lines = str(e).strip().splitlines()
    return lines[0] if lines else type(e).__name__


def _make(cls, kwargs: dict, where: str):
    """cls(**kwargs) with every problem as a one-line InputError naming `where`."""
    try:
        return cls(**kwargs)
    except InputError as e:
        raise InputError(f"{where}: {e}") from None
    except (TypeError, ValueError, ArithmeticError) as e:
        raise InputError(f"{where}: bad value ({_first_line(e)})") from None


def _build(section: str, t: dict, base: Path, where: str, spin: float = 0.0):
    """(object or None, Cleaned or None) of one [[points]], [[lines]], [[mesh]] or [[lights]] table;
    vertices that are not finite are dropped with their primitives (bhraster.scene.hygiene). spin: the
    scene's χ, the default spin of a rotating flow (whose velocities the ZAMO of that hole measures)."""
    if "motion" in t:  # a world line: {kind = "orbit" | "fall" | "linear", ...} (scene/motion.py)
        from .motion import worldline_from_dict

        m = t["motion"]
        if isinstance(m, dict) and m.get("kind") == "rotation" and "spin" not in m:
            m = dict(m, spin=spin)
        t = dict(t, motion=worldline_from_dict(m, "motion"))
    if section == "points":
        if "positions" not in t:
            raise InputError("missing key positions")
        pos = _vertex_rows(t["positions"])
        c = None
        if pos is not None:
            c = drop_unusable(pos)
            if c.n_dropped == c.n_vertices:
                return None, c
            if c.n_dropped:
                t = _keep_per_vertex(dict(t, positions=pos[c.keep_vertex]), ("temperature", "brightness"),
                                     c.keep_vertex)
        return _points(t), c
    if section == "lines":
        for k in ("positions", "segments"):
            if k not in t:
                raise InputError(f"missing key {k}")
        pos = _vertex_rows(t["positions"])
        try:
            seg = np.asarray(t["segments"])
        except (TypeError, ValueError):
            seg = None
        if pos is None or seg is None or seg.ndim != 2 or seg.dtype.kind not in "iu":
            return _lines(t), None
        c = drop_unusable(pos, seg)
        if c.n_dropped:
            t = _keep_per_vertex(dict(t, positions=pos[c.keep_vertex], segments=c.primitives), ("temperature",),
                                 c.keep_vertex)
        obj = _lines(t)
        return (obj if obj.n_primitives or not c.n_dropped else None), c
    if section == "lights":
        return DirectionalLight(**t), None
    return _mesh(t, base)


def _temperature_split(t: dict) -> tuple[dict, object]:
    """(material keywords, per-vertex temperatures or None) of a [[points]] or [[lines]] table: one
    temperature belongs to the material, a list of them to the geometry."""
    mat = {k: t[k] for k in ("color", "radiance") if k in t}
    temps = t.get("temperature")
    if temps is not None and np.ndim(temps) == 0:
        mat["temperature"], temps = temps, None
    return mat, temps


def _points(t: dict) -> Points:
    """The [[points]] table t as Points."""
    mat, temps = _temperature_split(t)
    if "size_px" in t:
        mat["size_px"] = t["size_px"]
    geometry = Geometry(t["positions"], temperatures=temps, brightness=t.get("brightness"))
    return Points(geometry, PointsMaterial(**mat), motion=t.get("motion"))


def _lines(t: dict) -> Lines:
    """The [[lines]] table t as Lines."""
    mat, temps = _temperature_split(t)
    if "width_px" in t:
        mat["width_px"] = t["width_px"]
    seg = finite_array(t["segments"], (2,), "segments", dtype=np.int64)
    pos = _vertex_rows(t["positions"])
    if pos is not None and seg.size and (seg.min() < 0 or seg.max() >= len(pos)):
        raise InputError(f"segments index a vertex outside 0..{len(pos) - 1}")
    return Lines(Geometry(t["positions"], seg, temperatures=temps), LineMaterial(**mat), motion=t.get("motion"))


def _mesh(t: dict, base: Path) -> tuple[Mesh | None, Cleaned]:
    """The [[mesh]] table t as a Mesh (None if nothing is left to draw) and its bad-vertex counts."""
    mat_kw = {k: t[k] for k in ("color", "ambient", "diffuse", "specular", "shininess", "emissive",
                                "double_sided", "radiance") if k in t}
    texture = _image(base / t["texture"]) if "texture" in t else None
    if "file" in t and "shape" in t:
        raise InputError("give either file or shape, not both")
    if "file" in t:
        pos, faces, normals, uvs, own_texture, in_file = _load_mesh_file(base / t["file"])
        if texture is None:
            texture = own_texture
    elif t.get("shape") == "sphere":
        n = int(t.get("subdivisions", 24))
        if not (4 <= n <= 512):
            raise InputError(f"subdivisions must be in 4..512, got {n}")
        s = Geometry.sphere(radius=1.0, n_lat=n, n_lon=2 * n)
        pos, faces, normals, uvs = s.positions, s.indices, s.normals, s.uvs
        in_file = None
    elif "shape" in t:
        raise InputError(f"unknown shape {t['shape']!r} (known: sphere)")
    else:
        raise InputError("missing key file (or shape)")
    if texture is not None and uvs is None:
        raise InputError("texture given but the mesh has no texture coordinates")
    scale = np.asarray(t.get("scale", 1.0), float)
    translate = np.asarray(t.get("translate", [0.0, 0.0, 0.0]), float)
    if scale.shape not in ((), (3,)) or not np.all(np.isfinite(scale)) or np.any(scale == 0):
        raise InputError("scale must be a non-zero number or 3 numbers")
    if translate.shape != (3,) or not np.all(np.isfinite(translate)):
        raise InputError("translate must be 3 finite numbers")
    with np.errstate(over="ignore", invalid="ignore"):
        pos = np.asarray(pos, float) * scale + translate
    c = drop_unusable(pos, faces)  # a large scale can carry vertices beyond float32
    if c.n_dropped:
        pos, faces = pos[c.keep_vertex], c.primitives
        normals = None if normals is None else np.asarray(normals)[c.keep_vertex]
        uvs = None if uvs is None else np.asarray(uvs)[c.keep_vertex]
    if in_file is not None:  # count against the file's own vertices and triangles
        c = Cleaned(c.keep_vertex, c.keep_prim, c.primitives, in_file.n_vertices, in_file.n_dropped + c.n_dropped,
                    in_file.n_prims, in_file.n_prims_dropped + c.n_prims_dropped)
    if normals is not None:
        # normals transform with 1/scale; scaled by min|scale| first, which keeps them finite
        normals = np.asarray(normals, float) * (np.min(np.abs(scale)) / scale)
        ln = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.where(ln > 0, normals / np.where(ln > 0, ln, 1), 0.0)
    temperature = t.get("temperature", None if texture is not None else 6500.0)
    material = Material(temperature=temperature, texture=texture, **mat_kw)
    if len(faces) == 0:  # every triangle used a dropped vertex
        return None, c
    return Mesh(Geometry(pos, faces, normals=normals, uvs=uvs), material, motion=t.get("motion")), c


def _image(path: Path) -> np.ndarray:
    from PIL import Image

    try:
        with Image.open(path) as im:
            return np.asarray(im.convert("RGBA"))
    except FileNotFoundError:
        raise InputError(f"texture file not found: {path}") from None
    except Exception as e:
        raise InputError(f"cannot read texture {path}: {e}") from None


def _load_mesh_file(path: Path):
    """(positions, faces, normals, uvs or None, texture image or None, Cleaned) of a mesh file via
    trimesh (Draco-compressed glTF through DracoPy). Vertices that are not finite are dropped with their
    triangles (bhraster.scene.hygiene; the Cleaned counts them); duplicate vertices are merged as trimesh
    does. Library warnings and log records are kept off the terminal: every problem is one InputError."""
    if not path.is_file():
        raise InputError(f"mesh file not found: {path}")
    import logging
    import warnings

    import trimesh

    log = logging.getLogger("trimesh")
    level = log.level
    log.setLevel(logging.CRITICAL)  # trimesh warns on stderr; the CLI promises one-line errors
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            m = trimesh.load(str(path), force="mesh", process=False)
            if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
                raise InputError(f"mesh file {path} has no triangles")
            cleaned = drop_unusable(np.asarray(m.vertices, float), np.asarray(m.faces, np.int64))
            if cleaned.n_dropped:
                m.update_faces(cleaned.keep_prim)
                m.remove_unreferenced_vertices()
            if len(m.faces) and np.abs(np.asarray(m.vertices)).max() <= _MERGE_LIMIT:
                m.merge_vertices()
            normals = np.asarray(m.vertex_normals, float) if len(m.faces) else np.zeros((0, 3))
    except InputError:
        raise
    except ModuleNotFoundError as e:
        raise InputError(f"cannot read mesh {path}: it needs the Python package {e.name}") from None
    except Exception as e:
        raise InputError(f"cannot read mesh {path}: {_first_line(e)}") from None
    finally:
        log.setLevel(level)
    pos = np.asarray(m.vertices, float)
    if len(pos) and np.ptp(pos, axis=0).max() == 0.0:
        import importlib.util

        if importlib.util.find_spec("DracoPy") is None and b"KHR_draco_mesh_compression" in path.read_bytes():
            raise InputError(f"cannot read mesh {path}: a Draco-compressed glTF needs the Python package DracoPy")
        raise InputError(f"mesh file {path} has all its vertices at one point")
    uvs, tex = None, None
    vis = getattr(m, "visual", None)
    if vis is not None and getattr(vis, "kind", None) == "texture" and getattr(vis, "uv", None) is not None:
        uv = np.asarray(vis.uv, float)
        if uv.shape == (len(pos), 2) and np.all(np.isfinite(uv)):
            uvs = uv.copy()
            uvs[:, 1] = 1.0 - uvs[:, 1]  # trimesh: v up from the bottom; textures: rows from the top
            img = getattr(vis.material, "baseColorTexture", None) or getattr(vis.material, "image", None)
            if img is not None:
                tex = np.asarray(img.convert("RGBA"))
    if not np.all(np.isfinite(normals)):
        normals = None
    return pos, np.asarray(m.faces, np.int64), normals, uvs, tex, cleaned


# trimesh merges vertices on a grid of 1e-8 held in int64: beyond |x| = 1e10 it would overflow and join
# distinct vertices, so such (far outside the valid radii) meshes keep their vertices as written
_MERGE_LIMIT = 1e10

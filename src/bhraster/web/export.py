"""Export for the web page: ray tables in a compact browser format, and scenes as glTF + PNG + JSON.

Tables (`export_tables`): per image order two files, ψ (n_v, n_φ, n_p) and aux (m_v, m_φ, m_p, 4), and
a manifest.json holding their grids, the TableMap uniform (the 20 float32 of OrderTable.map_uniform,
coordinate-map parameters included), the encoding and a sha256 per file. Encoding "u16" (default):
each channel c is stored as little-endian uint16 q with x = offset_c + q·scale_c, offset/scale chosen
from the channel's range (the tables hold smooth residuals with no NaN); "f32": the float32 arrays as
they are. The page decodes to float32 with exactly `decode()` below (float64 product, one rounding to
float32) and uploads the same r32float / rgba32float textures the Python renderer uses, so the shader
arithmetic is unchanged. The error u16 adds is measured at export time through tables/interp.py (the
numpy mirror of lookup.wgsl) and written into the manifest.

Scenes (`export_scene`): scene.glb (glTF 2.0; one glTF mesh per renderer chunk of each object: triangles,
lines or points with POSITION, NORMAL, TEXCOORD_0, COLOR_0 and the application attributes _TEMPERATURE
(kelvin, rest frame), _VELOCITY (3-velocity / c in the static frame, the disc's Doppler), _BRIGHTNESS),
textures/*.png (sRGB), blackbody.bin (the colour model's float32 (T_MIN..T_MAX, 4) table) and
scene.json (camera, orders, thresholds, background, exposure and tone-map settings, lights, materials,
sprite/line styles with each object's radiance mode and `radiance_codes`, the values the shaders read
for the modes: bhraster.colour.RADIANCE_CODES). The vertex attributes are exactly the WVert columns
the Python renderer uploads (bhraster.render.packing).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path

import numpy as np
from PIL import Image

from ..atomic import write_atomic
from ..colour import LUT_T_MAX, LUT_T_MIN, RADIANCE_CODES, blackbody_lut
from ..errors import InputError
from ..render.packing import DrawKind, chunks, object_kind
from ..render.projection import pack_world_lines, world_lines
from ..scene.objects import DirectionalLight
from .gltf import GlbWriter

TABLES_FORMAT = "bhraster-web-tables"
SCENE_FORMAT = "bhraster-web-scene"
VERSION = 1
ENCODINGS = ("u16", "f32")


# -- tables -----------------------------------------------------------------------------------------

def encode(a: np.ndarray, encoding: str) -> tuple[bytes, list, list]:
    """(payload, offset per channel, scale per channel) of a float32 array (..., C) or (...) ."""
    a = np.asarray(a, np.float32)
    chans = a.reshape(-1, 1) if a.ndim == 3 else a.reshape(-1, a.shape[-1])
    if not np.all(np.isfinite(chans)):
        raise InputError("the tables hold non-finite values; rebuild them (bhraster tables build --force)")
    if encoding == "f32":
        return chans.astype("<f4").tobytes(), [0.0] * chans.shape[1], [1.0] * chans.shape[1]
    lo = chans.min(axis=0).astype(np.float64)
    hi = chans.max(axis=0).astype(np.float64)
    scale = np.where(hi > lo, (hi - lo) / 65535.0, 1.0)
    q = np.clip(np.rint((chans - lo) / scale), 0, 65535).astype("<u2")
    return q.tobytes(), [float(x) for x in lo], [float(x) for x in scale]


def decode(payload: bytes, shape, offset, scale, encoding: str) -> np.ndarray:
    """float32 array of `shape` from a payload: what the page computes (Float32Array of offset + q·scale)."""
    if encoding == "f32":
        return np.frombuffer(payload, "<f4").reshape(shape).copy()
    c = len(offset)
    q = np.frombuffer(payload, "<u2").reshape(-1, c).astype(np.float64)
    return (np.asarray(offset) + q * np.asarray(scale)).astype(np.float32).reshape(shape)


def measure_added_error(ts, decoded: dict, n: int = 200_000, seed: int = 1) -> dict:
    """Largest difference, over n random (and stress) points of tables/report.py, between the lookup
    through the original float32 tables and through the decoded ones: ψ, γ in degrees, length
    relative. Both through tables/interp.py, i.e. the GPU's arithmetic."""
    from ..tables import OrderTable
    from ..tables.interp import lookup
    from ..tables.report import sample_points

    p, phi, v = sample_points(n, seed=seed)
    out = {}
    for k in ts.orders:
        t = ts[k]
        a = lookup(t, p, phi, v)
        b = lookup(OrderTable(t.spec, *decoded[k]), p, phi, v)
        ok = np.isfinite(a["psi"]) & np.isfinite(b["psi"])
        with np.errstate(invalid="ignore", divide="ignore"):
            rel = np.abs(b["length"][ok] - a["length"][ok]) / np.maximum(np.abs(a["length"][ok]), 1.0)
        out[str(k)] = {"psi_deg_max": float(np.degrees(np.max(np.abs(b["psi"][ok] - a["psi"][ok])))),
                       "gamma_deg_max": float(np.degrees(np.max(np.abs(b["gamma"][ok] - a["gamma"][ok])))),
                       "length_rel_max": float(np.max(rel)), "points": int(ok.sum())}
    return out


def export_tables(out_dir, size: str = "small", orders=(0, 1), encoding: str = "u16", measure: bool = True,
                  tables=None) -> dict:
    """Write the browser tables of `orders` (built or loaded with get_tables) into out_dir; returns the
    manifest. Each file is written atomically; manifest.json last, so a page never sees it before its
    files."""
    if encoding not in ENCODINGS:
        raise InputError(f"unknown table encoding {encoding!r} (known: {', '.join(ENCODINGS)})")
    from ..tables import get_tables

    ts = tables if tables is not None else get_tables(orders=tuple(orders), size=size)
    missing = [k for k in orders if k not in ts]
    if missing:
        raise InputError(f"the tables lack image order(s) {', '.join(map(str, missing))}")
    out = Path(out_dir)
    _make_dir(out)
    manifest = {"format": TABLES_FORMAT, "version": VERSION, "size": ts.spec.name, "key": ts.spec.key(),
                "encoding": encoding, "orders": []}
    decoded = {}
    total = 0
    for k in sorted(set(orders)):
        t = ts[k]
        entry = {"order": k, "map": [float(x) for x in np.frombuffer(t.map_uniform(), "<f4")]}
        arrays = []
        for name, arr in (("psi", t.psi), ("aux", t.aux)):
            payload, off, sc = encode(arr, encoding)
            fname = f"order{k}-{name}.{encoding}"
            _write(out / fname, payload)
            total += len(payload)
            d, h, w = arr.shape[:3]
            entry[name] = {"file": fname, "width": w, "height": h, "depth": d,
                           "channels": 1 if arr.ndim == 3 else arr.shape[3], "offset": off, "scale": sc,
                           "bytes": len(payload), "sha256": hashlib.sha256(payload).hexdigest()}
            arrays.append(decode(payload, arr.shape, off, sc, encoding))
        decoded[k] = arrays
        manifest["orders"].append(entry)
    manifest["bytes"] = total
    if measure:
        sub = type(ts)(ts.spec, {k: ts[k] for k in sorted(set(orders))}, ts.path, ts.meta)
        manifest["added_error"] = measure_added_error(sub, decoded)
    _write(out / "manifest.json", (json.dumps(manifest, indent=1) + "\n").encode())
    return manifest


def _make_dir(path: Path):
    try:
        path.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise InputError(f"{path} exists and is not a folder") from None
    except OSError as exc:
        raise InputError(f"cannot create the folder {path} ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK):
        raise InputError(f"cannot write into {path} (permission denied)")


def _write(path: Path, data: bytes) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, data)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}") from None


# -- scenes -----------------------------------------------------------------------------------------

def _png_bytes(image: np.ndarray) -> bytes:
    """PNG bytes of an (H, W, 3 or 4) uint8 image (RGB or RGBA)."""
    buf = io.BytesIO()
    mode = "RGBA" if image.shape[2] == 4 else "RGB"
    Image.fromarray(np.ascontiguousarray(image), mode).save(buf, format="PNG")
    return buf.getvalue()


def _attributes(wv: np.ndarray, draw: DrawKind) -> dict:
    """glTF attributes of packed WVerts (N, 20; render.packing): the columns the renderer uploads."""
    a = {"POSITION": wv[:, 0:3], "_TEMPERATURE": wv[:, 3]}
    if draw is DrawKind.TRI:
        a["NORMAL"] = wv[:, 4:7]
        a["TEXCOORD_0"] = wv[:, 8:10]
        a["COLOR_0"] = wv[:, 12:15]
    elif draw is DrawKind.POINT:
        a["_BRIGHTNESS"] = wv[:, 12]
    if np.any(wv[:, 16:19] != 0):
        a["_VELOCITY"] = wv[:, 16:19]
    if np.any(wv[:, 19] != 0):
        a["_WORLDLINE"] = wv[:, 19]  # 1-based index into scene.json "worldlines"
    return a


def scene_document(scene, camera, name: str) -> tuple[dict, GlbWriter, dict]:
    """(scene.json content, the glTF writer, {relative path: bytes} of textures) of a Scene + Camera.
    A scene around a spinning hole raises InputError: the page projects through Schwarzschild tables."""
    if scene.spin:
        raise InputError(f"the web page draws the non-spinning hole only and this scene has spin {scene.spin:g}; "
                         f"draw it with bhraster raytrace")
    g = GlbWriter()
    files = {}
    objects = []
    textures = {}
    objs = [o for o in scene.objects if o.n_primitives > 0]
    # moving objects: world lines by scene order, WVert.vel.w = line id, packed as the Frame
    # holds them (keyframed ones index a shared key pool)
    lines, line_ids = world_lines(objs)
    packed_lines, keys = pack_world_lines(lines)
    for i, obj in enumerate(objs):
        kind = object_kind(obj)
        wv, prims = kind.pack(obj, line_ids[i])
        material = None
        m = obj.material
        if kind.draw is DrawKind.POINT:
            desc = {"kind": kind.name, "color": list(m.color), "size_px": m.size_px, "radiance": m.radiance}
        elif kind.draw is DrawKind.LINE:
            desc = {"kind": kind.name, "color": list(m.color), "width_px": m.width_px, "radiance": m.radiance}
        else:
            tex_uri, tex_index = None, None
            if m.texture is not None:  # one PNG per distinct image
                key = id(m.texture)
                if key not in textures:
                    uri = f"textures/tex{len(textures)}.png"
                    files[uri] = _png_bytes(m.texture)
                    textures[key] = (uri, g.add_image_uri(uri))
                tex_uri, tex_index = textures[key]
            mat = {"color": list(m.color), "texture": tex_uri,
                   "blackbody": obj.black_body, "radiance": m.radiance,
                   "emissive": m.emissive, "ambient": m.ambient, "diffuse": m.diffuse, "specular": m.specular,
                   "shininess": m.shininess, "double_sided": m.double_sided}
            material = g.add_material(m.color, tex_index, m.double_sided, {"bhraster": mat})
            desc = {"kind": kind.name, "material": mat}
        desc["worldline"] = line_ids[i]
        desc["pieces"] = []
        desc["vertices"] = int(len(wv))
        desc["primitives"] = int(obj.n_primitives)
        for w, p in chunks(wv, prims):
            desc["pieces"].append(g.add_primitive(kind.gltf_mode, _attributes(w, kind.draw), p,
                                                  {"bhraster": {"object": i, "kind": desc["kind"]}}, material))
        objects.append(desc)
    lights = list(scene.lights) or [DirectionalLight()]
    doc = {
        "format": SCENE_FORMAT, "version": VERSION, "name": name,
        "camera": {"position": [float(x) for x in camera.position], "look_at": [float(x) for x in camera.look_at],
                   "up": [float(x) for x in camera.up], "fov_deg": camera.fov_deg,
                   "width": camera.width, "height": camera.height,
                   # moving viewer: static-frame 3-velocity β (units of c) and coordinate time
                   "velocity": [float(x) for x in camera.velocity],
                   "time": camera.time},
        "worldlines": packed_lines.tolist(),
        # per world line: a stationary flow (the picture does not change with t; projection.world_line_mode)
        "worldline_stationary": [bool(m.stationary) for m in lines],
        "keyframes": keys.tolist(),
        "render": {"orders": list(scene.orders), "subdivision_px": scene.subdivision_px,
                   "background": list(scene.background), "magnification": scene.magnification,
                   "exposure": scene.exposure, "tonemap": scene.tonemap, "auto_exposure": scene.auto_exposure,
                   "bloom": scene.bloom},
        "radiance_codes": dict(RADIANCE_CODES),
        "lights": [{"direction": [float(x) for x in li.direction], "color": [float(x) for x in li.color],
                    "intensity": li.intensity} for li in lights],
        "objects": objects,
        "glb": "scene.glb",
        "blackbody": {"file": "blackbody.bin", "t_min": LUT_T_MIN, "t_max": LUT_T_MAX},
    }
    return doc, g, files


def export_scene(scene, camera, out_dir, name: str = "scene") -> dict:
    """Write scene.glb, textures/*.png, blackbody.bin and scene.json (last) into out_dir; returns the
    scene.json document (with a sha256 per file)."""
    out = Path(out_dir)
    _make_dir(out)
    doc, g, files = scene_document(scene, camera, name)
    files["scene.glb"] = g.to_bytes()
    lut = np.ascontiguousarray(blackbody_lut(), "<f4")
    files["blackbody.bin"] = lut.tobytes()
    doc["blackbody"]["size"] = int(len(lut))
    doc["files"] = {}
    for rel, data in files.items():
        _write(out / rel, data)
        doc["files"][rel] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    _write(out / "scene.json", (json.dumps(doc, indent=1) + "\n").encode())
    return doc

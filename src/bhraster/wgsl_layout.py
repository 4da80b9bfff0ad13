"""Struct layouts, bindings and constants read from the WGSL sources: the shaders are the one
definition of every buffer layout, binding number and shared named constant; the host code (Python
here, web/src/wgsl_layout.ts and web/src/shaders.ts in the page, with the same rules) looks them up.

    lay = struct_layout("Frame", src)           # Layout: size, align, fields {name: Field(offset, …)}
    pack_struct(lay, src, eye=[…], t_obs=2.0)    # bytes, each field written as its declared scalar type
    binding("frame", src)                        # Binding(group, binding, space, name, type)
    layout_entries(src, ("info", "wverts"), visibility)    # wgpu bind-group layout entries
    bind_entries(src, {"info": buf, "lut": view})          # wgpu bind-group entries
    wgsl_const("WORLD_LINE_ORBIT", src)          # 1
    shader_const("project.wgsl", "WORLD_LINE_ORBIT")   # the same, from a shipped file

The module sits at the package's top level and imports nothing of it, so that any part of the package
(scene, tables, render) can read the shaders' definitions without import cycles.

Layout rules (WGSL §"Memory layout"): f32/u32/i32 (and atomics) 4 bytes, aligned 4; vec2 8/8, vec3
12/16, vec4 16/16; matCxR: C columns of vecR; array<T, N>: stride = size of T rounded up to its
alignment; a struct's fields at increasing offsets, each rounded up to its alignment, the size rounded up
to the struct's alignment (largest field alignment). The "uniform" rules add: array strides and
struct alignments rounded up to 16 (and, as the page computes them, a struct's size to 16).
Only the WGSL subset the package writes is parsed: `struct` bodies without nested braces, `//` comments.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

_PACKAGE = Path(__file__).parent
#: Where each shipped WGSL file lives: render/shaders/*.wgsl and the table lookup tables/lookup.wgsl.
_SHADER_DIRS = (_PACKAGE / "render" / "shaders", _PACKAGE / "tables")


class LayoutError(ValueError):
    """The WGSL declares no such struct / binding / constant, or a type this module cannot lay out."""


@dataclass(frozen=True)
class Field:
    """One field of a struct: byte offset, size (bytes) and the WGSL type as written (spaces removed)."""

    name: str
    offset: int
    size: int
    type: str


@dataclass(frozen=True)
class Layout:
    """Size and alignment (bytes) of a WGSL type; for a struct, its fields in declaration order."""

    size: int
    align: int
    fields: dict[str, Field] = field(default_factory=dict)

    def offset(self, name: str) -> int:
        """Byte offset of field `name` (LayoutError when the struct has none)."""
        return self.field(name).offset

    def field(self, name: str) -> Field:
        f = self.fields.get(name)
        if f is None:
            raise LayoutError(f"the struct has no field {name!r} (fields: {', '.join(self.fields)})")
        return f


_COMMENT = re.compile(r"//.*$", re.M)
_SCALAR = re.compile(r"^(f32|u32|i32|atomic<(u32|i32)>)$")
_VEC = re.compile(r"^vec([234])(<(f32|u32|i32)>|[fui])$")
_MAT = re.compile(r"^mat([234])x([234])(<f32>|f)$")
_ARRAY = re.compile(r"^array<(.+),(\d+)u?>$")
# A field "name: type" up to the next top-level comma (types nest <…<…>…> at most two deep).
_FIELD = re.compile(r"(\w+)\s*:\s*((?:[^,<]|<[^<>]*(?:<[^<>]*>[^<>]*)*>)+?)\s*(?:,|\Z)")
_BINDING = re.compile(r"@group\((\d+)\)\s*@binding\((\d+)\)\s*var(?:<([^>]*)>)?\s+(\w+)\s*:\s*([\w<>, ]+?)\s*;")
_CONST = re.compile(r"\bconst\s+(\w+)\s*(?::\s*(\w+)\s*)?=\s*([^;]+);")
_RULES = ("storage", "uniform")
_BUILTIN_TYPE = re.compile(r"(vec[234]|mat[234]x[234])[fui]?")


def strip_comments(src: str) -> str:
    """WGSL source without its `//` comments."""
    return _COMMENT.sub("", src)


def _round_up(k: int, n: int) -> int:
    return int(math.ceil(n / k)) * k


def type_layout(type_: str, src: str, rules: str = "storage") -> Layout:
    """Layout of WGSL type `type_` (scalar, vector, matrix, sized array or a struct declared in `src`) in
    the storage (default) or uniform address space."""
    if rules not in _RULES:
        raise LayoutError(f"layout rules must be one of {_RULES}, got {rules!r}")
    t = re.sub(r"\s+", "", type_)
    if _SCALAR.match(t):
        return Layout(4, 4)
    m = _VEC.match(t)
    if m:
        n = int(m.group(1))
        return Layout(4 * n, 8 if n == 2 else 16)
    m = _MAT.match(t)
    if m:
        cols, rows = int(m.group(1)), int(m.group(2))
        a = 8 if rows == 2 else 16
        return Layout(cols * a, a)
    m = _ARRAY.match(t)
    if m:
        e = type_layout(m.group(1), src, rules)
        stride = _round_up(16 if rules == "uniform" else e.align, _round_up(e.align, e.size))
        return Layout(stride * int(m.group(2)), _round_up(16, e.align) if rules == "uniform" else e.align)
    return struct_layout(t, src, rules)


def array_length(type_: str) -> int:
    """N of a sized array type `array<T, N>`."""
    m = _ARRAY.match(re.sub(r"\s+", "", type_))
    if m is None:
        raise LayoutError(f"{type_} is not a sized array")
    return int(m.group(2))


def _struct_body(name: str, src: str) -> str:
    m = re.search(r"struct\s+" + re.escape(name) + r"\s*\{([\s\S]*?)\}", src) if re.fullmatch(r"\w+", name) else None
    if m is None:
        raise LayoutError(f"the shaders declare no struct {name}")
    return strip_comments(m.group(1))


def struct_layout(name: str, src: str, rules: str = "storage") -> Layout:
    """Layout of `struct name` as first declared in WGSL source `src`, under the storage (default) or
    uniform address space's rules (module docstring); LayoutError for a type that is not host-shareable
    (bool, runtime-sized arrays) or unknown."""
    if rules not in _RULES:
        raise LayoutError(f"layout rules must be one of {_RULES}, got {rules!r}")
    offset, align = 0, 16 if rules == "uniform" else 4
    fields = {}
    for m in _FIELD.finditer(_struct_body(name, src)):
        lay = type_layout(m.group(2), src, rules)
        offset = _round_up(lay.align, offset)
        fields[m.group(1)] = Field(m.group(1), offset, lay.size, re.sub(r"\s+", "", m.group(2)))
        offset += lay.size
        align = max(align, lay.align)
    return Layout(_round_up(align, offset), _round_up(16, align) if rules == "uniform" else align, fields)


def struct_names(src: str) -> list[str]:
    """Names of the structs declared in `src`, in order (each once)."""
    return list(dict.fromkeys(re.findall(r"\bstruct\s+(\w+)\s*\{", strip_comments(src))))


_DTYPES = {"f32": np.float32, "u32": np.uint32, "i32": np.int32}


def scalar_type(type_: str, src: str) -> str:
    """'f32', 'u32' or 'i32': the scalar every component of WGSL type `type_` is made of (a struct's
    fields must all share one)."""
    t = re.sub(r"\s+", "", type_)
    found = set(re.findall(r"(?<![\w])(f32|u32|i32)(?![\w])", t))
    short = re.findall(r"\b(?:vec[234]|mat[234]x[234])([fui])\b", t)
    found |= {{"f": "f32", "u": "u32", "i": "i32"}[c] for c in short}
    for name in re.findall(r"(?<![\w])[A-Za-z_]\w*", t):  # struct names among the identifiers
        if name not in ("array", "atomic", "f32", "u32", "i32") and not _BUILTIN_TYPE.fullmatch(name):
            found |= {scalar_type(f.type, src) for f in struct_layout(name, src).fields.values()}
    if len(found) != 1:
        raise LayoutError(f"type {type_} is not made of one scalar type ({sorted(found) or 'none'})")
    return found.pop()


def pack_struct(layout: Layout, src: str, **values) -> bytes:
    """Bytes of a struct with `layout` (struct_layout of `src`), field `name` set to values[name] (a
    number or a sequence, flattened, at most the field's size) in the field's declared scalar type,
    little-endian; fields not given and padding are zero."""
    out = np.zeros(layout.size, np.uint8)
    for name, value in values.items():
        f = layout.field(name)
        dt = np.dtype(_DTYPES[scalar_type(f.type, src)]).newbyteorder("<")
        data = np.asarray(value).astype(dt).ravel()
        raw = data.view(np.uint8)
        if raw.size > f.size:
            raise LayoutError(f"{data.size} values do not fit field {name!r} ({f.type}, {f.size} bytes)")
        out[f.offset: f.offset + raw.size] = raw
    return out.tobytes()


def unpack_struct(layout: Layout, src: str, data: bytes, *names: str) -> dict:
    """Fields `names` of a struct with `layout` read from `data` (numpy arrays, scalars for 4-byte fields)."""
    buf = np.frombuffer(bytes(data), np.uint8)
    out = {}
    for name in names:
        f = layout.field(name)
        dt = np.dtype(_DTYPES[scalar_type(f.type, src)]).newbyteorder("<")
        v = buf[f.offset: f.offset + f.size].view(dt)
        out[name] = v[0].item() if f.size == 4 else v.copy()
    return out


@dataclass(frozen=True)
class Binding:
    """A resource declaration `@group(g) @binding(b) var<space> name: type;`."""

    group: int
    binding: int
    space: str  # '' (textures, samplers), 'uniform', 'storage,read', 'storage,read_write', 'storage'
    name: str
    type: str


def bindings(src: str) -> list[Binding]:
    """Every resource declaration of WGSL source `src`, in source order."""
    return [Binding(int(m.group(1)), int(m.group(2)), re.sub(r"\s+", "", m.group(3) or ""), m.group(4),
                    re.sub(r"\s+", "", m.group(5)))
            for m in _BINDING.finditer(strip_comments(src))]


def binding(name: str, src: str) -> Binding:
    """The declaration of resource variable `name` in `src` (LayoutError when absent or declared twice
    with different bindings)."""
    found = {(b.group, b.binding, b.space, b.type): b for b in bindings(src) if b.name == name}
    if len(found) != 1:
        raise LayoutError(f"the shaders declare {'no' if not found else 'conflicting'} resource {name!r}")
    return next(iter(found.values()))


def layout_entry(b: Binding, visibility: int) -> dict:
    """wgpu bind-group layout entry of a declaration: buffers (uniform, storage read / read_write),
    textures (1d/3d: unfilterable-float, read with textureLoad; 2d: float, sampled) and samplers."""
    if b.space == "uniform":
        return {"binding": b.binding, "visibility": visibility, "buffer": {"type": "uniform"}}
    if b.space.startswith("storage"):
        kind = "storage" if b.space.endswith("read_write") else "read-only-storage"
        return {"binding": b.binding, "visibility": visibility, "buffer": {"type": kind}}
    if b.type.startswith("texture_3d") or b.type.startswith("texture_1d"):
        return {"binding": b.binding, "visibility": visibility,
                "texture": {"sample_type": "unfilterable-float", "view_dimension": b.type[8:10]}}
    if b.type.startswith("texture_2d"):
        return {"binding": b.binding, "visibility": visibility, "texture": {"sample_type": "float"}}
    if b.type == "sampler":
        return {"binding": b.binding, "visibility": visibility, "sampler": {"type": "filtering"}}
    raise LayoutError(f"cannot make a bind-group layout entry for @group({b.group}) @binding({b.binding}) "
                      f"{b.space} {b.type}")


def layout_entries(src: str, names, visibility) -> list[dict]:
    """Bind-group layout entries of the resource variables `names` (one bind group) as `src` declares
    them, sorted by binding; visibility: a wgpu.ShaderStage mask, or a dict name -> mask."""
    decl = [binding(n, src) for n in names]
    if len({b.group for b in decl}) > 1:
        raise LayoutError(f"resources {', '.join(names)} are not in one bind group")
    vis = visibility if isinstance(visibility, dict) else {n: visibility for n in names}
    return sorted((layout_entry(b, vis[b.name]) for b in decl), key=lambda e: e["binding"])


def bind_entries(src: str, resources: dict) -> list[dict]:
    """Bind-group entries for resource variable name -> GPU buffer (bound whole), texture view or sampler,
    at the bindings `src` declares, sorted by binding."""
    out = []
    for name, res in resources.items():
        b = binding(name, src)
        if b.space:
            res = {"buffer": res, "offset": 0, "size": res.size}
        out.append({"binding": b.binding, "resource": res})
    return sorted(out, key=lambda e: e["binding"])


def wgsl_const(name: str, src: str):
    """Value of `const name[: type] = literal;` in `src`: int (i32/u32/abstract int, decimal or hex,
    suffix i/u), float (f32 or abstract float) or bool."""
    for m in _CONST.finditer(strip_comments(src)):
        if m.group(1) != name:
            continue
        text, typ = m.group(3).strip(), m.group(2)
        if text in ("true", "false"):
            return text == "true"
        lit = re.fullmatch(r"(0[xX][0-9a-fA-F]+|\d+)([iu]?)", text)
        if lit and typ != "f32":
            return int(lit.group(1), 0)
        try:
            return float(text.rstrip("f"))
        except ValueError:
            raise LayoutError(f"const {name} = {text} is not a literal") from None
    raise LayoutError(f"the shaders declare no const {name}")


@lru_cache(maxsize=None)
def shader_text(name: str) -> str:
    """Source of the shipped WGSL file `name` (e.g. 'project.wgsl', 'lookup.wgsl')."""
    for d in _SHADER_DIRS:
        if (d / name).is_file():
            return (d / name).read_text()
    raise LayoutError(f"the package ships no shader {name}")


def shader_const(file: str, name: str):
    """Value of the named constant declared in the shipped WGSL file `file` (wgsl_const)."""
    return wgsl_const(name, shader_text(file))

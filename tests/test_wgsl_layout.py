"""bhraster.wgsl_layout: struct layouts, bindings and constants read from the WGSL, checked against
the WGSL specification's layout rules (hand-computed offsets), against the page's own parser
(web/src/wgsl_layout.ts, run through Node.js) for every struct the package ships, and against a
reordered struct (negative control)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from bhraster.wgsl_layout import (LayoutError, bind_entries, binding, layout_entries, pack_struct, shader_text,
                                  struct_layout, struct_names, unpack_struct, wgsl_const)

WEB = Path(__file__).resolve().parents[1] / "web"
SHIPPED = ["project.wgsl", "subdivide_common.wgsl", "subdivide_edges.wgsl", "subdivide_lines.wgsl",
           "subdivide_triangles.wgsl", "subdivide_triangles0.wgsl", "triangle_indices.wgsl", "points.wgsl",
           "lines.wgsl", "mesh.wgsl", "shadow.wgsl", "blackbody.wgsl", "rays_flat.wgsl", "rays_table.wgsl",
           "project_vertices.wgsl", "lookup.wgsl"]

# WGSL §13.4 by hand: a f32 @0; b vec3 (align 16) @16; c vec2 (align 8) @32; d array<f32, 3> @40 (stride
# 4; uniform: stride 16, align 16 -> @48, 48 bytes); e mat3x3 (3 columns of vec3, align 16, 48 bytes).
SPEC = """struct S { a: f32, b: vec3<f32>, c: vec2<f32>, d: array<f32, 3>, e: mat3x3<f32>, };"""
SPEC_STORAGE = ({"a": 0, "b": 16, "c": 32, "d": 40, "e": 64}, 112, 16)
SPEC_UNIFORM = ({"a": 0, "b": 16, "c": 32, "d": 48, "e": 96}, 144, 16)


def _offsets(lay):
    return {n: f.offset for n, f in lay.fields.items()}


def test_layout_rules_match_the_wgsl_specification():
    for rules, (offsets, size, align) in (("storage", SPEC_STORAGE), ("uniform", SPEC_UNIFORM)):
        lay = struct_layout("S", SPEC, rules)
        assert (_offsets(lay), lay.size, lay.align) == (offsets, size, align), rules
    # the shipped structs the host fills: sizes the renderer's buffers take
    src = shader_text("project.wgsl")
    assert struct_layout("WVert", src).size == 5 * 16 and struct_layout("PVert", src).size == 4 * 16
    frame = struct_layout("Frame", src)
    assert frame.offset("subdivision_px") == 4 * 16 + 12  # after eye, right, up, fwd and a vec3
    assert frame.size == 9 * 16 + 8 * 32 + 64 * 16 + 16  # ... world lines, keyframes, shadow_rect


def test_reordered_fields_change_the_offsets():
    """Negative control: the layout follows the declaration, so swapping two fields moves them."""
    src = shader_text("project.wgsl")
    swapped = src.replace("  t_obs: f32,", "@@").replace("  orders_drawn: u32,", "  t_obs: f32,").replace(
        "@@", "  orders_drawn: u32,")
    assert swapped != src
    a, b = struct_layout("Frame", src), struct_layout("Frame", swapped)
    assert a.offset("t_obs") != b.offset("t_obs") and a.offset("orders_drawn") != b.offset("orders_drawn")
    assert (b.offset("t_obs"), b.offset("orders_drawn")) == (a.offset("orders_drawn"), a.offset("t_obs"))


def test_pack_by_name_writes_declared_types():
    src = shader_text("project.wgsl")
    frame = struct_layout("Frame", src)
    data = pack_struct(frame, src, subdivision_px=0.75, curved=1, orders_drawn=0b101, lines=np.ones((2, 8)))
    raw = np.frombuffer(data, np.uint8)
    assert len(data) == frame.size
    assert np.frombuffer(raw[76:80].tobytes(), "<f4")[0] == np.float32(0.75)
    assert np.frombuffer(raw[frame.offset("curved"):][:4].tobytes(), "<u4")[0] == 1  # u32, not 1.0f
    got = unpack_struct(frame, src, data, "orders_drawn", "t_obs", "lines")
    assert got["orders_drawn"] == 5 and got["t_obs"] == 0.0 and got["lines"][:16].sum() == 16
    with pytest.raises(LayoutError):
        pack_struct(frame, src, keys=np.zeros(65 * 4))  # larger than the field
    with pytest.raises(LayoutError):
        pack_struct(frame, src, no_such_field=1)


def test_bindings_and_constants_from_the_shaders():
    sub = shader_text("project.wgsl") + shader_text("subdivide_common.wgsl") + shader_text("subdivide_edges.wgsl")
    assert (binding("frame", sub).group, binding("frame", sub).binding) == (0, 0)
    assert binding("edge_mid", sub).binding == 9 and binding("edge_mid", sub).space == "storage,read_write"
    entries = layout_entries(sub, ("caps", "info", "counters"), 4)
    assert [e["binding"] for e in entries] == [0, 6, 7]
    assert [e["buffer"]["type"] for e in entries] == ["read-only-storage", "storage", "read-only-storage"]
    mesh = shader_text("mesh.wgsl")
    kinds = [list(e)[-1] for e in layout_entries(mesh, ("mat", "lut", "tex", "samp"), 1)]
    assert kinds == ["buffer", "texture", "texture", "sampler"]

    class Buf:
        size = 32

    buf = Buf()
    assert bind_entries(mesh, {"tris": buf}) == [{"binding": 2, "resource": {"buffer": buf, "offset": 0, "size": 32}}]
    with pytest.raises(LayoutError):
        binding("no_such_var", mesh)
    assert wgsl_const("WORLD_LINE_ROTATION", shader_text("project.wgsl")) == 5
    assert wgsl_const("NO_VERTEX", shader_text("subdivide_edges.wgsl")) == 0xFFFFFFFF
    assert wgsl_const("EDGE_BEND", shader_text("subdivide_common.wgsl")) == 0.25


def _python_layouts(sources: dict) -> dict:
    out = {}
    all_src = "\n".join(sources.values())
    for name in struct_names(all_src):
        for rules in ("uniform", "storage"):
            try:
                lay = struct_layout(name, all_src, rules)
                out[f"{name}/{rules}"] = {"size": lay.size, "align": lay.align, "fields": _offsets(lay)}
            except LayoutError:
                out[f"{name}/{rules}"] = "error"
    return out


_DRIVER = """
import { structLayout, structNames } from "%s";
import { readFileSync } from "node:fs";
const sources = JSON.parse(readFileSync(process.argv[2], "utf8"));
const all = Object.values(sources).join("\\n");
const out = {};
for (const name of structNames(all)) for (const rules of ["uniform", "storage"]) {
  try { const l = structLayout(name, all, rules); out[`${name}/${rules}`] = { size: l.size, align: l.align, fields: Object.fromEntries(l.fields) }; }
  catch { out[`${name}/${rules}`] = "error"; }
}
console.log(JSON.stringify(out));
"""


def _page_layouts(sources: dict, tmp_path: Path) -> dict:
    node = shutil.which("node")
    if node is None:
        pytest.skip("Node.js is not installed (setup.sh installs it with apt)")
    esbuild = WEB / "node_modules" / ".bin" / "esbuild"
    if not esbuild.exists():
        npm = shutil.which("npm")
        if npm is None:
            pytest.skip("npm is not installed (setup.sh installs it with apt)")
        subprocess.run([npm, "ci", "--no-audit", "--no-fund"], cwd=WEB, check=True, capture_output=True)
    module = tmp_path / "wgsl_layout.mjs"
    subprocess.run([str(esbuild), str(WEB / "src" / "wgsl_layout.ts"), "--format=esm", f"--outfile={module}"],
                   check=True, capture_output=True)
    driver = tmp_path / "driver.mjs"
    driver.write_text(_DRIVER % module.as_uri())
    (tmp_path / "sources.json").write_text(json.dumps(sources))
    res = subprocess.run([node, str(driver), str(tmp_path / "sources.json")], check=True, capture_output=True,
                         text=True, timeout=60)
    return json.loads(res.stdout)


def test_python_and_page_parsers_agree_on_every_shipped_struct(tmp_path):
    sources = {n: shader_text(n) for n in SHIPPED} | {"spec": SPEC.replace("struct S ", "struct SpecS ")}
    py = _python_layouts(sources)
    page = _page_layouts(sources, tmp_path)
    assert len(py) >= 2 * 18 and sum(v != "error" for v in py.values()) >= 2 * 15  # the structs were found
    assert py["Edge/storage"] == "error"  # (holds a bool: not host-shareable)
    assert page == py
    # negative control: the comparison sees one field moved
    swapped = dict(sources, **{"project.wgsl": sources["project.wgsl"].replace(
        "  curved: u32,           //", "  curvedX: u32,          //")})
    assert _python_layouts(swapped) != py


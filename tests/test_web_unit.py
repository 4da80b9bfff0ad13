"""Node unit tests of the web page's host logic (web/tests/unit/*.test.ts: frame packing, struct layouts,
the subdivision's bookkeeping, scene.json checks), run without a browser against golden JSON written
here from the Python side: struct Frame as projection.frame_uniform packs it for exported scenes,
subdivision.worst_case / unique_edges / boundary_flags, projection.dispatch_size and world_line_mode,
the layouts of the level loop's GPU side (subdivide_args.wgsl Plan, Report, Indirect; the frame
report's stride), and broken scene documents whose camera Python's Camera refuses too."""

from __future__ import annotations

import copy
import json
import shutil
import subprocess

import numpy as np
import pytest

from bhraster.errors import InputError
from bhraster.render.projection import dispatch_size, frame_uniform, world_line_mode, world_lines
from bhraster.render.subdivision import (COUNTERS, INDIRECT, KIND_LINE, KIND_TRI, PLAN, REPORT, REPORT_STRIDE,
                                         boundary_flags, unique_edges, worst_case)
from bhraster.scene import Camera
from bhraster.scene.builtin import BUILTIN
from bhraster.web.export import export_scene
from bhraster.web.serve import build_page, web_root

W, H = 160, 90
CULL_PX = 3.0
# (built-in scene, its world lines' pipeline variant): static, a stationary flow, a moving teapot
SCENES = (("default", False), ("disc", "flow"), ("teapot-fast", True))
# small meshes: a quad (one shared edge), a fan of three triangles about vertex 0, a lone triangle, and
# three triangles on one edge (no boundary there either: boundary = used by one triangle only)
MESHES = ([[0, 1, 2], [2, 1, 3]], [[0, 1, 2], [0, 2, 3], [0, 3, 4]], [[0, 1, 2], [3, 4, 5]],
          [[0, 1, 2], [1, 0, 3], [0, 1, 4], [5, 6, 7]])


def _camera(c: dict) -> Camera:
    return Camera(tuple(c["position"]), tuple(c["look_at"]), tuple(c["up"]), c["fov_deg"], c["width"], c["height"],
                  velocity=tuple(c["velocity"]), time=c["time"])


def _python_refuses(camera_doc: dict) -> bool:
    try:
        _camera(camera_doc)
    except InputError:
        return True
    return False


def _invalid(docs: dict) -> list[dict]:
    """Broken copies of the exported documents: (what, the field the page must name, the change)."""
    static, moving = docs["default"], docs["teapot-fast"]
    out = []

    def bad(name, doc, field, change):
        d = copy.deepcopy(doc)
        change(d)
        out.append({"name": name, "doc": d, "field": field})

    pos = static["camera"]["position"]
    bad("viewer inside r_min", static, "camera.position", lambda d: d["camera"].update(position=[0.5, 0.0, 0.0]))
    bad("viewer at the speed of light", static, "camera.velocity", lambda d: d["camera"].update(velocity=[0.6, 0.8, 0.0]))
    bad("field of view 180°", static, "camera.fov_deg", lambda d: d["camera"].update(fov_deg=180.0))
    bad("up along the view direction", static, "camera.up",
        lambda d: d["camera"].update(up=[a - p for a, p in zip(d["camera"]["look_at"], pos)]))
    bad("zero width", static, "camera.width", lambda d: d["camera"].update(width=0))
    bad("subdivision threshold 0", static, "render.subdivision_px", lambda d: d["render"].update(subdivision_px=0))
    bad("unknown object kind", static, "objects[0].kind", lambda d: d["objects"][0].update(kind="cube"))
    bad("zero light direction", static, "lights[0].direction", lambda d: d["lights"][0].update(direction=[0, 0, 0]))
    bad("blackbody range empty", static, "blackbody.t_max",
        lambda d: d["blackbody"].update(t_max=d["blackbody"]["t_min"]))
    bad("world line of 7 numbers", moving, "worldlines[0]", lambda d: d["worldlines"][0].pop())
    bad("world line index out of range", moving, "objects[0].worldline",
        lambda d: d["objects"][0].update(worldline=len(d["worldlines"]) + 1))
    return out


@pytest.fixture(scope="module")
def golden(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("web-unit")
    scenes, docs = [], {}
    for name, mode in SCENES:
        scene, camera = BUILTIN[name](W, H)
        doc = export_scene(scene, camera, tmp / name, name=name)
        assert json.loads((tmp / name / "scene.json").read_text()) == doc
        docs[name] = doc
        lines = world_lines([o for o in scene.objects if o.n_primitives > 0])[0]
        assert world_line_mode(lines) == mode, name
        for flat in (False, True):
            frame = frame_uniform(_camera(doc["camera"]), scene.subdivision_px, CULL_PX, flat, lines, scene.orders)
            scenes.append({"name": f"{name}{' flat' if flat else ''}", "doc": doc, "cull_px": CULL_PX, "flat": flat,
                           "frame": np.frombuffer(frame, "<f4").astype(float).tolist(), "worldline_mode": mode})
    meshes = []
    for faces in MESHES:
        edges, tri_edges = unique_edges(np.array(faces))
        meshes.append({"faces": faces, "edges": edges.tolist(), "tri_edges": tri_edges.tolist(),
                       "flags": boundary_flags(tri_edges, len(edges)).tolist()})
    invalid = _invalid(docs)
    camera_fields = {"camera.position", "camera.velocity", "camera.fov_deg", "camera.up", "camera.width"}
    for b in invalid:  # the page refuses what the package refuses
        if b["field"] in camera_fields:
            assert _python_refuses(b["doc"]["camera"]), b["name"]
    assert not _python_refuses(docs["default"]["camera"])  # (control: the exported camera itself is fine)
    def layout(s):
        return {"size": s.size, "offsets": {n: f.offset for n, f in s.fields.items()}}

    args = {"plan": layout(PLAN), "report": layout(REPORT), "indirect": layout(INDIRECT), "counters": layout(COUNTERS),
            "report_stride": REPORT_STRIDE, "kind_line": KIND_LINE, "kind_tri": KIND_TRI}
    g = {"counters": {"size": COUNTERS.size, "fields": list(COUNTERS.fields)}, "args": args,
         "frame_bytes": len(frame_uniform(_camera(docs["default"]["camera"]), 1.0, 1.0)),
         "worst_case": [{"kind": k, "level0": l0, "counts": list(worst_case(k, l0))}
                        for k in ("tri", "line", "point") for l0 in (True, False)],
         "dispatch": [{"n": n, "groups": list(dispatch_size(n))} for n in (0, 1, 64, 65, 65535 * 64, 65535 * 64 + 1,
                                                                           10**8)],
         "meshes": meshes, "scenes": scenes, "invalid": invalid}
    path = tmp / "golden.json"
    path.write_text(json.dumps(g))
    return path


def _node_ready() -> str | None:
    if shutil.which("node") is None or shutil.which("npm") is None:
        return "node and npm are not installed (apt-get install nodejs npm)"
    return None


@pytest.mark.skipif(_node_ready() is not None, reason=str(_node_ready()))
def test_page_host_logic_under_node(golden):
    root = web_root()
    build_page(root, log=lambda m: None, modules=True)  # npm ci when node_modules is missing or stale
    r = subprocess.run(["node", "tests/unit/run.mjs", str(golden)], cwd=root, capture_output=True, text=True,
                       timeout=300)
    summary = [x for x in r.stdout.splitlines() if x.startswith(("# tests", "# pass", "# fail"))]
    failed = [x for x in r.stdout.splitlines() if x.startswith("not ok")]
    assert r.returncode == 0, f"{failed[:8]}\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}"
    n_tests = int(summary[0].split()[-1])
    assert n_tests >= 30 and "# fail 0" in summary, summary

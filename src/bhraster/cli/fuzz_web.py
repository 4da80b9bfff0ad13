"""Fuzzing the web page's own scene and table loaders (web/src/scene.ts `loadScene`, web/src/tables.ts
`Tables.load`) from Python, without a browser.

The two modules are bundled with the esbuild that vite ships (web/node_modules) into one script run
by node: `fetch` serves the case's files from memory, `createImageBitmap` accepts PNG bytes only (as
a browser's decoder would refuse others), and `Tables` gets a stand-in GPUDevice that records the
textures it is asked for; web/src/shaders.ts (WGSL gathered by vite's import.meta.glob) is replaced
by a stub, the table loader needing only its bind-group layout and the scene loader project.wgsl
(the capacities of struct Frame's world-line and keyframe arrays). Cases go to one node process as JSON
lines, answers come back the same way.

Outcomes: `ok` (the loader resolved; checked here that every primitive indexes an existing vertex,
every packed vertex buffer has 20 float32 per vertex, and every table texture gets exactly
width·height·depth·channels texels), `error` (the loader threw the page's LoadError
(web/src/validate.ts), one line naming the file: what the page shows), `raw` (it threw anything
else — a JavaScript TypeError / RangeError / SyntaxError, a plain Error — or left a promise rejection
unhandled: a message the page did not write), `bad` (it resolved with inconsistent data). `raw` and `bad` are
failures of the contract. Only a source checkout with `npm ci` done in web/ can run this.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError

WEB = Path(__file__).resolve().parents[3] / "web"

HARNESS_JS = r"""
import { loadScene } from "@web/scene.ts";
import { Tables } from "@web/tables.ts";
import { LoadError } from "@web/validate.ts";
import * as readline from "node:readline";

globalThis.GPUShaderStage = { VERTEX: 1, FRAGMENT: 2, COMPUTE: 4 };
globalThis.GPUBufferUsage = { MAP_READ: 1, MAP_WRITE: 2, COPY_SRC: 4, COPY_DST: 8, INDEX: 16, VERTEX: 32,
                              UNIFORM: 64, STORAGE: 128, INDIRECT: 256, QUERY_RESOLVE: 512 };
globalThis.GPUTextureUsage = { COPY_SRC: 1, COPY_DST: 2, TEXTURE_BINDING: 4, STORAGE_BINDING: 8, RENDER_ATTACHMENT: 16 };
let files = {};
const seeds = {};
globalThis.fetch = async (url) => {
  const name = String(url).replace(/^mem\//, "");
  if (!(name in files)) return new Response(null, { status: 404 });
  return new Response(files[name]);
};
globalThis.createImageBitmap = async (blob) => {
  const b = new Uint8Array(await blob.arrayBuffer());
  const sig = [137, 80, 78, 71, 13, 10, 26, 10];
  if (b.length < 8 || sig.some((x, i) => b[i] !== x)) throw new Error("The source image could not be decoded.");
  return { width: 1, height: 1, close() {} };
};
function fakeDevice(textures) {
  return {
    limits: { maxTextureDimension3D: 2048 },
    createBindGroupLayout: () => ({}), createBindGroup: () => ({}), createBuffer: (d) => ({ size: d.size }),
    createTexture: (d) => ({ desc: d, createView: () => ({}) }),
    queue: { writeBuffer() {}, writeTexture(t, data, layout, size) { textures.push({ n: data.length, size: [...size], bpr: layout.bytesPerRow }); } },
  };
}
function check(loader, result, textures) {
  if (loader === "scene") {
    for (const o of result.objects) for (const p of o.pieces) {
      if (p.wverts.length !== 20 * p.nVerts) return `wverts ${p.wverts.length} for ${p.nVerts} vertices`;
      if (p.prims) {
        if (!Number.isInteger(p.nPrims) || p.prims.length !== 4 * p.nPrims) return `${p.nPrims} primitives in ${p.prims.length}`;
        const per = o.kind === "tri" ? 3 : 2;
        for (let t = 0; t < p.nPrims; t++) for (let j = 0; j < per; j++)
          if (p.prims[4 * t + j] >= p.nVerts) return `primitive ${t} indexes vertex ${p.prims[4 * t + j]} of ${p.nVerts}`;
      }
    }
    return null;
  }
  for (const t of textures) {
    const ch = t.bpr / (4 * t.size[0]);
    if (t.n !== t.size[0] * t.size[1] * t.size[2] * ch) return `texture ${t.size} x${ch} given ${t.n} texels`;
  }
  return null;
}
// a browser logs an unhandled rejection and goes on; node would exit. Counted: the case that caused
// it reports it (its answer waits one macrotask, after which node has emitted the event)
let unhandled = [];
process.on("unhandledRejection", (e) => { unhandled.push(String(e && e.message !== undefined ? e.message : e)); });
const rl = readline.createInterface({ input: process.stdin, crlfDelay: Infinity });
for await (const line of rl) {
  const c = JSON.parse(line);
  const given = Object.fromEntries(Object.entries(c.files).map(([k, v]) => [k, Buffer.from(v, "base64")]));
  if (c.seed) { seeds[c.seed] = given; continue; }  // the unmutated files of a loader, sent once
  files = { ...(seeds[c.loader] || {}), ...given };
  const textures = [];
  let out;
  try {
    const result = c.loader === "scene" ? await loadScene("mem/") : await new Tables(fakeDevice(textures)).load("mem/");
    const bad = check(c.loader, c.loader === "scene" ? result : null, textures);
    out = bad ? { outcome: "bad", message: bad } : { outcome: "ok" };
  } catch (e) {
    const name = e && e.constructor ? e.constructor.name : typeof e;
    out = { outcome: e instanceof LoadError ? "error" : "raw", name, message: String(e && e.message !== undefined ? e.message : e) };
  }
  if (out.outcome === "error" && /[\r\n]/.test(out.message)) out = { outcome: "raw", name: "LoadError on several lines", message: out.message };
  await new Promise((r) => setImmediate(r));
  if (unhandled.length) out = { outcome: "raw", name: "unhandled rejection", message: unhandled.join("; ") };
  unhandled = [];
  process.stdout.write(JSON.stringify({ id: c.id, ...out }) + "\n");
}
"""

BUILD_JS = r"""
const esbuild = require(process.argv[2] + "/node_modules/esbuild");
const path = require("path");
const fs = require("fs");
const project = fs.readFileSync(path.join(process.argv[2], "..", "src", "bhraster", "render", "shaders", "project.wgsl"), "utf8");
const web = process.argv[2];
esbuild.build({
  entryPoints: [process.argv[3]], bundle: true, platform: "node", format: "esm", outfile: process.argv[4],
  logLevel: "error", target: "node18",
  plugins: [{ name: "bhraster-web", setup(b) {
    b.onResolve({ filter: /^@web\// }, (a) => ({ path: path.join(web, "src", a.path.slice(5)) }));
    b.onResolve({ filter: /\/shaders$/ }, () => ({ path: "shaders-stub", namespace: "stub" }));
    b.onLoad({ filter: /.*/, namespace: "stub" }, () => ({ loader: "js",
      contents: "export const declaredEntries = () => []; export const shader = () => ''; export const SHADERS = {}; " +
                "export const PROJECT_WGSL = " + JSON.stringify(project) + ";" }));
  } }],
}).catch(() => process.exit(1));
"""


def available() -> str | None:
    """None when the page's loaders can run here, else why not (one line)."""
    import shutil

    if not (WEB / "src" / "scene.ts").is_file():
        return "the web page's sources (web/src) are not next to this package (not a source checkout)"
    if shutil.which("node") is None:
        return "node is not installed"
    if not (WEB / "node_modules" / "esbuild").is_dir():
        return "web/node_modules/esbuild is missing (run `npm ci` in web/)"
    return None


class WebLoaders:
    """The bundled page loaders in one node process; `run(cases)` -> one answer dict per case."""

    def __init__(self):
        why = available()
        if why:
            raise InputError(f"cannot fuzz the web page's loaders: {why}")
        self._tmp = tempfile.TemporaryDirectory(prefix="bhraster-fuzz-web-")
        tmp = Path(self._tmp.name)
        (tmp / "harness.mjs").write_text(HARNESS_JS)
        (tmp / "build.cjs").write_text(BUILD_JS)
        bundle = tmp / "bundle.mjs"
        p = subprocess.run(["node", str(tmp / "build.cjs"), str(WEB), str(tmp / "harness.mjs"), str(bundle)],
                           capture_output=True, text=True, timeout=120)
        if p.returncode != 0:
            raise InputError(f"cannot bundle the web page's loaders with esbuild: {p.stderr.strip().splitlines()[:1]}")
        self.bundle = bundle

    def run(self, cases: list[dict], seeds: dict | None = None, timeout: float = 600) -> list[dict]:
        """cases: {"loader": "scene" | "tables", "files": {name: bytes}}, the files given adding to (or
        replacing) those of seeds[loader] when seeds ({loader: {name: bytes}}) is given, which travel
        once; answers in the same order."""
        def enc(files):
            return {k: base64.b64encode(v).decode() for k, v in files.items()}

        head = "".join(json.dumps({"seed": k, "files": enc(v)}) + "\n" for k, v in (seeds or {}).items())
        lines = head + "".join(json.dumps({"id": i, "loader": c["loader"], "files": enc(c["files"])}) + "\n"
                               for i, c in enumerate(cases))
        p = subprocess.run(["node", str(self.bundle)], input=lines, capture_output=True, text=True, timeout=timeout,
                           env=dict(os.environ, NODE_OPTIONS="--max-old-space-size=2048"))
        answers = [json.loads(x) for x in p.stdout.splitlines() if x.startswith("{")]
        if p.returncode != 0 or len(answers) != len(cases):
            last = p.stderr.strip().splitlines()[-12:]
            raise RuntimeError(f"node harness stopped after {len(answers)} of {len(cases)} cases: {last}")
        return answers

    def close(self):
        self._tmp.cleanup()


# -- seeds: a real export of a small scene and of the small test tables -------------------------------

def web_seeds(work: Path) -> dict[str, dict[str, bytes]]:
    """{"scene": files of `export-scene` (a textured mesh, lines, points), "tables": files of
    `tables export --size test`} as {name: bytes}."""
    from ..scene.toml import load_scene
    from ..tables import get_tables
    from ..web.export import export_scene, export_tables
    from PIL import Image

    from .fuzz import SCENE_SEED, mesh_seeds

    (work / "m.obj").write_bytes(mesh_seeds()["obj"])
    Image.fromarray(np.full((8, 8, 3), 120, np.uint8)).save(work / "t.png")
    (work / "s.toml").write_bytes(SCENE_SEED)
    scene, camera = load_scene(work / "s.toml")
    export_scene(scene, camera, work / "scene", name="fuzz")
    export_tables(work / "tables", size="test", orders=(0, 1), measure=False,
                  tables=get_tables(orders=(0, 1), size="test", show_progress=False))
    out = {}
    for key in ("scene", "tables"):
        root = work / key
        out[key] = {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
    return out


def _index_file(loader: str) -> str:
    return "scene.json" if loader == "scene" else "manifest.json"


def web_case(seeds: dict, rng: np.random.Generator) -> dict:
    """One fuzzed set of page files: the JSON index mutated (3 in 5), or a payload file mutated either
    plainly (the checksum must catch it) or with its sha256 in the index updated (a well-formed but
    wrong file: the parsers themselves must cope). Only the changed files are returned: the others
    are the seeds' (WebLoaders.run(cases, seeds))."""
    from .fuzz import apply_ops, random_ops

    loader = "scene" if rng.random() < 0.5 else "tables"
    files = dict(seeds[loader])
    index = _index_file(loader)
    changed = {index}
    r = rng.random()
    if r < 0.6:
        files[index] = apply_ops(files[index], random_ops(rng))
    else:
        names = sorted(n for n in files if n != index)
        name = names[int(rng.integers(len(names)))]
        files[name] = apply_ops(files[name], random_ops(rng))
        changed.add(name)
        if r < 0.85:  # keep the checksums consistent
            doc = json.loads(files[index])
            digest = hashlib.sha256(files[name]).hexdigest()
            if loader == "scene" and name in doc.get("files", {}):
                doc["files"][name]["sha256"] = digest
            for o in doc.get("orders", []):
                for a in ("psi", "aux"):
                    if o[a]["file"] == name:
                        o[a]["sha256"] = digest
            files[index] = json.dumps(doc).encode()
    return {"loader": loader, "files": {k: files[k] for k in changed}}


def run_web(cases: int, rng: np.random.Generator, tally, progress=None, batch: int = 500) -> None:
    """`cases` fuzzed page inputs through the page's loaders into the tally (bhraster.cli.fuzz.Tally):
    `ok`/`error` count as such; `raw` and `bad` answers are failures."""
    with tempfile.TemporaryDirectory(prefix="bhraster-fuzz-web-seeds-") as tmp:
        seeds = web_seeds(Path(tmp))
    web = WebLoaders()
    try:
        base = web.run([{"loader": k, "files": seeds[k]} for k in ("scene", "tables")])
        if [a["outcome"] for a in base] != ["ok", "ok"]:
            raise RuntimeError(f"the page does not load the unmutated export: {base}")
        done = 0
        while done < cases:
            chunk = [web_case(seeds, rng) for _ in range(min(batch, cases - done))]
            for c, a in zip(chunk, web.run(chunk, seeds)):
                kind = f"{c['loader']}_{a['outcome']}" + (f"_{a.get('name')}" if a["outcome"] == "raw" else "")
                tally.kinds[kind] = tally.kinds.get(kind, 0) + 1
                if a["outcome"] in ("ok", "error"):
                    from .fuzz import Outcome

                    tally.add(Outcome(a["outcome"], a.get("message", "")))
                else:
                    tally.add(None, f"web {c['loader']}: {a['outcome']} {a.get('name', '')}: {a['message']}")
            done += len(chunk)
            if progress:
                progress(len(chunk))
    finally:
        web.close()

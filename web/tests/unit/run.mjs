// Runs the unit tests of the page's host logic (web/tests/unit/*.test.ts) under node, without a browser:
// each test file is bundled with the esbuild that vite ships, the page's WGSL gathered from
// src/bhraster as vite's import.meta.glob and "?raw" imports gather it (the same sources), and the
// WebGPU flag objects
// (GPUBufferUsage, …) defined as the WebGPU specification numbers them; then `node --test` runs them.
//
//   node tests/unit/run.mjs GOLDEN.json     (from web/; GOLDEN.json as tests/test_web_unit.py writes it)
//
// GOLDEN.json holds what the Python side computes for the same inputs (struct Frame bytes, worst-case
// counts, mesh edges and boundary flags, scene documents); the tests read it from BHRASTER_WEB_GOLDEN.
import { spawnSync } from "node:child_process";
import { mkdtempSync, readdirSync, readFileSync, rmSync, existsSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const web = path.resolve(here, "..", "..");
const golden = process.argv[2];
if (!golden || !existsSync(golden)) {
  console.error(`usage: node tests/unit/run.mjs GOLDEN.json (${golden ? `no file ${golden}` : "no golden file given"})`);
  process.exit(2);
}
const esbuild = (await import(path.join(web, "node_modules", "esbuild", "lib", "main.js"))).default;

// WebGPU's flag values (https://www.w3.org/TR/webgpu/): the page reads them at module load
const GPU_FLAGS = `
globalThis.GPUShaderStage = { VERTEX: 1, FRAGMENT: 2, COMPUTE: 4 };
globalThis.GPUBufferUsage = { MAP_READ: 1, MAP_WRITE: 2, COPY_SRC: 4, COPY_DST: 8, INDEX: 16, VERTEX: 32,
                              UNIFORM: 64, STORAGE: 128, INDIRECT: 256, QUERY_RESOLVE: 512 };
globalThis.GPUTextureUsage = { COPY_SRC: 1, COPY_DST: 2, TEXTURE_BINDING: 4, STORAGE_BINDING: 8, RENDER_ATTACHMENT: 16 };
globalThis.GPUMapMode = { READ: 1, WRITE: 2 };
`;

// import.meta.glob(pattern, { query: "?raw", import: "default", eager: true }) as vite expands it: an
// object from each matching path (as written, relative to the importing file) to the file's text
function expandGlobs(source, file) {
  return source.replace(/import\.meta\.glob\(\s*"([^"]+)"\s*,\s*\{[^}]*\}\s*\)/g, (_, pattern) => {
    const dir = path.posix.dirname(pattern), base = path.posix.basename(pattern);
    const re = new RegExp(`^${base.replace(/[.+^${}()|[\]\\]/g, "\\$&").replace(/\*/g, "[^/]*")}$`);
    const abs = path.resolve(path.dirname(file), dir);
    const out = {};
    for (const name of readdirSync(abs).sort()) if (re.test(name)) out[`${dir}/${name}`] = readFileSync(path.join(abs, name), "utf8");
    return JSON.stringify(out);
  });
}

const out = mkdtempSync(path.join(tmpdir(), "bhraster-web-unit-"));
try {
  const tests = readdirSync(here).filter((f) => f.endsWith(".test.ts")).sort();
  await esbuild.build({
    entryPoints: tests.map((f) => path.join(here, f)), bundle: true, platform: "node", format: "esm",
    outdir: out, outExtension: { ".js": ".mjs" }, target: "node20", logLevel: "error", banner: { js: GPU_FLAGS },
    plugins: [{ name: "vite-raw-and-glob", setup(b) {
      b.onResolve({ filter: /\?raw$/ }, (a) => ({ path: path.resolve(a.resolveDir, a.path.slice(0, -4)), namespace: "raw" }));
      b.onLoad({ filter: /.*/, namespace: "raw" }, (a) => ({ loader: "text", contents: readFileSync(a.path, "utf8") }));
      b.onLoad({ filter: /[\\/]web[\\/]src[\\/].*\.ts$/ }, (a) => ({ loader: "ts", contents: expandGlobs(readFileSync(a.path, "utf8"), a.path) }));
    } }],
  });
  const bundles = readdirSync(out).filter((f) => f.endsWith(".mjs")).sort().map((f) => path.join(out, f));
  const r = spawnSync(process.execPath, ["--test", ...bundles], { stdio: "inherit",
    env: { ...process.env, BHRASTER_WEB_GOLDEN: path.resolve(golden) } });
  process.exitCode = r.status ?? 1;
} finally {
  rmSync(out, { recursive: true, force: true });
}

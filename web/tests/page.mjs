// Drive the page in headless Debian Chromium (playwright-core, no downloaded browser) and report what
// it shows: node tests/page.mjs URL [--screenshot OUT.png] [--linear OUT.json] [--no-webgpu]
// [--no-gpu-api] [--bench N] [--bench-opts JSON] [--count-gpu] [--drag DX,DY] [--wait MS] [--min-frames N]
// [--timeout MS]. Prints one JSON line: {state, error, message, frames, stats, elapsed_ms, console}.
// Chromium's flags select WebGPU on SwiftShader (docs/web.md); with WebGPU disabled the page must say so.
// --bench-opts: the options of the page's bench (main.ts BenchOptions, e.g. '{"still":true,"fresh":true}');
// --count-gpu: before the page loads, wrap GPUQueue.submit / onSubmittedWorkDone and GPUBuffer.mapAsync
// to count the page's calls (window.bhrasterGpuCalls; the bench reports them per frame).
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : dflt; };
const noWebgpu = args.includes("--no-webgpu");
const timeout = Number(opt("--timeout", "240000")); // per wait: generous, so that only a hang fails on a slow machine
const exe = process.env.CHROMIUM || "/usr/bin/chromium";
const profile = mkdtempSync(join(tmpdir(), "bhraster-chromium-"));
const flags = ["--headless=new", "--no-sandbox", "--disable-background-networking", "--disable-component-update",
  "--disable-sync", "--no-first-run", "--remote-debugging-pipe", `--user-data-dir=${profile}`, "--disable-gpu-sandbox"];
if (noWebgpu) flags.push("--disable-features=WebGPU", "--disable-webgpu");
// Vulkan SwiftShader: without it, presenting a WebGPU canvas crashes the GPU process of headless
// Chromium 156 (no shared-image backing for the swap chain; "A valid external Instance reference no
// longer exists").
else flags.push("--enable-unsafe-webgpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                "--enable-features=Vulkan", "--use-vulkan=swiftshader");

const logs = [];
let browser;
try {
  browser = await chromium.launch({ executablePath: exe, ignoreDefaultArgs: true, args: flags, timeout: 120000 });
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 }, deviceScaleFactor: 1 });
  page.on("console", (m) => logs.push(`${m.type()}: ${m.text()}`));
  // --no-gpu-api: a browser without WebGPU at all (navigator.gpu undefined)
  if (args.includes("--no-gpu-api")) await page.addInitScript(() => { delete Navigator.prototype.gpu; });
  // --count-gpu: submits, onSubmittedWorkDone calls, mapAsync calls and completed mappings (a mapping that
  // completes while a frame runs is one the frame waited for: a steady frame runs without yielding)
  if (args.includes("--count-gpu")) await page.addInitScript(() => {
    if (typeof GPUQueue === "undefined" || typeof GPUBuffer === "undefined") return;
    const calls = { submits: 0, maps: 0, settled: 0, workDone: 0 };
    window.bhrasterGpuCalls = calls;
    const q = GPUQueue.prototype, b = GPUBuffer.prototype;
    const submit = q.submit, workDone = q.onSubmittedWorkDone, mapAsync = b.mapAsync;
    q.submit = function (...a) { calls.submits++; return submit.apply(this, a); };
    q.onSubmittedWorkDone = function (...a) { calls.workDone++; return workDone.apply(this, a); };
    b.mapAsync = function (...a) {
      calls.maps++;
      const p = mapAsync.apply(this, a);
      p.then(() => { calls.settled++; }, () => { calls.settled++; });
      return p;
    };
  });
  page.on("pageerror", (e) => logs.push(`pageerror: ${e.message}`));
  const t0 = Date.now();  // elapsed_ms: wall-clock time since the page was asked for
  await page.goto(url, { timeout });
  await page.waitForFunction(() => document.body.dataset.state === "ready" || document.body.dataset.state === "error",
    null, { timeout });
  const collect = () => page.evaluate(() => {
    const b = window.bhraster || {};
    const m = document.getElementById("message");
    return { state: b.state, error: b.error ?? null, errors: b.errors ?? [], frames: b.frames, stats: b.stats ?? null,
             message: m && !m.hidden ? m.textContent : null,
             frame: b.packFrame && b.camera ? b.packFrame(b.camera) : null, camera: b.camera ?? null,
             binding: b.binding ?? null, elapsed_ms: 0 };
  }).then((info) => ({ ...info, elapsed_ms: Date.now() - t0 }));
  let info = await collect();
  // --drag DX,DY: drag the mouse over the canvas by (DX, DY) pixels (orbit controls), then report the
  // next frame; --wait MS: let the page run (e.g. play=1) for MS more milliseconds, then report again
  const drag = opt("--drag");
  if (drag && info.state === "ready") {
    const [dx, dy] = drag.split(",").map(Number);
    const box = await page.locator("#canvas").boundingBox();
    const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
    const before = info.frames;
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x + dx, y + dy, { steps: 8 });
    await page.mouse.up();
    await page.waitForFunction((n) => window.bhraster.frames > n && window.bhraster.idle, before, { timeout });
    info = await collect();
  }
  const wait = Number(opt("--wait", "0"));
  if (wait > 0 && info.state === "ready") { await page.waitForTimeout(wait); info = await collect(); }
  // --min-frames N: then wait (up to --timeout) until the page has drawn N frames, however slow the machine
  const minFrames = Number(opt("--min-frames", "0"));
  if (minFrames > 0 && info.state === "ready") {
    await page.waitForFunction((n) => window.bhraster.frames >= n, minFrames, { timeout });
    info = await collect();
  }
  const nb = Number(opt("--bench", "0"));
  const benchOpts = JSON.parse(opt("--bench-opts", "{}"));
  if (nb > 0 && info.state === "ready") info.bench = await page.evaluate(([n, o]) => window.bhraster.bench(n, o), [nb, benchOpts]);
  const shot = opt("--screenshot");
  if (shot && info.state === "ready") await page.locator("#canvas").screenshot({ path: shot });
  const lin = opt("--linear");
  if (lin && info.state === "ready") writeFileSync(lin, JSON.stringify(await page.evaluate(() => window.bhraster.readLinear())));
  console.log(JSON.stringify({ ...info, console: logs }));
} catch (e) {
  console.log(JSON.stringify({ state: "driver-error", error: String(e.message || e), console: logs }));
  process.exitCode = 1;
} finally {
  await browser?.close();
  rmSync(profile, { recursive: true, force: true });
}

// bhraster web page: loads exported ray tables and a scene, renders them with the project's WGSL
// passes (projection, adaptive subdivision, raster) on WebGPU, with orbit controls, a field-of-view
// slider, image-order toggles and an fps counter. URL parameters: data (folder with tables/ and
// scenes/, default ./data/), tables, scene (name, default "default"), width & height (fixed canvas
// size in pixels), orders (e.g. 0,1), fov (degrees), flat=1 (straight rays), bind=auto|uniform|storage
// (how the small parameter structs are bound, shaders.ts; auto: AUTO_BIND below), t=T (camera time of
// moving objects, a/c), rate=R (a/c per second while playing), play=1.
import { Orbit } from "./controls";
import { packFrame, type CameraDesc } from "./frame";
import { Renderer, type FrameStats, worldLineMode } from "./renderer";
import { loadScene, type LoadedScene } from "./scene";
import { type BindMode, setBindMode, storageBuffersNeeded, uniformSafe } from "./shaders";
import { Tables } from "./tables";
import { LoadError } from "./validate";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const params = new URLSearchParams(location.search);
const dataUrl = (params.get("data") ?? "./data/").replace(/\/?$/, "/");
const tablesUrl = params.get("tables") ?? dataUrl + "tables/";
const fixedW = Number(params.get("width") ?? 0), fixedH = Number(params.get("height") ?? 0);
const bindParam = params.get("bind") ?? "auto";

interface PageApi {
  state: "loading" | "ready" | "error"; frames: number; error?: string; errors?: string[]; stats?: FrameStats;
  readLinear?: () => Promise<{ width: number; height: number; data: number[] }>;
  packFrame?: (cam: CameraDesc) => number[];
  camera?: CameraDesc; // the camera of the last frame
  readPverts?: (job: number, count: number) => Promise<number[]>;
  bench?: (frames: number, opts?: BenchOptions) => Promise<BenchResult>;
  /** Optional features the device was created with (timestamp-query where the adapter has it). */
  features?: string[];
  /** How the parameter structs are bound, the storage buffers per stage that needs, the limits asked for
   * and the device's storage-buffer limit. */
  idle?: boolean;
  binding?: { mode: BindMode; storageBuffersPerStage: number; requiredLimits: Record<string, number>; deviceLimit: number };
}
/** api.bench's options: still — the same camera every frame (else the view turns a little each frame);
 * fov — the field of view (degrees) of frame i: fov[min(i, length − 1)] (else the slider's); fresh —
 * drop the GPU copies of the scene first, so that the first frame is paced (new objects); compare —
 * read the picture after each frame and compare it with the frame before's; pipelined — then also
 * `frames` frames submitted back to back, waited for once at the end (throughput). */
interface BenchOptions { still?: boolean; fov?: number[]; fresh?: boolean; compare?: boolean; pipelined?: boolean }
/** Per frame of api.bench: ms = the whole frame (render() and then the GPU until it is idle: the
 * bench's own wait, outside the frame), render_ms = render() alone, whether it was paced; where a test
 * counts the page's GPU calls (window.bhrasterGpuCalls, web/tests/page.mjs --count-gpu) the calls
 * made inside render(): queue submits, buffer mapAsync calls, mappings that completed while the frame
 * ran (readbacks the frame waited for) and onSubmittedWorkDone calls; with compare (from the second
 * frame on), how many linear values differ from the frame before's picture and by how much at most. */
interface BenchFrame {
  ms: number; render_ms: number; paced: boolean;
  submits?: number; maps?: number; settled?: number; work_done?: number; diff?: { values: number; max: number };
}
interface BenchResult { median_ms: number; fps: number; stats: FrameStats; frames: BenchFrame[]; pipelined_ms?: number }
/** The counters web/tests/page.mjs --count-gpu installs (wrapping GPUQueue.submit / onSubmittedWorkDone
 * and GPUBuffer.mapAsync before the page loads). */
interface GpuCalls { submits: number; maps: number; settled: number; workDone: number }

/** Binding of the parameter structs unless the URL says: "uniform" runs within the default limits on
 * every device (measured on SwiftShader: as fast as "storage", docs/web.md). */
const AUTO_BIND: BindMode = "uniform";
/** Half-width of the time slider round the exported camera time (a/c): teapot-fast's pass behind the
 * hole (seen from t ≈ 20 to 80), two of orbit-ship's 58 a/c orbits. */
const TIME_SPAN = 60;
const api: PageApi = { state: "loading", frames: 0 };
(window as unknown as { bhraster: PageApi }).bhraster = api;

function fail(msg: string) {
  (api.errors ??= []).push(msg);
  if (api.state === "error") return; // keep the first message
  const m = $("message");
  m.textContent = msg;
  m.hidden = false;
  api.state = "error";
  api.error = msg;
  document.body.dataset.state = "error";
}

function status(msg: string) { $("stats").textContent = msg; }

async function gpuDevice(): Promise<GPUDevice | null> {
  if (!("gpu" in navigator) || !navigator.gpu) {
    fail("This page needs WebGPU, which this browser does not offer (navigator.gpu is missing). " +
      "Use a recent Chrome, Edge or Safari (or Firefox with WebGPU enabled), on a secure origin (https or localhost).");
    return null;
  }
  let adapter: GPUAdapter | null = null;
  try { adapter = await navigator.gpu.requestAdapter(); } catch (e) { /* reported below */ }
  if (!adapter) {
    fail("WebGPU is present but no GPU adapter is available (requestAdapter returned none). " +
      "The GPU may be blocked or unsupported; try another browser or enable hardware acceleration.");
    return null;
  }
  try {
    // default limits; the optional feature timestamp-query where the adapter has it (GPU time per stage).
    // The package's shaders bind Frame, TableMap, PassInfo and Caps as read-only storage (10 storage
    // buffers per stage in the subdivision); bound as uniforms the page needs at most 6, within the
    // default 8.
    if (bindParam !== "auto" && bindParam !== "uniform" && bindParam !== "storage") {
      fail(`URL parameter bind=${bindParam}: use auto, uniform or storage.`);
      return null;
    }
    const mode: BindMode = bindParam === "auto" ? AUTO_BIND : bindParam;
    setBindMode(mode);
    if (mode === "uniform") uniformSafe(adapter.limits.maxUniformBufferBindingSize);
    const need = storageBuffersNeeded();
    const requiredLimits: Record<string, number> = {};
    if (need > 8) { // (storage mode only) more than the default: asked for when the adapter has it
      if (adapter.limits.maxStorageBuffersPerShaderStage < need) {
        fail(`This GPU offers ${adapter.limits.maxStorageBuffersPerShaderStage} storage buffers per shader stage; with bind=storage the renderer's shaders need ${need} (use bind=uniform).`);
        return null;
      }
      requiredLimits.maxStorageBuffersPerShaderStage = need;
    }
    const requiredFeatures: GPUFeatureName[] = adapter.features.has("timestamp-query") ? ["timestamp-query"] : [];
    const device = await adapter.requestDevice({ label: "bhraster", requiredLimits, requiredFeatures });
    api.features = [...requiredFeatures];
    (window as unknown as { bhrasterAdapter: GPUAdapter }).bhrasterAdapter = adapter; // keep the adapter alive
    api.binding = { mode, storageBuffersPerStage: need, requiredLimits, deviceLimit: device.limits.maxStorageBuffersPerShaderStage };
    device.lost.then((info) => { if (info.reason !== "destroyed") fail(`The WebGPU device was lost: ${info.message || info.reason}`); });
    device.addEventListener("uncapturederror", (ev) => fail(`WebGPU error: ${(ev as GPUUncapturedErrorEvent).error.message}`));
    return device;
  } catch (e) {
    fail(`WebGPU device creation failed: ${(e as Error).message ?? e}`);
    return null;
  }
}

async function main() {
  const device = await gpuDevice();
  if (!device) return;
  const canvas = $<HTMLCanvasElement>("canvas");
  const ctx = canvas.getContext("webgpu");
  if (!ctx) { fail("This browser could not create a WebGPU canvas context."); return; }
  const format = navigator.gpu.getPreferredCanvasFormat();
  ctx.configure({ device, format, alphaMode: "opaque" });

  const tables = new Tables(device);
  const sceneName = params.get("scene") ?? "default";
  status("loading…");
  let scene: LoadedScene;
  [scene] = await Promise.all([loadScene(`${dataUrl}scenes/${sceneName}/`, status), tables.load(tablesUrl, status)]);
  const bb = scene.doc.blackbody;
  const renderer = new Renderer(device, tables, scene.lut, bb.t_min, bb.t_max, format);
  api.packFrame = (cam) => Array.from(packFrame(cam, scene.doc.render.subdivision_px, renderer.cullPx, renderer.flat, scene.doc.worldlines ?? [], scene.doc.keyframes ?? [], renderer.lastOrders));
  api.readPverts = async (job, count) => Array.from(await renderer.readPverts(job, count));
  api.readLinear = async () => { const r = await renderer.readLinear(); return { width: r.width, height: r.height, data: Array.from(r.data) }; };

  // scene list (optional index written by `bhraster serve`)
  const select = $<HTMLSelectElement>("scene");
  let names = [sceneName];
  try {
    const res = await fetch(`${dataUrl}scenes/index.json`);
    const list = res.ok ? (await res.json()).scenes : null;
    if (Array.isArray(list) && list.every((n) => typeof n === "string")) names = list;
  } catch { /* no index (or not a list of names): just this scene */ }
  if (!names.includes(sceneName)) names.unshift(sceneName);
  for (const n of names) select.add(new Option(n, n, n === sceneName, n === sceneName));
  select.addEventListener("change", () => { params.set("scene", select.value); location.search = params.toString(); });

  // field of view
  const fov = $<HTMLInputElement>("fov");
  fov.value = String(Number(params.get("fov") ?? scene.doc.camera.fov_deg));
  const fovLabel = () => { $("fov-value").textContent = Number(fov.value).toFixed(0); };
  fovLabel();

  // image orders: those of the tables; on by default those the scene asks for
  const want = params.get("orders")?.split(",").map(Number) ?? scene.doc.render.orders;
  const orderBoxes: [number, HTMLInputElement][] = [];
  for (const k of tables.orders) {
    const label = document.createElement("label");
    const box = document.createElement("input");
    box.type = "checkbox"; box.checked = want.includes(k); box.id = `order-${k}`;
    label.append(box, ` ${k}`);
    $("orders").append(" ", label);
    orderBoxes.push([k, box]);
  }
  const flat = $<HTMLInputElement>("flat");
  flat.checked = params.get("flat") === "1";
  // flat space: straight rays, one image (order 0), no tables needed
  const orders = () => (flat.checked ? [0] : orderBoxes.filter(([, b]) => b.checked).map(([k]) => k));
  if (!orders().length) { fail(`The scene asks for image orders ${want.join(", ")} but the tables hold ${tables.orders.join(", ")}.`); return; }

  let dirty = true;
  const touch = () => { dirty = true; };
  const orbit = new Orbit(scene.doc.camera, canvas, touch);
  fov.addEventListener("input", () => { fovLabel(); touch(); });
  for (const [, b] of orderBoxes) b.addEventListener("change", touch);
  const flatChanged = () => { for (const [, b] of orderBoxes) b.disabled = flat.checked; };
  flatChanged();
  flat.addEventListener("change", () => { flatChanged(); touch(); });
  const wire = $<HTMLInputElement>("wire");
  if (!renderer.hasWireframe) wire.parentElement!.hidden = true;
  wire.addEventListener("change", () => { renderer.wireframe = wire.checked; touch(); });
  const spin = $<HTMLInputElement>("spin");
  spin.addEventListener("change", touch);

  // time: moving objects (world lines) are seen at the frame's t_obs = camera.time; the time slider spans
  // the exported time ± TIME_SPAN, "play" advances it at `rate` units of a/c per second of wall-clock
  // time and starts again at the slider's left end after its right end (URL: t=T, rate=R, play=1)
  const cam0 = scene.doc.camera;
  const tExported = cam0.time ?? 0;
  const [tMin, tMax] = [tExported - TIME_SPAN, tExported + TIME_SPAN];
  const t0 = Math.min(tMax, Math.max(tMin, Number(params.get("t") ?? tExported)));
  let time = t0;
  const slider = $<HTMLInputElement>("time");
  slider.min = String(tMin); slider.max = String(tMax); slider.value = String(t0);
  const moving = worldLineMode(scene.doc) === true; // (stationary flows look the same at every t)
  const play = $<HTMLInputElement>("play"), rate = $<HTMLInputElement>("rate");
  rate.value = String(Number(params.get("rate") ?? 10));
  play.checked = moving && params.get("play") === "1";
  $("clock").hidden = !moving;
  const timeLabel = () => {
    $("time-value").textContent = `t = ${time.toFixed(1)} a/c`; $("rate-value").textContent = rate.value;
    slider.value = String(time);
  };
  timeLabel();
  rate.addEventListener("input", timeLabel);
  play.addEventListener("change", touch);
  slider.addEventListener("input", () => { time = Number(slider.value); timeLabel(); touch(); });
  $("time-reset").addEventListener("click", () => { time = t0; timeLabel(); touch(); });
  let lastTick = -1; // wall-clock time (ms) of the last frame while playing
  // a moving viewer: its velocity turns with it when the user orbits (controls.ts Orbit.velocity)
  const beta = cam0.velocity ? Math.hypot(...cam0.velocity) : 0;
  if (beta > 0) {
    const note = $("viewer-note");
    note.textContent = `viewer moving at ${beta.toFixed(2)} c (its velocity turns with the view when you orbit)`;
    note.hidden = false;
  }

  const size = () => {
    if (fixedW > 0 && fixedH > 0) return [fixedW, fixedH];
    const v = $("view");
    return [Math.max(1, Math.floor(v.clientWidth)), Math.max(1, Math.floor(v.clientHeight))];
  };
  window.addEventListener("resize", touch);

  const times: number[] = [];
  let busy = false;
  // for tests: no frame in flight and none pending (the last input's frame is on the canvas, and no
  // report of it is outstanding that could still ask for it to be drawn again)
  Object.defineProperty(api, "idle", { get: () => !busy && !dirty && !spin.checked && !play.checked && renderer.reportsInFlight === 0 });
  const frame = async () => {
    requestAnimationFrame(frame);
    const playing = play.checked;
    if (!playing) lastTick = -1;
    if (busy || api.state === "error") return;
    // nothing changed: read the reports that came back; one that says the last frame ran out of room
    // (drawn coarser) has it drawn again, paced
    if (!(dirty || spin.checked || playing) && !renderer.poll()) return;
    busy = true; dirty = false;
    try {
      if (spin.checked) orbit.rotate(0.01, 0);
      if (playing) { // advance by the wall-clock time since the last frame (at most 1 s: no jump after a hidden tab)
        const now = performance.now();
        if (lastTick >= 0) time += Number(rate.value) * Math.min(now - lastTick, 1000) / 1000;
        if (time > tMax) time = tMin;
        lastTick = now;
        timeLabel();
      }
      const [w, h] = size();
      if (canvas.width !== w || canvas.height !== h) {
        canvas.width = w; canvas.height = h;
        canvas.style.width = `${w}px`; canvas.style.height = `${h}px`;
      }
      const cam = orbit.camera(Number(fov.value), w, h, time);
      renderer.flat = flat.checked;
      const s = await renderer.render(scene, cam, orders(), () => ctx.getCurrentTexture());
      api.frames++; api.stats = s; api.camera = cam;
      const now = performance.now();
      times.push(now);
      while (times.length && times[0] < now - 1000) times.shift();
      // while the view keeps changing: frames in the last second; else what the latest frame's GPU time
      // (timestamp queries, from a report one or two frames late) or the host's time allows
      const gpu = Object.values(s.gpuMs).reduce((a, b) => a + b, 0);
      const ms = gpu > 0 ? gpu : s.ms.total;
      const fps = spin.checked || playing || times.length > 1 ? `${times.length}` : (1000 / ms).toFixed(1);
      $("fps").textContent = `${fps} fps · ${ms.toFixed(0)} ms${gpu > 0 ? " GPU" : ""}`;
      status(`${w}×${h}, orders ${orders().join(",") || "none"}: ${s.primitivesIn} → ${s.primitivesOut} primitives, ` +
        `${s.levels} levels${s.budgetHits ? `, ${s.budgetHits} budget hits` : ""}`);
      if (api.state === "loading") { api.state = "ready"; document.body.dataset.state = "ready"; }
    } catch (e) {
      fail(`Rendering failed: ${(e as Error).message ?? e}`);
    } finally { busy = false; }
  };
  requestAnimationFrame(frame);
  // steady-state timing of whole frames (projection + subdivision + raster + present), the view turning
  // (unless still): each frame, then the GPU until idle — the bench waits, the frame does not
  api.bench = async (n: number, opts: BenchOptions = {}) => {
    while (busy) await new Promise((r) => setTimeout(r, 10));
    busy = true;
    const frames: BenchFrame[] = [];
    const calls = (window as unknown as { bhrasterGpuCalls?: GpuCalls }).bhrasterGpuCalls;
    let s: FrameStats | undefined, last: Float32Array | null = null, pipelined: number | undefined;
    const draw = (i: number) => {
      if (!opts.still) orbit.rotate(0.002, 0);
      const [w, h] = size();
      renderer.flat = flat.checked;
      const deg = opts.fov?.length ? opts.fov[Math.min(i, opts.fov.length - 1)] : Number(fov.value);
      return renderer.render(scene, orbit.camera(deg, w, h, time), orders(), () => ctx.getCurrentTexture());
    };
    try {
      if (opts.fresh) renderer.retain([]); // new GPU copies: the first frame is paced
      for (let i = 0; i < n; i++) {
        const before = calls ? { ...calls } : null;
        const t0 = performance.now();
        s = await draw(i);
        const t1 = performance.now();
        const f: BenchFrame = { ms: 0, render_ms: t1 - t0, paced: s.paced };
        if (calls && before) Object.assign(f, { submits: calls.submits - before.submits, maps: calls.maps - before.maps,
                                                 settled: calls.settled - before.settled, work_done: calls.workDone - before.workDone });
        await device.queue.onSubmittedWorkDone();
        f.ms = performance.now() - t0;
        if (opts.compare) {
          const pic = (await renderer.readLinear()).data;
          if (last) {
            let values = 0, max = 0;
            for (let k = 0; k < pic.length; k++) {
              const dv = Math.abs(pic[k] - last[k]);
              if (dv !== 0 || Number.isNaN(dv)) { values++; max = Math.max(max, dv); }
            }
            f.diff = { values, max };
          }
          last = pic;
        }
        frames.push(f);
      }
      if (opts.pipelined) { // throughput: frames back to back (the host may run IN_FLIGHT frames ahead)
        const t0 = performance.now();
        for (let i = 0; i < n; i++) s = await draw(n);
        await device.queue.onSubmittedWorkDone();
        pipelined = (performance.now() - t0) / n;
      }
    } finally { busy = false; }
    const ms = frames.map((f) => f.ms).sort((a, b) => a - b);
    const median = ms[Math.floor(ms.length / 2)];
    return { median_ms: median, fps: 1000 / median, stats: s!, frames, pipelined_ms: pipelined };
  };
}

// a data file the page cannot use: its one-line LoadError ("FILE: problem") is the message shown
main().catch((e) => fail(e instanceof LoadError ? `Cannot load the page's data: ${e.message}` :
  `The page could not start: ${(e as Error).message ?? e}`));

// bhraster web page: loads exported ray tables and a scene, renders them with the project's WGSL
// passes (projection, adaptive subdivision, raster) on WebGPU, with orbit controls, a field-of-view
// slider, image-order toggles and an fps counter. URL parameters: data (folder with tables/ and
// scenes/, default ./data/), tables, scene (name, default "default"), width & height (fixed canvas
// size in pixels), orders (e.g. 0,1), fov (degrees), flat=1 (straight rays).
import { Orbit } from "./controls";
import { packFrame, type CameraDesc } from "./frame";
import { Renderer, type FrameStats } from "./renderer";
import { loadScene, type LoadedScene } from "./scene";
import { storageBuffersNeeded } from "./shaders";
import { Tables } from "./tables";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const params = new URLSearchParams(location.search);
const dataUrl = (params.get("data") ?? "./data/").replace(/\/?$/, "/");
const tablesUrl = params.get("tables") ?? dataUrl + "tables/";
const fixedW = Number(params.get("width") ?? 0), fixedH = Number(params.get("height") ?? 0);

interface PageApi {
  state: "loading" | "ready" | "error"; frames: number; error?: string; errors?: string[]; stats?: FrameStats;
  readLinear?: () => Promise<{ width: number; height: number; data: number[] }>;
  packFrame?: (cam: CameraDesc) => number[];
  camera?: CameraDesc; // the camera of the last frame
  readPverts?: (job: number, count: number) => Promise<number[]>;
  bench?: (frames: number) => Promise<{ median_ms: number; fps: number; stats: FrameStats }>;
}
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
    // default limits and no optional feature, except storage buffers per stage when the shaders need more
    // than the default 8 (and the adapter has them)
    const need = storageBuffersNeeded();
    const requiredLimits: Record<string, number> = {};
    if (need > 8) {
      if (adapter.limits.maxStorageBuffersPerShaderStage < need) {
        fail(`This GPU offers ${adapter.limits.maxStorageBuffersPerShaderStage} storage buffers per shader stage; the renderer's shaders need ${need}.`);
        return null;
      }
      requiredLimits.maxStorageBuffersPerShaderStage = need;
    }
    const device = await adapter.requestDevice({ label: "bhraster", requiredLimits });
    (window as unknown as { bhrasterAdapter: GPUAdapter }).bhrasterAdapter = adapter; // keep the adapter alive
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
  api.packFrame = (cam) => Array.from(packFrame(cam, scene.doc.render.subdivision_px, renderer.cullPx, renderer.flat, scene.doc.worldlines ?? [], scene.doc.keyframes ?? []));
  api.readPverts = async (job, count) => Array.from(await renderer.readPverts(job, count));
  api.readLinear = async () => { const r = await renderer.readLinear(); return { width: r.width, height: r.height, data: Array.from(r.data) }; };

  // scene list (optional index written by `bhraster serve`)
  const select = $<HTMLSelectElement>("scene");
  let names = [sceneName];
  try {
    const res = await fetch(`${dataUrl}scenes/index.json`);
    if (res.ok) names = (await res.json()).scenes as string[];
  } catch { /* no index: just this scene */ }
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

  const size = () => {
    if (fixedW > 0 && fixedH > 0) return [fixedW, fixedH];
    const v = $("view");
    return [Math.max(1, Math.floor(v.clientWidth)), Math.max(1, Math.floor(v.clientHeight))];
  };
  window.addEventListener("resize", touch);

  const times: number[] = [];
  let busy = false;
  const frame = async () => {
    requestAnimationFrame(frame);
    if (busy || !(dirty || spin.checked) || api.state === "error") return;
    busy = true; dirty = false;
    try {
      if (spin.checked) orbit.rotate(0.01, 0);
      const [w, h] = size();
      if (canvas.width !== w || canvas.height !== h) {
        canvas.width = w; canvas.height = h;
        canvas.style.width = `${w}px`; canvas.style.height = `${h}px`;
      }
      const cam = orbit.camera(Number(fov.value), w, h);
      renderer.flat = flat.checked;
      const s = await renderer.render(scene, cam, orders(), () => ctx.getCurrentTexture());
      api.frames++; api.stats = s; api.camera = cam;
      const now = performance.now();
      times.push(now);
      while (times.length && times[0] < now - 1000) times.shift();
      // while the view keeps changing: frames in the last second; else what the last frame's time allows
      const rate = spin.checked || times.length > 1 ? `${times.length}` : (1000 / s.ms.total).toFixed(1);
      $("fps").textContent = `${rate} fps · ${s.ms.total.toFixed(0)} ms`;
      status(`${w}×${h}, orders ${orders().join(",") || "none"}: ${s.primitivesIn} → ${s.primitivesOut} primitives, ` +
        `${s.levels} levels${s.budgetHits ? `, ${s.budgetHits} budget hits` : ""}`);
      if (api.state === "loading") { api.state = "ready"; document.body.dataset.state = "ready"; }
    } catch (e) {
      fail(`Rendering failed: ${(e as Error).message ?? e}`);
    } finally { busy = false; }
  };
  requestAnimationFrame(frame);
  // steady-state timing of whole frames (projection + subdivision + raster + present), the view turning
  api.bench = async (n: number) => {
    while (busy) await new Promise((r) => setTimeout(r, 10));
    busy = true;
    const ms: number[] = [];
    let s: FrameStats | undefined;
    try {
      for (let i = 0; i < n; i++) {
        orbit.rotate(0.002, 0);
        const [w, h] = size();
        const t0 = performance.now();
        renderer.flat = flat.checked;
        s = await renderer.render(scene, orbit.camera(Number(fov.value), w, h), orders(), () => ctx.getCurrentTexture());
        ms.push(performance.now() - t0);
      }
    } finally { busy = false; }
    ms.sort((a, b) => a - b);
    const median = ms[Math.floor(ms.length / 2)];
    return { median_ms: median, fps: 1000 / median, stats: s! };
  };
}

main().catch((e) => fail(`The page could not start: ${(e as Error).message ?? e}`));

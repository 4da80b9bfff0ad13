// Ray tables in the browser format of `bhraster tables export` (bhraster/web/export.py): manifest.json
// + per order a ψ and an aux file, checked against their sha256, decoded to float32 exactly as
// export.decode() does (x = offset_c + q·scale_c, one rounding to float32) and uploaded as the same
// r32float / rgba32float 3D textures as the Python renderer (projection.py TableBindings), read with
// textureLoad only (lookup.wgsl's explicit trilinear interpolation: no float32-filterable needed).
import { declaredEntries, shader } from "./shaders";
import { Fields, LoadError, parseJson, show } from "./validate";

export interface TableArray {
  file: string; width: number; height: number; depth: number; channels: number;
  offset: number[]; scale: number[]; bytes: number; sha256: string;
}
export interface OrderEntry { order: number; map: number[]; psi: TableArray; aux: TableArray; }
export interface Manifest {
  format: string; version: number; size: string; key: string; encoding: "u16" | "f32";
  orders: OrderEntry[]; bytes: number;
}

/** The bytes at url, checked against their sha256 when given; a failed fetch, an HTTP error or a
 * mismatch is a LoadError naming the url. */
export async function fetchChecked(url: string, sha256?: string): Promise<ArrayBuffer> {
  let res: Response;
  try { res = await fetch(url); } catch (e) {
    throw new LoadError(url, `cannot load (${e instanceof Error ? e.message : String(e)})`);
  }
  if (!res.ok) throw new LoadError(url, `cannot load (HTTP ${res.status})`);
  const buf = await res.arrayBuffer();
  if (sha256 && crypto.subtle) {
    const d = new Uint8Array(await crypto.subtle.digest("SHA-256", buf));
    const hex = Array.from(d, (b) => b.toString(16).padStart(2, "0")).join("");
    if (hex !== sha256) throw new LoadError(url, "corrupt (checksum mismatch); export it again");
  }
  return buf;
}

/** manifest.json's fields checked for type, range and mutual consistency (file: its url, for messages;
 * maxDim: the device's largest 3D texture side). Unknown extra fields are kept. */
export function checkManifest(raw: unknown, file: string, maxDim: number): Manifest {
  const f = new Fields(file);
  const m = f.object(raw, "the manifest");
  if (m.format !== "bhraster-web-tables" || m.version !== 1) throw new LoadError(file, "not a bhraster web table manifest (v1)");
  f.oneOf(m.encoding, "encoding", ["u16", "f32"] as const);
  const orders = f.array(m.orders, "orders", { min: 1 });
  const seen = new Set<number>();
  orders.forEach((x, i) => {
    const o = f.object(x, `orders[${i}]`);
    const k = f.integer(o.order, `orders[${i}].order`);
    if (seen.has(k)) f.fail(`orders[${i}].order`, `repeats image order ${k}`);
    seen.add(k);
    const arrays = (["psi", "aux"] as const).map((name, c) => {
      const at = `orders[${i}].${name}`;
      const a = f.object(o[name], at);
      f.fileName(a.file, `${at}.file`);
      if (a.sha256 !== undefined) f.sha256(a.sha256, `${at}.sha256`);
      const dims = (["width", "height", "depth"] as const).map((d) => {
        const v = f.integer(a[d], `${at}.${d}`, 1);
        if (v > maxDim) f.fail(`${at}.${d}`, `${v} exceeds this device's 3D texture limit ${maxDim}`);
        return v;
      });
      const channels = f.integer(a.channels, `${at}.channels`, 1, 4);
      if (channels !== (c === 0 ? 1 : 4)) f.fail(`${at}.channels`, `must be ${c === 0 ? 1 : 4} (${name === "psi" ? "r32float" : "rgba32float"}), not ${channels}`);
      const offset = f.numbers(a.offset, `${at}.offset`, channels), scale = f.numbers(a.scale, `${at}.scale`, channels);
      // u16 texels decode to offset + q·scale, q ≤ 65535: finite for every q
      offset.forEach((x, j) => { if (!Number.isFinite(Math.abs(x) + 65535 * Math.abs(scale[j]))) f.fail(`${at}.scale[${j}]`, "decodes to infinite values"); });
      return dims;
    });
    // TableMap (rays_table.wgsl): (ψ dims − 1, order), (aux dims − 1, 0), then the coordinate maps
    const map = f.numbers(o.map, `orders[${i}].map`);
    if (map.length < 8 || map.length % 4) f.fail(`orders[${i}].map`, `must hold whole vec4s (at least 2), not ${map.length} numbers`);
    const want = [...arrays[0].map((d) => d - 1), k, ...arrays[1].map((d) => d - 1)];
    want.forEach((v, j) => { if (map[j] !== v) f.fail(`orders[${i}].map[${j}]`, `must be ${v} (the table sizes and order), not ${show(map[j])}`); });
  });
  return m as unknown as Manifest;
}

/** float32 texels of one table array from its payload (export.decode); a payload of the wrong size or
 * holding non-finite float32 is a LoadError naming the file. */
export function decode(buf: ArrayBuffer, a: TableArray, encoding: string, name: string = a.file): Float32Array<ArrayBuffer> {
  const n = a.width * a.height * a.depth * a.channels;
  if (encoding === "f32") {
    if (buf.byteLength !== 4 * n) throw new LoadError(name, `${buf.byteLength} bytes, expected ${4 * n}`);
    const out = new Float32Array(buf);
    for (let i = 0; i < n; i++) if (!Number.isFinite(out[i])) throw new LoadError(name, `texel ${i} is not a finite number`);
    return out;
  }
  if (buf.byteLength !== 2 * n) throw new LoadError(name, `${buf.byteLength} bytes, expected ${2 * n}`);
  const q = new Uint16Array(buf); // little-endian, as every WebGPU platform
  const out = new Float32Array(n);
  const c = a.channels;
  for (let i = 0; i < n; i++) out[i] = a.offset[i % c] + q[i] * a.scale[i % c];
  return out;
}

export class Tables {
  readonly layout: GPUBindGroupLayout;
  readonly groups = new Map<number, GPUBindGroup>();
  manifest: Manifest | null = null;

  constructor(private device: GPUDevice) {
    // group 1 as rays_table.wgsl declares it (TableMap buffer, ψ and aux 3D textures)
    this.layout = device.createBindGroupLayout({ label: "tables",
      entries: declaredEntries(shader("rays_table.wgsl"), 1, GPUShaderStage.COMPUTE) });
  }

  get orders(): number[] { return this.manifest ? this.manifest.orders.map((o) => o.order) : []; }

  async load(baseUrl: string, progress?: (msg: string) => void): Promise<void> {
    const base = baseUrl.endsWith("/") ? baseUrl : baseUrl + "/";
    const file = base + "manifest.json";
    let res: Response;
    try { res = await fetch(file); } catch (e) {
      throw new LoadError(file, `cannot load the ray tables (${e instanceof Error ? e.message : String(e)})`);
    }
    if (!res.ok) throw new LoadError(file, `no ray tables here (HTTP ${res.status}); ` +
      "write them with `bhraster tables export -o DIR`");
    const maxDim = this.device.limits.maxTextureDimension3D;
    const m = checkManifest(parseJson(file, await res.arrayBuffer()), file, maxDim);
    for (const o of m.orders) {
      progress?.(`loading ray tables, order ${o.order}…`);
      const [psiBuf, auxBuf] = await Promise.all([fetchChecked(base + o.psi.file, o.psi.sha256),
                                                  fetchChecked(base + o.aux.file, o.aux.sha256)]);
      const psi = this.texture(decode(psiBuf, o.psi, m.encoding, base + o.psi.file), o.psi, "r32float");
      const aux = this.texture(decode(auxBuf, o.aux, m.encoding, base + o.aux.file), o.aux, "rgba32float");
      const map = new Float32Array(o.map);
      const ubuf = this.device.createBuffer({ size: map.byteLength, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      this.device.queue.writeBuffer(ubuf, 0, map); // (bound as uniform or storage, as rays_table.wgsl says)
      this.groups.set(o.order, this.device.createBindGroup({
        layout: this.layout,
        entries: [{ binding: 0, resource: { buffer: ubuf } }, { binding: 1, resource: psi.createView() },
                  { binding: 2, resource: aux.createView() }],
      }));
    }
    this.manifest = m;
  }

  private texture(data: Float32Array<ArrayBuffer>, a: TableArray, format: GPUTextureFormat): GPUTexture {
    const tex = this.device.createTexture({
      size: [a.width, a.height, a.depth], dimension: "3d", format,
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    this.device.queue.writeTexture({ texture: tex }, data,
      { bytesPerRow: a.width * 4 * a.channels, rowsPerImage: a.height }, [a.width, a.height, a.depth]);
    return tex;
  }

  group(order: number): GPUBindGroup {
    const g = this.groups.get(order);
    if (!g) throw new Error(`no ray table of image order ${order}`);
    return g;
  }
}

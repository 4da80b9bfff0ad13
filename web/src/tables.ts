// Ray tables in the browser format of `bhraster tables export` (bhraster/web/export.py): manifest.json
// + per order a ψ and an aux file, checked against their sha256, decoded to float32 exactly as
// export.decode() does (x = offset_c + q·scale_c, one rounding to float32) and uploaded as the same
// r32float / rgba32float 3D textures as the Python renderer (projection.py TableBindings), read with
// textureLoad only (lookup.wgsl's explicit trilinear interpolation: no float32-filterable needed).
import { declaredEntries, shader } from "./shaders";

export interface TableArray {
  file: string; width: number; height: number; depth: number; channels: number;
  offset: number[]; scale: number[]; bytes: number; sha256: string;
}
export interface OrderEntry { order: number; map: number[]; psi: TableArray; aux: TableArray; }
export interface Manifest {
  format: string; version: number; size: string; key: string; encoding: "u16" | "f32";
  orders: OrderEntry[]; bytes: number;
}

export async function fetchChecked(url: string, sha256?: string): Promise<ArrayBuffer> {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`cannot load ${url}: HTTP ${res.status}`);
  const buf = await res.arrayBuffer();
  if (sha256 && crypto.subtle) {
    const d = new Uint8Array(await crypto.subtle.digest("SHA-256", buf));
    const hex = Array.from(d, (b) => b.toString(16).padStart(2, "0")).join("");
    if (hex !== sha256) throw new Error(`${url} is corrupt (checksum mismatch); export it again`);
  }
  return buf;
}

/** float32 texels of one table array from its payload (export.decode). */
export function decode(buf: ArrayBuffer, a: TableArray, encoding: string): Float32Array<ArrayBuffer> {
  const n = a.width * a.height * a.depth * a.channels;
  if (encoding === "f32") {
    if (buf.byteLength !== 4 * n) throw new Error(`${a.file}: ${buf.byteLength} bytes, expected ${4 * n}`);
    return new Float32Array(buf);
  }
  if (buf.byteLength !== 2 * n) throw new Error(`${a.file}: ${buf.byteLength} bytes, expected ${2 * n}`);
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
    const res = await fetch(base + "manifest.json");
    if (!res.ok) throw new Error(`no ray tables at ${base}manifest.json (HTTP ${res.status}); ` +
      "write them with `bhraster tables export -o DIR`");
    const m = (await res.json()) as Manifest;
    if (m.format !== "bhraster-web-tables" || m.version !== 1) throw new Error(`${base}manifest.json: not a bhraster web table manifest (v1)`);
    const maxDim = this.device.limits.maxTextureDimension3D;
    for (const o of m.orders) {
      progress?.(`loading ray tables, order ${o.order}…`);
      const [psiBuf, auxBuf] = await Promise.all([fetchChecked(base + o.psi.file, o.psi.sha256),
                                                  fetchChecked(base + o.aux.file, o.aux.sha256)]);
      for (const a of [o.psi, o.aux]) {
        if (Math.max(a.width, a.height, a.depth) > maxDim) throw new Error(`table ${a.file} exceeds this device's 3D texture limit ${maxDim}`);
      }
      const psi = this.texture(decode(psiBuf, o.psi, m.encoding), o.psi, "r32float");
      const aux = this.texture(decode(auxBuf, o.aux, m.encoding), o.aux, "rgba32float");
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

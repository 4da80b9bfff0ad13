// The level loop's GPU side as the page lays it out (jobs.ts PLAN / REPORT / INDIRECT, reports.ts): the
// structs of subdivide_args.wgsl against subdivision.py's layouts, the buffers a Job holds for the args
// pass, and a frame's report — each job's Counters and Report copied at REPORT_STRIDE into a ring
// buffer and read back from it — on a stand-in GPUDevice.
import assert from "node:assert/strict";
import { test } from "node:test";
import { Budget, COUNTERS, INDIRECT, Job, KIND_LINE, KIND_TRI, PLAN, REPORT, REPORT_STRIDE } from "../../src/jobs";
import { FrameReports, GpuTimer } from "../../src/reports";
import type { Layout } from "../../src/wgsl_layout";
import { golden, type GoldenLayout } from "./golden";
import { piece } from "./pieces";

interface FakeBuffer {
  size: number; usage: number; label?: string; mapState: GPUBufferMapState; bytes: ArrayBuffer; destroyed?: boolean;
  destroy(): void; mapAsync(): Promise<void>; getMappedRange(): ArrayBuffer; unmap(): void;
}
interface Copy { src: FakeBuffer; srcOffset: number; dst: FakeBuffer; dstOffset: number; size: number }

function fakeDevice(copies: Copy[] = []): GPUDevice {
  const dev = {
    features: new Set<string>(),
    createBuffer: (d: { size: number; usage: number; label?: string }): FakeBuffer => ({
      ...d, mapState: "unmapped", bytes: new ArrayBuffer(d.size),
      destroy() { this.destroyed = true; },
      mapAsync() { this.mapState = "mapped"; return Promise.resolve(); },
      getMappedRange() { return this.bytes; },
      unmap() { this.mapState = "unmapped"; },
    }),
    createCommandEncoder: () => ({
      copyBufferToBuffer(src: FakeBuffer, srcOffset: number, dst: FakeBuffer, dstOffset: number, size: number) {
        copies.push({ src, srcOffset, dst, dstOffset, size });
        new Uint8Array(dst.bytes, dstOffset, size).set(new Uint8Array(src.bytes, srcOffset, size));
      },
      finish: () => ({}),
    }),
    queue: {
      writeBuffer(b: FakeBuffer, offset: number, data: ArrayBufferView) {
        new Uint8Array(b.bytes, offset, data.byteLength).set(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      },
      submit() {},
    },
  };
  return dev as unknown as GPUDevice;
}

const offsets = (l: Layout) => Object.fromEntries(l.fields!);

test("the args pass' structs have subdivision.py's layouts", () => {
  const want: [string, Layout, GoldenLayout][] = [["Plan", PLAN, golden.args.plan], ["Report", REPORT, golden.args.report],
    ["Indirect", INDIRECT, golden.args.indirect], ["Counters", COUNTERS, golden.args.counters]];
  for (const [name, l, g] of want) {
    assert.equal(l.size, g.size, name);
    assert.deepEqual(offsets(l), g.offsets, name);
  }
  assert.equal(REPORT_STRIDE, golden.args.report_stride);
  assert.deepEqual([KIND_LINE, KIND_TRI], [golden.args.kind_line, golden.args.kind_tri]);
  // the indirect arguments WebGPU reads: 4-byte aligned, the dispatch and draw as vec4 (x, y, z / count, instances, first, first)
  for (const f of ["dispatch", "draw"]) assert.equal(INDIRECT.fields!.get(f)! % 4, 0, f);
});

test("a Job holds the args pass' buffers for lines and meshes, none for points", () => {
  const dev = fakeDevice();
  for (const kind of ["tri", "line"] as const) {
    const j = new Job(dev, new Budget(1 << 30, 1 << 27, 16), kind, 0, piece([[0, 1, 2], [2, 1, 3]]));
    const ind = j.indirect as unknown as FakeBuffer;
    assert.ok(ind.usage & GPUBufferUsage.INDIRECT && ind.usage & GPUBufferUsage.STORAGE, kind);
    assert.equal(ind.size, INDIRECT.size);
    assert.equal((j.plan as unknown as FakeBuffer).size, PLAN.size);
    assert.equal((j.report as unknown as FakeBuffer).size, REPORT.size);
    assert.equal(j.resource("info_project", "base", "work_a"), j.infoProject); // the projection's own PassInfo
    assert.notEqual(j.infoProject, j.info);
    for (const v of ["info", "counters", "caps", "plan", "report", "indirect"]) assert.ok(j.resource(v, "base", "work_a"), v);
    assert.equal(j.sized, false); // a new job's first frame is paced
    j.release();
    assert.ok(j.released && ind.destroyed);
  }
  const p = new Job(dev, new Budget(1 << 30, 1 << 27, 16), "point", 0, { wverts: new Float32Array(20), nVerts: 1, prims: null, nPrims: 0 });
  assert.equal(p.plan, null);
  assert.equal(p.indirect, null);
});

test("a frame report holds each job's Counters and Report at REPORT_STRIDE, and its buffer is reused", async () => {
  const copies: Copy[] = [];
  const dev = fakeDevice(copies);
  const jobs = [0, 1, 2].map((k) => new Job(dev, new Budget(1 << 30, 1 << 27, 16), "line", k, piece([[0, 1, 2]])));
  jobs.forEach((j, i) => { // counters and report as the GPU would leave them
    const c = new Uint32Array((j.counters as unknown as FakeBuffer).bytes);
    for (const [k, name] of ["verts", "work", "done", "culled", "fans"].entries()) c[COUNTERS.fields!.get(name)! / 4] = 100 * i + k;
    const r = new Uint32Array((j.report as unknown as FakeBuffer).bytes);
    r[REPORT.fields!.get("levels")! / 4] = 7 + i;
    r[REPORT.fields!.get("limited")! / 4] = i === 1 ? 1 : 0;
    r[REPORT.fields!.get("want_work")! / 4] = 1000 + i;
  });
  const ring = new FrameReports(dev);
  const timer = new GpuTimer(dev);
  assert.equal(timer.supported, false);
  assert.equal(timer.writes("raster"), undefined);
  const enc = dev.createCommandEncoder();
  const rep = ring.encode(enc, jobs, timer, false);
  assert.equal(copies.length, 2 * jobs.length);
  assert.ok(copies.every((c) => c.dstOffset % 4 === 0 && c.size % 4 === 0));
  assert.equal(rep.ready(), false); // not mapped yet
  rep.map();
  assert.equal(rep.ready(), true);
  const out = rep.read()!;
  assert.deepEqual(out.gpuMs, {});
  out.rows.forEach(([j, c, r], i) => {
    assert.equal(j, jobs[i]);
    assert.deepEqual(c, { verts: 100 * i, work: 100 * i + 1, done: 100 * i + 2, culled: 100 * i + 3, fans: 100 * i + 4 });
    assert.equal(r.levels, 7 + i);
    assert.equal(r.limited, i === 1 ? 1 : 0);
    assert.equal(r.want_work, 1000 + i);
  });
  assert.equal((rep.buf as unknown as FakeBuffer).mapState, "unmapped");
  ring.giveBack(rep);
  const again = ring.encode(dev.createCommandEncoder(), jobs.slice(0, 2), timer, false);
  assert.equal(again.buf, rep.buf); // from the ring, not a new buffer
  assert.equal(ring.held, (rep.buf as unknown as FakeBuffer).size);
});

test("GPU stage times from resolved timestamps (nanoseconds)", () => {
  const raw = new ArrayBuffer(64 + 48);
  const v = new DataView(raw);
  v.setBigUint64(64 + 0, 1_000_000n, true); v.setBigUint64(64 + 8, 3_500_000n, true); // projection: 2.5 ms
  v.setBigUint64(64 + 32, 10_000_000n, true); v.setBigUint64(64 + 40, 9_000_000n, true); // raster: end before start -> 0
  assert.deepEqual(GpuTimer.milliseconds(raw, 64, [0, 2]), { projection: 2.5, raster: 0 });
  assert.deepEqual(GpuTimer.milliseconds(raw, 64, []), {});
});

// jobs.ts: the subdivision's bookkeeping against subdivision.py (worst_case, unique_edges,
// boundary_flags) and projection.py (dispatch_size), on a stand-in GPUDevice that records buffers.
import assert from "node:assert/strict";
import { test } from "node:test";
import { Budget, dispatchSize, Job, uniqueEdges, worstCase } from "../../src/jobs";
import { golden } from "./golden";
import { piece } from "./pieces";

interface FakeBuffer { size: number; usage: number; data?: Uint32Array; destroyed?: boolean; destroy(): void }

function fakeDevice(): GPUDevice {
  const dev = {
    createBuffer: (d: { size: number; usage: number }): FakeBuffer => ({ ...d, destroy() { this.destroyed = true; } }),
    createCommandEncoder: () => ({ copyBufferToBuffer() {}, finish: () => ({}) }),
    queue: {
      writeBuffer(b: FakeBuffer, _offset: number, data: ArrayBufferView) {
        b.data = new Uint32Array(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength));
      },
      submit() {},
    },
  };
  return dev as unknown as GPUDevice;
}

test("worstCase matches worst_case", () => {
  assert.ok(golden.worst_case.length >= 4);
  for (const w of golden.worst_case) assert.deepEqual(worstCase(w.kind, w.level0), w.counts, `${w.kind} level0=${w.level0}`);
});

test("dispatchSize matches dispatch_size", () => {
  for (const d of golden.dispatch) assert.deepEqual(dispatchSize(d.n), d.groups.slice(0, 2), `n = ${d.n}`);
});

for (const [i, m] of golden.meshes.entries()) {
  test(`uniqueEdges and the boundary flags of mesh ${i} match subdivision.py`, () => {
    const p = piece(m.faces);
    const { edges, triEdges } = uniqueEdges(p.prims!, p.nPrims);
    assert.deepEqual([...edges], m.edges.flat());
    assert.deepEqual([...triEdges], m.tri_edges.flat());
    const job = new Job(fakeDevice(), new Budget(1 << 30, 1 << 27), "tri", 0, p);
    assert.equal(job.nEdges, m.edges.length);
    const base = (job.base as unknown as FakeBuffer).data!; // (v0, v1, v2, flags), (e0, e1, e2, 0) per triangle
    const flags = m.faces.map((_, t) => base[8 * t + 3]);
    assert.deepEqual(flags, m.flags);
    assert.deepEqual([...base.filter((_, k) => k % 8 >= 4 && k % 8 < 7)], m.tri_edges.flat());
  });
}

test("the golden meshes have triangles with shared and with boundary edges", () => {
  const flags = new Set(golden.meshes.flatMap((m) => m.flags));
  assert.ok(flags.has(0b11100) && [...flags].some((f) => f !== 0b11100), [...flags].join(", "));
});

test("Budget refuses what exceeds the total or one binding unless forced", () => {
  const b = new Budget(100, 60);
  assert.equal(b.take(61), false);
  assert.equal(b.take(60), true);
  assert.equal(b.take(41), false);
  assert.equal(b.take(41, true), true);
  assert.equal(b.used, 101);
  b.give(101);
  assert.equal(b.used, 0);
});

test("Job lists grow x2 within the budget and keep their capacities", () => {
  const job = new Job(fakeDevice(), new Budget(1 << 30, 1 << 27, 16), "line", 1, piece([[0, 1, 2]]));
  const cap = job.caps.work;
  assert.equal(job.ensure("work", cap, 0), true);
  assert.equal(job.caps.work, cap); // enough already: no new buffer
  assert.equal(job.ensure("work", cap + 1, cap), true);
  assert.equal(job.caps.work, 2 * cap);
  const small = new Job(fakeDevice(), new Budget(20_000, 1 << 27, 16), "line", 1, piece([[0, 1, 2]]));
  assert.equal(small.ensure("done", 10_000, 0), false); // beyond the budget: refused
  assert.equal(small.ensure("done", 10_000, 0, true), true); // unless forced (the last level)
});

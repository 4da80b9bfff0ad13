// frame.ts: struct layouts read from the package's WGSL and struct Frame packed as projection.py
// frame_uniform packs it, for the exported scenes of the golden file.
import assert from "node:assert/strict";
import { test } from "node:test";
import { frameBytes, packFrame, structLayout } from "../../src/frame";
import { COUNTERS } from "../../src/jobs";
import { golden } from "./golden";

test("struct Frame is as long as frame_uniform's bytes", () => {
  assert.equal(frameBytes(), golden.frame_bytes);
});

test("struct Counters has the fields both hosts read back", () => {
  assert.equal(COUNTERS.size, golden.counters.size);
  assert.deepEqual([...COUNTERS.fields!.keys()], golden.counters.fields);
  assert.deepEqual(golden.counters.fields, ["verts", "work", "done", "culled", "fans"]);
});

test("structLayout follows WGSL's alignment rules", () => {
  const src = "struct S { a: f32, b: vec3<f32>, c: vec2<f32>, d: array<f32, 3> };";
  const s = structLayout("S", src, "storage");
  assert.deepEqual([...s.fields!.entries()], [["a", 0], ["b", 16], ["c", 32], ["d", 40]]);
  assert.equal(s.size, 64); // 52 rounded up to the struct's 16-byte alignment
  const u = structLayout("S", src, "uniform"); // array strides rounded up to 16 bytes
  assert.equal(u.fields!.get("d"), 48);
  assert.equal(u.size, 96);
  assert.throws(() => structLayout("Missing", src), /no struct Missing/);
});

for (const s of golden.scenes) {
  test(`packFrame matches frame_uniform: ${s.name}`, () => {
    const d = s.doc;
    const a = packFrame(d.camera, d.render.subdivision_px, s.cull_px, s.flat, d.worldlines, d.keyframes, d.render.orders);
    assert.equal(a.length, s.frame.length);
    const py = Float32Array.from(s.frame);
    const bad: string[] = [];
    for (let i = 0; i < a.length; i++) {
      if (Math.abs(a[i] - py[i]) > 1e-6 + 1e-6 * Math.abs(py[i])) bad.push(`[${i}] ${a[i]} vs ${py[i]}`);
    }
    assert.deepEqual(bad, [], `float ${bad[0]} (page vs Python; ${bad.length} differ)`);
  });
}

// scenedoc.ts / validate.ts: the documents `bhraster export-scene` writes are accepted as they are;
// each broken copy is refused with one LoadError line naming the field; renderer.ts worldLineMode picks
// the pipeline variant projection.py world_line_mode picks.
import assert from "node:assert/strict";
import { test } from "node:test";
import { worldLineMode } from "../../src/renderer";
import { checkSceneDoc } from "../../src/scenedoc";
import { LoadError, parseJson, show } from "../../src/validate";
import { golden } from "./golden";

for (const s of golden.scenes) {
  test(`an exported scene.json passes the page's checks: ${s.name}`, () => {
    const doc = checkSceneDoc(structuredClone(s.doc), "scene.json");
    assert.deepEqual(doc, s.doc);
    assert.equal(worldLineMode(doc), s.worldline_mode);
  });
}

test("the golden scenes cover the three pipeline variants", () => {
  assert.deepEqual(new Set(golden.scenes.map((s) => s.worldline_mode)), new Set([false, "flow", true]));
});

for (const bad of golden.invalid) {
  test(`a broken scene.json is refused naming ${bad.field}: ${bad.name}`, () => {
    assert.throws(() => checkSceneDoc(bad.doc, "scene.json"), (e: unknown) => {
      assert.ok(e instanceof LoadError, String(e));
      assert.ok(e.message.startsWith(`scene.json: ${bad.field} `), e.message);
      assert.ok(!/[\r\n]/.test(e.message));
      return true;
    });
  });
}

test("parseJson and show turn bad bytes and odd values into one line", () => {
  assert.deepEqual(parseJson("a.json", new TextEncoder().encode('{"x": [1, 2]}')), { x: [1, 2] });
  assert.throws(() => parseJson("a.json", new Uint8Array([0xff, 0xfe])), /^LoadError: a\.json: not UTF-8 text$|a\.json: not UTF-8 text/);
  assert.throws(() => parseJson("a.json", new TextEncoder().encode("{")), /a\.json: invalid JSON/);
  assert.equal(show("x".repeat(100)).length, 38);
  assert.equal(show(10n), "10");
});

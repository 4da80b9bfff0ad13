// The golden file the Python side writes (tests/test_web_unit.py): inputs and the package's own results.
import { readFileSync } from "node:fs";

export interface GoldenScene {
  name: string; doc: any; cull_px: number; flat: boolean; frame: number[]; worldline_mode: boolean | "flow";
}
export interface GoldenLayout { size: number; offsets: Record<string, number> }
export interface Golden {
  counters: { size: number; fields: string[] };
  /** subdivision.py PLAN, REPORT, INDIRECT, COUNTERS (size, field offsets), REPORT_STRIDE, KIND_LINE / KIND_TRI */
  args: { plan: GoldenLayout; report: GoldenLayout; indirect: GoldenLayout; counters: GoldenLayout; report_stride: number;
          kind_line: number; kind_tri: number };
  frame_bytes: number;
  worst_case: { kind: "tri" | "line" | "point"; level0: boolean; counts: [number, number, number] }[];
  dispatch: { n: number; groups: [number, number, number] }[];
  meshes: { faces: number[][]; edges: number[][]; tri_edges: number[][]; flags: number[] }[];
  scenes: GoldenScene[];
  invalid: { name: string; doc: any; field: string }[];
}

const file = process.env.BHRASTER_WEB_GOLDEN;
if (!file) throw new Error("BHRASTER_WEB_GOLDEN is not set (run these tests with tests/unit/run.mjs GOLDEN.json)");
export const golden: Golden = JSON.parse(readFileSync(file, "utf8"));

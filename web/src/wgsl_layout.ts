// Struct layouts and named constants read from WGSL source text, with the rules of
// bhraster/wgsl_layout.py (the same parser in Python): the shaders are the one definition of every
// buffer layout and shared constant, the page and the package look them up. No imports: frame.ts and
// shaders.ts both build on this module.

/** Size and alignment (bytes) of a WGSL type; for a struct, its fields' offsets and types (spaces removed). */
export interface Layout { size: number; align: number; fields?: Map<string, number>; types?: Map<string, string> }

const roundUp = (k: number, n: number) => Math.ceil(n / k) * k;

export type Rules = "uniform" | "storage";

/** Size, alignment and field offsets of a WGSL type in the uniform (default) or storage address space
 * (uniform: array strides and struct alignments rounded up to 16 bytes). */
export function typeLayout(type: string, src: string, rules: Rules = "uniform"): Layout {
  const t = type.replace(/\s+/g, "");
  const scalar = /^(f32|u32|i32|atomic<(u32|i32)>)$/.exec(t);
  if (scalar) return { size: 4, align: 4 };
  const vec = /^vec([234])(<(f32|u32|i32)>|[fui])$/.exec(t);
  if (vec) { const n = Number(vec[1]); return { size: 4 * n, align: n === 2 ? 8 : 16 }; }
  const mat = /^mat([234])x([234])(<f32>|f)$/.exec(t);
  if (mat) { const c = Number(mat[1]), r = Number(mat[2]); const a = r === 2 ? 8 : 16; return { size: c * a, align: a }; }
  const arr = /^array<(.+),(\d+)u?>$/.exec(t);
  if (arr) {
    const e = typeLayout(arr[1], src, rules);
    const stride = roundUp(rules === "uniform" ? 16 : e.align, roundUp(e.align, e.size));
    return { size: stride * Number(arr[2]), align: rules === "uniform" ? roundUp(16, e.align) : e.align };
  }
  return structLayout(t, src, rules);
}

/** Layout of `struct name` declared in src, under the uniform (default: struct alignment rounded to 16)
 * or storage address space's rules. */
export function structLayout(name: string, src: string, rules: Rules = "uniform"): Layout {
  const m = /^\w+$/.test(name) ? new RegExp(`struct\\s+${name}\\s*\\{([\\s\\S]*?)\\}`).exec(src) : null;
  if (!m) throw new Error(`the shaders declare no struct ${name}`);
  const body = m[1].replace(/\/\/.*$/gm, "");
  let offset = 0, align = rules === "uniform" ? 16 : 4;
  const fields = new Map<string, number>(), types = new Map<string, string>();
  for (const f of body.matchAll(/(\w+)\s*:\s*((?:[^,<]|<[^<>]*(?:<[^<>]*>[^<>]*)*>)+?)\s*(?:,|$)/g)) {
    const l = typeLayout(f[2], src, rules);
    offset = roundUp(l.align, offset);
    fields.set(f[1], offset);
    types.set(f[1], f[2].replace(/\s+/g, ""));
    offset += l.size;
    align = Math.max(align, l.align);
  }
  return { size: roundUp(align, offset), align: rules === "uniform" ? roundUp(16, align) : align, fields, types };
}

/** Names of the structs declared in src, in order (each once). */
export function structNames(src: string): string[] {
  return [...new Set([...src.replace(/\/\/.*$/gm, "").matchAll(/\bstruct\s+(\w+)\s*\{/g)].map((m) => m[1]))];
}

/** Value of `const name[: type] = literal;` in src: a number (integers decimal or hex, suffix i/u) or a bool. */
export function wgslConst(name: string, src: string): number | boolean {
  for (const m of src.replace(/\/\/.*$/gm, "").matchAll(/\bconst\s+(\w+)\s*(?::\s*(\w+)\s*)?=\s*([^;]+);/g)) {
    if (m[1] !== name) continue;
    const text = m[3].trim();
    if (text === "true" || text === "false") return text === "true";
    const lit = /^(0[xX][0-9a-fA-F]+|\d+)([iu]?)$/.exec(text);
    if (lit && m[2] !== "f32") return Number(lit[1]);
    const x = Number(text.replace(/f$/, ""));
    if (Number.isNaN(x)) throw new Error(`const ${name} = ${text} is not a literal`);
    return x;
  }
  throw new Error(`the shaders declare no const ${name}`);
}

/** The array views a field of WGSL type `type` is written through: u32 / i32 / f32 components. */
export function scalarOf(type: string): "u32" | "i32" | "f32" {
  const t = type.replace(/\s+/g, "");
  if (/(^|<)u32|vec[234]u/.test(t)) return "u32";
  if (/(^|<)i32|vec[234]i/.test(t)) return "i32";
  return "f32";
}

/** A struct of u32 fields (PassInfo, Caps, Counters) with fields `values` set by name; the rest zero. */
export function packU32(layout: Layout, values: Record<string, number>): Uint32Array<ArrayBuffer> {
  const a = new Uint32Array(layout.size / 4);
  for (const [name, v] of Object.entries(values)) {
    const off = layout.fields!.get(name);
    if (off === undefined) throw new Error(`the struct has no field ${name}`);
    a[off / 4] = v;
  }
  return a;
}

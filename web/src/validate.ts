// Checks for the page's data files (scene.json, scene.glb, manifest.json and their payloads): every
// problem ends as one LoadError whose one-line message names the file and what is wrong with it, which
// main.ts shows in the page's message box. Unknown extra fields are accepted (later exports may add some).

/** A data file the page cannot use: `${file}: ${problem}`, on one line. */
export class LoadError extends Error {
  constructor(readonly file: string, readonly problem: string) {
    super(`${file}: ${problem}`.replace(/\s+/g, " ").trim());
    this.name = "LoadError";
  }
}

/** A value as a short one-line text for messages (fuzzed files hold anything). */
export function show(v: unknown): string {
  let s: string | undefined;
  try { s = JSON.stringify(v); } catch { /* e.g. a BigInt: String() below */ }
  s = (s ?? String(v)).replace(/\s+/g, " ");
  return s.length > 40 ? s.slice(0, 37) + "…" : s;
}

/** JSON text of `file` parsed, a syntax error (or bytes that are not UTF-8) turned into a LoadError. */
export function parseJson(file: string, bytes: ArrayBuffer | Uint8Array): unknown {
  let text: string;
  try { text = new TextDecoder("utf-8", { fatal: true }).decode(bytes); } catch {
    throw new LoadError(file, "not UTF-8 text");
  }
  try { return JSON.parse(text); } catch (e) {
    throw new LoadError(file, `invalid JSON (${e instanceof Error ? e.message : String(e)})`);
  }
}

/** Field checks of one JSON document: each method returns the value at `path` (dotted, for messages)
 * or throws a LoadError naming the file and the field. */
export class Fields {
  constructor(readonly file: string) {}

  fail(path: string, problem: string): never { throw new LoadError(this.file, `${path} ${problem}`); }

  object(v: unknown, path: string): Record<string, unknown> {
    if (typeof v !== "object" || v === null || Array.isArray(v)) this.fail(path, `must be an object, not ${show(v)}`);
    return v as Record<string, unknown>;
  }

  array(v: unknown, path: string, len?: { min?: number; max?: number; exactly?: number }): unknown[] {
    if (!Array.isArray(v)) this.fail(path, `must be a list, not ${show(v)}`);
    if (len?.exactly !== undefined && v.length !== len.exactly) this.fail(path, `must hold ${len.exactly} entries, not ${v.length}`);
    if (len?.min !== undefined && v.length < len.min) this.fail(path, `must hold at least ${len.min} entries, not ${v.length}`);
    if (len?.max !== undefined && v.length > len.max) this.fail(path, `holds ${v.length} entries, at most ${len.max} allowed`);
    return v;
  }

  /** A finite number within [min, max] (bounds optional; `above`: strictly greater). */
  number(v: unknown, path: string, r: { min?: number; max?: number; above?: number } = {}): number {
    if (typeof v !== "number" || !Number.isFinite(v)) this.fail(path, `must be a finite number, not ${show(v)}`);
    if (r.min !== undefined && v < r.min) this.fail(path, `must be ≥ ${r.min}, not ${show(v)}`);
    if (r.above !== undefined && !(v > r.above)) this.fail(path, `must be > ${r.above}, not ${show(v)}`);
    if (r.max !== undefined && v > r.max) this.fail(path, `must be ≤ ${r.max}, not ${show(v)}`);
    return v;
  }

  /** An integer within [min, max] (default min 0: a count or an index). */
  integer(v: unknown, path: string, min = 0, max = Number.MAX_SAFE_INTEGER): number {
    if (typeof v !== "number" || !Number.isInteger(v)) this.fail(path, `must be an integer, not ${show(v)}`);
    if (v < min || v > max) this.fail(path, max === Number.MAX_SAFE_INTEGER ? `must be ≥ ${min}, not ${show(v)}` : `must be in ${min}..${max}, not ${show(v)}`);
    return v;
  }

  numbers(v: unknown, path: string, len?: number): number[] {
    const a = this.array(v, path, len === undefined ? undefined : { exactly: len });
    return a.map((x, i) => this.number(x, `${path}[${i}]`));
  }

  vec3(v: unknown, path: string): [number, number, number] { return this.numbers(v, path, 3) as [number, number, number]; }

  boolean(v: unknown, path: string): boolean {
    if (typeof v !== "boolean") this.fail(path, `must be true or false, not ${show(v)}`);
    return v;
  }

  string(v: unknown, path: string): string {
    if (typeof v !== "string") this.fail(path, `must be a string, not ${show(v)}`);
    return v;
  }

  oneOf<T extends string>(v: unknown, path: string, choices: readonly T[]): T {
    if (typeof v !== "string" || !(choices as readonly string[]).includes(v)) this.fail(path, `must be one of ${choices.join(", ")}, not ${show(v)}`);
    return v as T;
  }

  /** A file name relative to the document's folder: letters, digits, `._-/`, no `..`, no leading `/`. */
  fileName(v: unknown, path: string): string {
    const s = this.string(v, path);
    if (!/^[A-Za-z0-9_.\-/]+$/.test(s) || s.startsWith("/") || s.split("/").includes("..")) {
      this.fail(path, `must be a file name inside the data folder, not ${show(s)}`);
    }
    return s;
  }

  /** A sha256 digest (64 lower-case hex digits). */
  sha256(v: unknown, path: string): string {
    const s = this.string(v, path);
    if (!/^[0-9a-f]{64}$/.test(s)) this.fail(path, `must be a sha256 digest (64 hex digits), not ${show(s)}`);
    return s;
  }
}

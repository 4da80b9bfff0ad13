// A mesh piece (scene.ts Piece) of the given triangles, with zeroed vertices, for the unit tests.
import type { Piece } from "../../src/scene";

export function piece(faces: number[][]): Piece {
  const nVerts = Math.max(...faces.flat()) + 1;
  const prims = new Uint32Array(4 * faces.length);
  faces.forEach((f, t) => prims.set(f, 4 * t));
  return { wverts: new Float32Array(20 * nVerts), nVerts, prims, nPrims: faces.length };
}

"""Bad vertices in user input (scene files, mesh files): counted per object, handled, reported once.

- A vertex that is not finite (NaN, ±inf, or too large for the GPU's float32, |x| > 3.4e38) has no
  position: it is dropped together with every primitive that uses it (the point itself, the segments
  or triangles touching it); the other vertices are renumbered.
- A vertex outside the valid radii 1.01 <= r <= 500 (inside the horizon's neighbourhood or beyond the
  tables) is kept: the renderer draws each primitive up to the boundary of the valid region and
  nothing beyond it, as it does for any object straddling that boundary.

Both counts go into one line per object (an InputWarning, printed by the CLI as
`bhraster: warning: ...`); an object with nothing left to draw is left out of the scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import R_MAX, R_MIN

FLOAT32_MAX = float(np.finfo(np.float32).max)


def unusable_vertices(positions: np.ndarray) -> np.ndarray:
    """(N,) bool: rows of the (N, 3) world positions (units of a) that are NaN, ±inf or beyond float32."""
    p = np.asarray(positions, dtype=np.float64).reshape(len(positions), -1)
    with np.errstate(invalid="ignore"):
        return ~np.all(np.isfinite(p) & (np.abs(p) <= FLOAT32_MAX), axis=1)


def outside_domain(positions: np.ndarray) -> np.ndarray:
    """(N,) bool: finite rows of the (N, 3) world positions with r = |P| outside R_MIN <= r <= R_MAX."""
    p = np.asarray(positions, dtype=np.float64).reshape(len(positions), -1)
    ok = ~unusable_vertices(p)
    r = np.full(len(p), np.nan)
    r[ok] = np.linalg.norm(p[ok], axis=1)  # |x| <= 3.4e38: the squares stay finite in float64
    return ok & ~((r >= R_MIN) & (r <= R_MAX))


@dataclass
class Cleaned:
    """Result of `drop_unusable`: the kept vertex mask (over the input rows), the kept primitive mask,
    the renumbered primitives and the counts that go into the report."""

    keep_vertex: np.ndarray
    keep_prim: np.ndarray
    primitives: np.ndarray | None
    n_vertices: int
    n_dropped: int
    n_prims: int
    n_prims_dropped: int


def drop_unusable(positions: np.ndarray, primitives: np.ndarray | None = None) -> Cleaned:
    """Drop unusable vertices (see unusable_vertices) of (N, 3) positions with the primitives using
    them. primitives: (M, k) vertex indices (segments k = 2, triangles k = 3), or None for points
    (each vertex its own primitive). Indices are assumed valid (checked by the object afterwards;
    out-of-range ones are left as they are so that its error message names them)."""
    n = len(positions)
    bad = unusable_vertices(positions) if n else np.zeros(0, bool)
    if primitives is None:
        return Cleaned(~bad, ~bad, None, n, int(bad.sum()), n, int(bad.sum()))
    prims = np.asarray(primitives)
    if not bad.any() or prims.size == 0 or prims.dtype.kind not in "iu" or prims.ndim != 2:
        return Cleaned(~bad, np.ones(len(prims), bool), prims, n, int(bad.sum()), len(prims), 0)
    valid = (prims >= 0) & (prims < n)
    touches = np.any(valid & bad[np.clip(prims, 0, max(n - 1, 0))], axis=1)
    new_index = np.cumsum(~bad) - 1
    kept = prims[~touches]
    kept_valid = (kept >= 0) & (kept < n)
    renumbered = np.where(kept_valid, new_index[np.clip(kept, 0, max(n - 1, 0))], kept)
    return Cleaned(~bad, ~touches, renumbered, n, int(bad.sum()), len(prims), int(touches.sum()))


def report(where: str, c: Cleaned, outside: int, kind: str, moving: bool = False) -> str | None:
    """The one-line report of an object (None when every vertex is fine). kind: 'points', 'lines' or
    'mesh' (names the primitives)."""
    noun = {"points": "points", "lines": "segments", "mesh": "triangles"}[kind]
    parts = []
    if c.n_dropped:
        if kind == "points":
            parts.append(f"{_count(c.n_dropped, c.n_vertices, 'point')} not finite (NaN, inf or beyond "
                         f"float32), dropped")
        else:
            parts.append(f"{_count(c.n_dropped, c.n_vertices, 'vertex')} not finite (NaN, inf or beyond "
                         f"float32), dropped with the {c.n_prims_dropped} of {c.n_prims} {noun} using them")
    if outside:
        when = " at t = 0" if moving else ""
        what = "not drawn" if kind == "points" else f"{noun} drawn only up to that boundary"
        parts.append(f"{_count(outside, c.n_vertices - c.n_dropped, 'point' if kind == 'points' else 'vertex')} "
                     f"outside {R_MIN} <= r <= {R_MAX:g}{when} ({what})")
    if not parts:
        return None
    text = f"{where}: " + "; ".join(parts)
    if c.n_prims - c.n_prims_dropped == 0:
        text += "; nothing is left to draw, the object is left out"
    return text


def _count(n: int, total: int | None, noun: str) -> str:
    """'1 of 5 vertices is', '3 of 5 vertices are' (total None: '3 vertices are')."""
    plural = {"vertex": "vertices", "point": "points"}[noun] if (n if total is None else total) != 1 else noun
    of = "" if total is None else f" of {total}"
    verb = "is" if n == 1 else "are"
    return f"{n}{of} {plural} {verb}"

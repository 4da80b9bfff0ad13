"""A small bounding-volume hierarchy (median split on the longest axis of the centroids), numba.

Nodes are stored flat: `lo`, `hi` (N, 3) boxes; `left`, `right` children (-1 at a leaf); `start`,
`count` the leaf's range in `order` (the primitive permutation).
"""

from __future__ import annotations

import numba as nb
import numpy as np

LEAF_SIZE = 4


@nb.njit(cache=True)
def _build(blo, bhi, cen, leaf_size):
    n = blo.shape[0]
    max_nodes = max(1, 2 * n)
    lo = np.empty((max_nodes, 3))
    hi = np.empty((max_nodes, 3))
    left = -np.ones(max_nodes, np.int64)
    right = -np.ones(max_nodes, np.int64)
    start = np.zeros(max_nodes, np.int64)
    count = np.zeros(max_nodes, np.int64)
    order = np.arange(n)
    stack = np.empty((max_nodes, 3), np.int64)  # node, begin, end
    sp = 0
    stack[0, 0] = 0
    stack[0, 1] = 0
    stack[0, 2] = n
    sp = 1
    n_nodes = 1
    while sp > 0:
        sp -= 1
        node, b, e = stack[sp, 0], stack[sp, 1], stack[sp, 2]
        for k in range(3):
            lo[node, k] = np.inf
            hi[node, k] = -np.inf
        clo = np.full(3, np.inf)
        chi = np.full(3, -np.inf)
        for i in range(b, e):
            p = order[i]
            for k in range(3):
                lo[node, k] = min(lo[node, k], blo[p, k])
                hi[node, k] = max(hi[node, k], bhi[p, k])
                clo[k] = min(clo[k], cen[p, k])
                chi[k] = max(chi[k], cen[p, k])
        if e - b <= leaf_size:
            start[node] = b
            count[node] = e - b
            continue
        axis = 0
        ext = chi - clo
        if ext[1] > ext[axis]:
            axis = 1
        if ext[2] > ext[axis]:
            axis = 2
        keys = np.empty(e - b)
        for i in range(b, e):
            keys[i - b] = cen[order[i], axis]
        perm = np.argsort(keys)
        seg = order[b:e].copy()
        for i in range(e - b):
            order[b + i] = seg[perm[i]]
        m = (b + e) // 2
        l_node = n_nodes
        r_node = n_nodes + 1
        n_nodes += 2
        left[node] = l_node
        right[node] = r_node
        stack[sp, 0] = l_node
        stack[sp, 1] = b
        stack[sp, 2] = m
        sp += 1
        stack[sp, 0] = r_node
        stack[sp, 1] = m
        stack[sp, 2] = e
        sp += 1
    return lo[:n_nodes], hi[:n_nodes], left[:n_nodes], right[:n_nodes], start[:n_nodes], count[:n_nodes], order


class BVH:
    """BVH over primitive boxes (blo, bhi: (P, 3)). Empty input gives a single empty leaf."""

    def __init__(self, blo: np.ndarray, bhi: np.ndarray, leaf_size: int = LEAF_SIZE):
        blo = np.ascontiguousarray(blo, np.float64).reshape(-1, 3)
        bhi = np.ascontiguousarray(bhi, np.float64).reshape(-1, 3)
        if len(blo) == 0:
            self.lo = np.full((1, 3), np.inf)
            self.hi = np.full((1, 3), -np.inf)
            self.left = -np.ones(1, np.int64)
            self.right = -np.ones(1, np.int64)
            self.start = np.zeros(1, np.int64)
            self.count = np.zeros(1, np.int64)
            self.order = np.zeros(0, np.int64)
            return
        cen = 0.5 * (blo + bhi)
        (self.lo, self.hi, self.left, self.right, self.start, self.count,
         self.order) = _build(blo, bhi, cen, leaf_size)

    @property
    def arrays(self):
        return self.lo, self.hi, self.left, self.right, self.start, self.count, self.order

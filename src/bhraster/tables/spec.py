"""What a table set is made of: per image order, the ψ grid, the auxiliary grid and the angle map."""

import hashlib
import json
from dataclasses import asdict, dataclass

from ..errors import InputError
from .coords import AngleMap, RadialMap

#: Bump when the file layout changes.  The cache key also hashes the source of everything that
#: determines the numbers (solver, coordinate maps, residuals), so a code change never reuses
#: stale tables.
FORMAT_VERSION = 1
_KEY_SOURCES = ("physics/carlson.py", "physics/orbits.py", "physics/solver.py",
                "tables/coords.py", "tables/residuals.py", "tables/build.py")


def _source_digest() -> str:
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for rel in _KEY_SOURCES:
        h.update((root / rel).read_bytes())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class OrderSpec:
    """Grids of one image order. Shapes are (n_p, n_phi, n_v): texture width, height, depth."""

    order: int
    psi_shape: tuple
    aux_shape: tuple
    angle_c0: float
    angle_c1: float
    angle_a: float = 0.0
    angle_e: float = 0.0
    radial_e: float = 0.0

    @property
    def radial_map(self) -> RadialMap:
        return RadialMap(self.radial_e)

    @property
    def angle_map(self) -> AngleMap:
        return AngleMap(self.angle_c0, self.angle_c1, self.angle_a, self.angle_e)

    def nbytes(self) -> int:
        n_psi = self.psi_shape[0] * self.psi_shape[1] * self.psi_shape[2]
        n_aux = self.aux_shape[0] * self.aux_shape[1] * self.aux_shape[2]
        return 4 * n_psi + 16 * n_aux


@dataclass(frozen=True)
class TableSpec:
    """A set of order tables; `key()` names its cache file."""

    name: str
    orders: tuple  # of OrderSpec

    def key(self) -> str:
        blob = json.dumps({"v": FORMAT_VERSION, "src": _source_digest(),
                           "orders": [asdict(o) for o in self.orders]}, sort_keys=True)
        return f"{self.name}-{hashlib.sha256(blob.encode()).hexdigest()[:16]}"

    def nbytes(self) -> int:
        return sum(o.nbytes() for o in self.orders)

    def order(self, k: int) -> OrderSpec:
        for o in self.orders:
            if o.order == k:
                return o
        raise KeyError(k)


def _o(k, psi, aux, c0, c1, a=0.0, e=0.0, radial_e=0.0):
    return OrderSpec(k, tuple(psi), tuple(aux), c0, c1, a, e, radial_e)


# Presets.  "default": the renderer's tables (orders 0, 1; ≤ 32 MB); "small" (≈ 8.4 MiB, the web
# page's) and "large" (≈ 85 MiB) show the convergence in `bhraster tables report`; "test": tiny and
# quick, for the test-suite; "orders23": the tables of orders 2 and 3, added to any size that asks
# for them.  Grid sizes and maps were chosen from the interpolation error along each axis separately
# and checked with `bhraster tables report` (docs/tables.md has the measured errors).
PRESETS = {
    "default": [
        _o(0, (120, 200, 210), (64, 64, 64), 0.0, 0.0, 0.4, 0.0, 0.55),
        _o(1, (100, 110, 126), (48, 48, 48), 0.0, 0.0, 0.5, 0.4, 0.3),
    ],
    "small": [
        _o(0, (76, 126, 132), (48, 48, 48), 0.0, 0.0, 0.4, 0.0, 0.55),
        _o(1, (64, 70, 80), (32, 32, 32), 0.0, 0.0, 0.5, 0.4, 0.3),
    ],
    "large": [
        _o(0, (168, 280, 294), (96, 96, 96), 0.0, 0.0, 0.4, 0.0, 0.55),
        _o(1, (140, 154, 176), (64, 64, 64), 0.0, 0.0, 0.5, 0.4, 0.3),
    ],
    "test": [
        _o(0, (44, 56, 48), (24, 24, 24), 0.0, 0.0, 0.6, 0.0, 0.7),
        _o(1, (32, 32, 32), (16, 16, 16), 0.0, 0.0, 0.5, 0.0),
    ],
    # "test-graded": as small as "test", with the per-axis grading of the sizes above; the table tests
    # check its accuracy (the renderer's tests keep "test", whose error pattern their thresholds know)
    "test-graded": [
        _o(0, (36, 56, 64), (24, 24, 24), 0.0, 0.0, 0.4, 0.0, 0.55),
        _o(1, (28, 30, 34), (16, 16, 16), 0.0, 0.0, 0.5, 0.4, 0.3),
    ],
    "orders23": [
        _o(2, (48, 48, 48), (32, 32, 32), 0.0, 0.0, 0.5, 0.0),
        _o(3, (40, 40, 40), (32, 32, 32), 0.0, 0.0, 0.5, 0.0),
    ],
}


def preset(size: str, orders=(0, 1)) -> TableSpec:
    """TableSpec of a named size restricted to the given orders (orders 2, 3 from "orders23")."""
    pool = {o.order: o for o in PRESETS["orders23"]}
    if size not in PRESETS:
        raise InputError(f"unknown table size {size!r} (known: "
                         f"{', '.join(k for k in PRESETS if k != 'orders23')})")
    pool.update({o.order: o for o in PRESETS[size]})
    missing = [k for k in orders if k not in pool]
    if missing:
        raise InputError(f"no table preset for image orders {missing} (available: 0-3)")
    return TableSpec(size, tuple(pool[k] for k in sorted(set(orders))))

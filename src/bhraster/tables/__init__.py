"""Precomputed projection tables: per image order, ψ and the auxiliary ray quantities on grids in
table coordinates (see coords.py), stored as float32 3D textures, built once and cached.

    ts = get_tables(orders=(0, 1))          # default size, built on first use (≈ 1 min)
    ts[0].psi, ts[0].aux, ts[0].map_uniform()
"""

from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..wgsl_layout import pack_struct, shader_text, struct_layout
from .coords import RADIAL_HI, RADIAL_LO
from .spec import OrderSpec, TableSpec, preset
from .store import TableFileError, cache_dir, read_tables, write_tables

__all__ = ["get_tables", "lookup_wgsl", "TableSet", "OrderTable", "TableFileError", "preset"]


_LOOKUP_WGSL = shader_text("lookup.wgsl")
_TABLE_MAP = struct_layout("TableMap", _LOOKUP_WGSL)


@dataclass
class OrderTable:
    """Tables of one image order: psi (n_v, n_φ, n_p) r32float, aux (m_v, m_φ, m_p, 4) rgba32float."""

    spec: OrderSpec
    psi: np.ndarray
    aux: np.ndarray

    def map_uniform(self) -> bytes:
        """The WGSL `TableMap` block of lookup.wgsl (grid sizes and coordinate maps), packed by field name."""
        n = self.spec.psi_shape
        m = self.spec.aux_shape
        am = self.spec.angle_map
        return pack_struct(_TABLE_MAP, _LOOKUP_WGSL, psi_size=[n[0] - 1, n[1] - 1, n[2] - 1, self.spec.order],
                           aux_size=[m[0] - 1, m[1] - 1, m[2] - 1, 0.0],
                           angle=[1.0 - am.c0 - am.c1, am.c0, am.c1, 0.0], angle2=[am.a / (2 * np.pi), am.e / np.pi],
                           radial=[RADIAL_LO, 1.0 / (RADIAL_HI - RADIAL_LO), self.spec.radial_e / np.pi, 0.0])


@dataclass
class TableSet:
    """The tables of several image orders: `ts[k]` is the OrderTable of order k (`k in ts`, `ts.orders`);
    spec: their grids, path: the cache file they came from, meta: its build metadata."""

    spec: TableSpec
    tables: dict
    path: object = None
    meta: dict = None

    @property
    def orders(self):
        return tuple(sorted(self.tables))

    def __getitem__(self, k) -> OrderTable:
        return self.tables[k]

    def __contains__(self, k):
        return k in self.tables

    def nbytes(self):
        """Bytes of all the tables (ψ and auxiliary grids of every order)."""
        return sum(t.psi.nbytes + t.aux.nbytes for t in self.tables.values())


def _assemble(spec, arrays, path=None, meta=None):
    tables = {}
    for o in spec.orders:
        psi = arrays.get(f"psi{o.order}")
        aux = arrays.get(f"aux{o.order}")
        if psi is None or aux is None or psi.shape != tuple(reversed(o.psi_shape)) or \
                aux.shape != tuple(reversed(o.aux_shape)) + (4,):
            raise TableFileError(f"{path}: table arrays of order {o.order} are missing or have "
                                 f"the wrong shape")
        tables[o.order] = OrderTable(o, psi, aux)
    return TableSet(spec, tables, path, meta)


def table_path(spec: TableSpec):
    return cache_dir() / f"{spec.key()}.bhtab"


def get_tables(orders=(0, 1), size="default", rebuild=False, show_progress=True, log=None):
    """Load the cached tables of (at least) these orders and size, building and caching them if
    needed.  Orders ⊆ {0, 1} share the file of orders 0 and 1; any of 2, 3 loads orders 0-3.

    A corrupt or foreign cache file is reported in one line (through `log`, default stderr) and
    rebuilt.
    """
    import sys

    from .build import build_tables

    # one file per size for orders 0-1 (and one for 0-3): a request for a subset reuses it
    orders = (0, 1) if set(orders) <= {0, 1} else (0, 1, 2, 3)
    spec = preset(size, orders)
    path = table_path(spec)
    if path.exists() and not rebuild:
        try:
            arrays, meta = read_tables(path, spec.key())
            return _assemble(spec, arrays, path, meta)
        except TableFileError as exc:
            (log or (lambda m: print(m, file=sys.stderr)))(f"bhraster: {exc}; rebuilding")
    arrays, meta = build_tables(spec, show_progress=show_progress)
    write_tables(path, spec.key(), arrays, meta)
    return _assemble(spec, arrays, path, meta)


def load_table_file(path, size="default", orders=(0, 1)):
    """Load a specific table file (raises TableFileError)."""
    spec = preset(size, orders)
    arrays, meta = read_tables(path, spec.key())
    return _assemble(spec, arrays, path, meta)


def lookup_wgsl() -> str:
    """WGSL source declaring TableMap, RayLookup and ray_lookup() (see lookup.wgsl)."""
    return resources.files(__package__).joinpath("lookup.wgsl").read_text()

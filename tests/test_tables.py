"""Projection tables: accuracy on a small table against the exact solver, the GPU arithmetic
replica, and the file format's defences (truncated, bit-flipped, foreign files)."""


import numpy as np
import pytest

from bhraster.physics import solve_rays
from bhraster.tables import TableFileError, get_tables, load_table_file, table_path
from bhraster.tables.coords import AngleMap, radial_forward, radial_inverse
from bhraster.tables.interp import lookup, trilinear
from bhraster.tables.report import order_errors, sample_points
from bhraster.tables.store import read_tables, write_tables


@pytest.fixture(scope="module")
def tables():
    return get_tables(orders=(0, 1), size="test-graded", show_progress=False)


def test_coordinate_maps_invert():
    x = np.linspace(0, 1, 101)
    assert np.allclose(radial_forward(radial_inverse(x)), x, atol=1e-12)
    assert radial_inverse(0.0) == pytest.approx(1.01) and radial_inverse(1.0) == pytest.approx(500)
    am = AngleMap(0.3, 0.2, 0.5, 0.1)
    s = np.linspace(0, 1, 57)
    assert np.allclose(am.forward(am.inverse(s)), s, atol=1e-9)  # √x end: bisection resolution
    assert np.all(np.diff(am.inverse(s)) > 0)


def test_trilinear_is_exact_for_trilinear_functions():
    """A function linear in each coordinate must be reproduced to float32 rounding."""
    nz, ny, nx = 5, 7, 9
    z, y, x = np.meshgrid(np.linspace(0, 1, nz), np.linspace(0, 1, ny), np.linspace(0, 1, nx),
                          indexing="ij")
    f = (1 + 2 * x) * (3 - y) * (0.5 + z)
    rng = np.random.default_rng(0)
    c = rng.random((3, 1000)).astype(np.float32)
    got = trilinear(f.astype(np.float32), c[0], c[1], c[2])
    want = (1 + 2 * c[0]) * (3 - c[1]) * (0.5 + c[2])
    assert np.max(np.abs(got - want)) < 2e-5


def test_small_table_accuracy(tables):
    """Thresholds for the 'test-graded' size (36×56×64 and 28×30×34 ψ grids, under 1 MB): the same code path as the default
    tables, whose figures are in docs/tables.md (`bhraster tables report`)."""
    p, phi, v = sample_points(40_000, seed=3)
    e0 = order_errors(tables[0], p, phi, v)
    e1 = order_errors(tables[1], p, phi, v)
    # measured on this sample: ψ max 0.046°/0.060°, mean+3σ 0.024°/0.023° (orders 0/1)
    assert e0["psi"]["mean_3sigma"] < 0.035 and e0["psi"]["max"] < 0.08
    assert e1["psi"]["mean_3sigma"] < 0.035 and e1["psi"]["max"] < 0.1
    for e in (e0, e1):
        assert e["gamma"]["mean_3sigma"] < 0.4
        assert e["length"]["mean_3sigma"] < 2e-3
        assert e["time"]["mean_3sigma"] < 1e-2
        assert e["magnification"]["mean_3sigma"] < 0.05


def test_lookup_matches_exact_at_grid_nodes(tables):
    """At grid nodes interpolation returns the stored exact values (up to float32 rounding)."""
    from bhraster.tables.build import grid_nodes

    t = tables[1]
    p, phi, v = grid_nodes(t.spec.psi_shape, t.spec.angle_map, t.spec.radial_map)
    sl = (slice(3, 6), slice(5, 9), slice(7, 10))
    p, phi, v = p[sl].ravel(), phi[sl].ravel(), v[sl].ravel()
    got = lookup(t, p, phi, v)["psi"]
    want = solve_rays(p, phi, v, 1).psi
    assert np.max(np.abs(got - want)) < 2e-6


def test_outside_radii_give_nan(tables):
    r = lookup(tables[0], [1.0, 600.0, 5.0], [1.0, 1.0, 1.0], [10.0, 10.0, 0.5])
    assert np.all(np.isnan(r["psi"]))


def test_cached_file_reloads_identically(tables):
    again = get_tables(orders=(0, 1), size="test-graded", show_progress=False)
    assert again.path == tables.path
    assert np.array_equal(again[0].psi, tables[0].psi)
    assert np.array_equal(again[1].aux, tables[1].aux)


def _copy_table(tables, tmp_path):
    data = table_path(tables.spec).read_bytes()
    path = tmp_path / "t.bhtab"
    path.write_bytes(data)
    return path, data


def test_truncated_file_is_reported(tables, tmp_path):
    path, data = _copy_table(tables, tmp_path)
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(TableFileError, match="truncated"):
        load_table_file(path, size="test-graded")


def test_bit_flip_is_reported(tables, tmp_path):
    path, data = _copy_table(tables, tmp_path)
    flipped = bytearray(data)
    flipped[-1000] ^= 0x10
    path.write_bytes(bytes(flipped))
    with pytest.raises(TableFileError, match="checksum"):
        load_table_file(path, size="test-graded")


def test_foreign_file_is_reported(tmp_path):
    path = tmp_path / "x.bhtab"
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 100)
    with pytest.raises(TableFileError, match="not a bhraster table file"):
        read_tables(path)


def test_corrupt_cache_is_rebuilt_with_one_line(tables, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BHRASTER_CACHE_DIR", str(tmp_path))
    good = table_path(tables.spec)
    target = table_path(tables.spec)
    assert str(target).startswith(str(tmp_path))
    target.parent.mkdir(parents=True)
    target.write_bytes(b"BHRASTER-TABLES\n" + b"\xff" * 64)
    messages = []
    ts = get_tables(orders=(0, 1), size="test-graded", show_progress=False, log=messages.append)
    assert len(messages) == 1 and "rebuilding" in messages[0] and "\n" not in messages[0]
    assert np.array_equal(ts[0].psi, tables[0].psi)
    # no temporary files left behind by the atomic write
    assert sorted(p.name for p in target.parent.iterdir()) == [target.name]
    del good


def test_atomic_write_leaves_no_partial_file(tmp_path):
    path = tmp_path / "a.bhtab"

    class Boom(np.ndarray):
        pass

    bad = {"x": np.zeros(3, np.float32), "y": object()}
    with pytest.raises(Exception):
        write_tables(path, "k", bad, {})
    assert not path.exists() and list(tmp_path.iterdir()) == []

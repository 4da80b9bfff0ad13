"""The ground-truth metric of `bhraster compare` (bhraster.raytrace.compare) on synthetic masks whose
answer is known, and the ray tracer's sub-sample coverage against shapes of known area.

The reference is given as the tracer gives it: per pixel the 4 × 4 sub-samples of
tracer.subsample_offsets, here of an analytic shape; the rasterizer's mask samples the pixel centres."""

from __future__ import annotations

import numpy as np
import pytest

from bhraster.raytrace.compare import (OFFSET_REACH_PX, ambiguous, crossings, edge_distances, mask_metrics,
                                       reference_class, signed_offsets)
from bhraster.raytrace.tracer import COVERAGE_N, subsample_offsets

H, W = 180, 320
N = COVERAGE_N
YY, XX = np.mgrid[0:H, 0:W]


def _reference(inside):
    """(coverage, centre, subsamples) of the shape inside(x, y) -> bool (image pixel coordinates, pixel i
    covers [i, i + 1))."""
    off = subsample_offsets(N)  # [b, a] -> (x, y)
    s = inside(XX[:, :, None, None] + off[..., 0], YY[:, :, None, None] + off[..., 1])  # [row, col, b, a]
    return s.mean(axis=(2, 3)), inside(XX + 0.5, YY + 0.5), s.transpose(0, 2, 1, 3).reshape(H * N, W * N)


def _raster(inside):
    return inside(XX + 0.5, YY + 0.5)


def _disc(R, x0=160.3, y0=90.7):
    return lambda x, y: np.hypot(x - x0, y - y0) < R


def test_subsample_offsets_are_stratified_with_distinct_coordinates():
    off = subsample_offsets(4).reshape(-1, 2)
    cells = np.floor(off * 4).astype(int)
    assert len({tuple(c) for c in cells}) == 16  # one sample in each cell of the 4 × 4 grid
    assert len(np.unique(off[:, 0])) == 16 and len(np.unique(off[:, 1])) == 16
    assert np.all((off > 0) & (off < 1)) and np.allclose(off.mean(axis=0), 0.5)


@pytest.mark.parametrize("R", [12.0, 40.0])
@pytest.mark.parametrize("dR", [-0.3, 0.0, 0.1, 0.3])
def test_signed_offset_of_a_grown_disc(R, dR):
    """A disc of radius R + dR against the reference's disc of radius R: the rasterizer's object is
    larger by dR all round, and the signed mean offset says so to within 0.05 px (sub-pixel: the
    pixel-grid distances alone cannot tell 0.1 from 0.3)."""
    cov, cen, sub = _reference(_disc(R))
    m = mask_metrics(_raster(_disc(R + dR)), cov, cen, sub, N)
    assert abs(m["edge_offset_mean_px"] - dR) <= 0.05, m
    assert m["edge_offset_far_share"] == 0.0 and m["edge_offset_crossings"] > 4 * R


def test_signed_offset_of_a_shifted_disc_is_zero_and_the_edges_see_it():
    """Moved sideways by 0.6 px, a disc is too large on one side and too small on the other: the signed
    mean cancels (negative control of the sign: the one-sided offsets are ±0.6·|cos|, mean ±0.38)."""
    cov, cen, sub = _reference(_disc(30.0))
    mr = _raster(_disc(30.0, x0=160.9))
    off = signed_offsets(mr, sub, N)
    x, _ = crossings(mr)
    assert abs(off.mean()) <= 0.02
    assert off[x > 161].mean() > 0.3 and off[x < 160].mean() < -0.3
    m = mask_metrics(mr, cov, cen, sub, N)
    assert m["class_diff"] > 0.0 and m["edge_max_px"] == 1.0


def test_signed_offset_of_thin_lines():
    """A tilted band 1.02 px wide (a lattice line): the same band gives ~0; one 0.6 px wider (0.3 on each
    side) gives +0.3; one narrower than a pixel reads short of its offset; crossings of a band that the
    reference does not have at all are farther than the reach and left out."""
    nx, ny = np.cos(0.3), np.sin(0.3)
    band = lambda w, c=0.0: (lambda x, y: np.abs((x - 160) * nx + (y - 90) * ny - c) < w / 2)
    cov, cen, sub = _reference(band(1.02))
    assert abs(mask_metrics(_raster(band(1.02)), cov, cen, sub, N)["edge_offset_mean_px"]) <= 0.03
    assert abs(mask_metrics(_raster(band(1.62)), cov, cen, sub, N)["edge_offset_mean_px"] - 0.3) <= 0.05
    # drawn narrower than a pixel (0.62 px: runs of 0 or 1 pixel), the band reads 1 px wide where drawn:
    # −0.07 instead of −0.2 (the limitation in docs/ground-truth.md), the rows it misses in class_diff
    m = mask_metrics(_raster(band(0.62)), cov, cen, sub, N)
    assert -0.12 <= m["edge_offset_mean_px"] <= -0.03 and m["class_diff"] > 0.001, m
    two = lambda x, y: band(1.02)(x, y) | band(1.02, c=40.0)(x, y)
    m = mask_metrics(_raster(two), cov, cen, sub, N)
    assert abs(m["edge_offset_mean_px"]) <= 0.03 and 0.4 < m["edge_offset_far_share"] < 0.6
    assert OFFSET_REACH_PX < 40.0


def test_ambiguous_pixels_are_left_out_of_the_edge_maximum():
    """A gap 0.3 px wide between two half-planes, through the pixel centres of column 100: the reference's
    coverage there is ~0.7 (object, ambiguous), the rasterizer's centre samples see a column of background.
    That one-pixel flip and its neighbours are left out of the edge distances (counted in class_diff);
    a real gap of one pixel (coverage 0, unambiguous) missed by the rasterizer counts (negative control)."""
    gap = lambda lo, hi: (lambda x, y: (x < lo) | (x >= hi))
    cov, cen, sub = _reference(gap(100.35, 100.65))
    amb = ambiguous(cov)
    assert amb[:, 100].all() and amb.sum() == H and reference_class(cov, cen)[:, 100].all()
    m = mask_metrics(_raster(gap(100.35, 100.65)), cov, cen, sub, N)
    assert m["edge_pixels"] == 0 and m["edge_max_px"] == 0.0 and m["edge_max_all_px"] == np.inf
    assert m["ambiguous_share"] == pytest.approx(1.0 / W) and m["ambiguous_edge_share"] == 1.0
    assert m["class_diff"] == pytest.approx(1.0 / W) and m["class_diff_unambiguous"] == 0.0
    cov, cen, sub = _reference(gap(100.0, 101.0))  # a whole-pixel gap: not ambiguous
    m = mask_metrics(np.ones((H, W), bool), cov, cen, sub, N)
    assert m["class_diff_unambiguous"] == pytest.approx(1.0 / W) and m["edge_max_px"] == np.inf


def test_reference_class_and_ambiguity_thresholds():
    cov = np.array([[0.0, 0.1875, 0.25, 0.5, 0.5, 0.75, 0.8125, 1.0]])
    cen = np.array([[False, True, True, True, False, False, False, True]])
    assert reference_class(cov, cen).tolist() == [[False, False, False, True, False, True, True, True]]
    assert ambiguous(cov).tolist() == [[False, False, True, True, True, True, False, False]]


def test_edge_distances_exclude():
    a = np.zeros((20, 20), bool)
    a[5:10, 5:10] = True
    b = np.zeros((20, 20), bool)
    b[5:10, 5:13] = True
    assert edge_distances(a, b).max() == 3.0
    ex = np.zeros((20, 20), bool)
    ex[:, 12] = True  # b's right boundary is left out, the other boundary pixels are counted
    d = edge_distances(a, b, exclude=ex)
    assert 0 < d.max() < 3.0 and len(d) < len(edge_distances(a, b))
    assert len(edge_distances(a, b, exclude=np.ones((20, 20), bool))) == 0


def test_coverage_of_a_sphere_from_the_tracer():
    """The tracer's 4 × 4 coverage of a sphere far from the hole in flat-ish space (viewer at r = 400,
    sphere at r ≈ 300): its total coverage is the disc's area on screen to within a few boundary
    pixels' sub-sample quantisation, the centre rays' count is within the Gauss-circle error, and only
    pixels next to the boundary are refined."""
    import math

    from bhraster.raytrace import raytrace
    from bhraster.scene import Camera, Geometry, Material, Mesh, Scene

    cam = Camera((400.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 20.0, 96, 64)
    P = np.array([100.0, 0.7, 0.3])
    rho = 12.0
    scene = Scene(orders=(0,)).add(Mesh(Geometry.sphere(P, rho, n_lat=96, n_lon=192), Material(temperature=6500.0)))
    res = raytrace(scene, cam, progress=False, coverage=True)
    # angular radius seen from 300 units (the hole bends the rays by ~1/300 rad: a fraction of a pixel)
    alpha = math.asin(rho / np.linalg.norm(cam.position - P))
    f = cam.width / (2.0 * cam.tan_half_fov)
    area = math.pi * (f * math.tan(alpha)) ** 2
    perimeter = 2 * math.pi * f * math.tan(alpha)
    assert abs(res.coverage.sum() - area) < 0.05 * perimeter, (res.coverage.sum(), area)
    assert res.refined.mean() < 0.25 and res.coverage_rays == 16 * res.refined.sum()
    assert np.array_equal(res.coverage[~res.refined], res.geometry[~res.refined].astype(float))
    frac = res.coverage[res.refined]
    assert ((frac > 0) & (frac < 1)).sum() > 0.5 * perimeter


def test_bench_compare_json(bh_renderer, monkeypatch, capsys, tmp_path):
    """`bhraster bench compare --json`: one JSON object with every figure of the metric per scene."""
    import json

    import bhraster.render
    from bhraster.cli.main import main

    monkeypatch.setattr(bhraster.render, "Renderer", lambda: bh_renderer)
    assert main(["bench", "compare", "--scenes", "earth", "--width", "64", "--height", "36", "--json",
                 "--reference-cache", str(tmp_path)]) == 0
    out = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()]
    assert len(out) == 1
    res = json.loads(out[0])
    assert res["width"] == 64 and res["samples_per_side"] == COVERAGE_N and len(res["scenes"]) == 1
    m = res["scenes"][0]
    for key in ("class_diff", "edge_p99_px", "edge_max_px", "ambiguous_share", "edge_offset_mean_px",
                "colour_diff_mean_objects", "raster_seconds", "trace_seconds", "coverage_seconds", "meets_targets"):
        assert key in m, key
    assert m["scene"] == "earth" and m["coverage_rays"] > 0 and m["class_diff"] < 0.01
    assert not m["reference_reused"] and any(tmp_path.iterdir())
    assert main(["bench", "compare", "--scenes", "earth", "--samples", "9"]) == 2
    assert main(["compare", "earth", "--samples", "0"]) == 2
    assert main(["bench", "kerr-shadow", "--width", "0"]) == 2  # (0 is no frame, not the default one)
    assert capsys.readouterr().err.count("bhraster: error:") == 3


def test_reference_store_reuses_and_resumes(tmp_path):
    """The reference cache: a second trace reads everything back (same arrays, reused); with a coverage
    chunk removed (a run cut short) it traces only that chunk again and gives the same coverage; another
    sub-sample count is another key."""
    from bhraster.raytrace import raytrace
    from bhraster.raytrace.cache import ReferenceStore
    from bhraster.raytrace.tracer import CHUNK, ETA, H_STEP
    from bhraster.scene.builtin import BUILTIN

    scene, cam = BUILTIN["earth"](64, 36)
    store = ReferenceStore(tmp_path, scene, cam, N, H_STEP, ETA, CHUNK)
    first = raytrace(scene, cam, progress=False, coverage=True, store=store)
    again = raytrace(scene, cam, progress=False, coverage=True, store=store)
    assert not first.reused and again.reused and first.coverage_rays > 0
    for name in ("image", "geometry", "kind", "coverage", "subsamples"):
        assert np.array_equal(getattr(first, name), getattr(again, name)), name
    chunks = sorted(store.path.glob("cov-*.npz"))
    assert len(chunks) == 1 and (store.path / "centre.npz").is_file()
    chunks[0].unlink()
    resumed = raytrace(scene, cam, progress=False, coverage=True, store=store)
    assert np.array_equal(resumed.coverage, first.coverage) and chunks[0].is_file()
    assert ReferenceStore(tmp_path, scene, cam, 2, H_STEP, ETA, CHUNK).path != store.path

"""`bhraster docs benchmarks [--check]`: the measured figures in the docs pages, generated from the
JSON files that the benchmark commands write into docs/benchmarks/.

A docs page marks each generated table with a pair of comments naming one entry of SECTIONS:

    <!-- begin bench table3 -->
    ... (replaced by the table; do not edit by hand)
    <!-- end bench table3 -->

`bhraster docs benchmarks` rewrites the text between every such pair in docs/*.md from the JSON file
that SECTIONS names, so that a rerun of a benchmark (`bhraster bench ... --json >
docs/benchmarks/FILE.json`) updates its page by one command. `--check` writes nothing and exits with
status 1 if a page differs from what the JSON gives (0 if every page is up to date).
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path
from typing import Callable

from ..atomic import write_atomic
from ..errors import InputError

# ------------------------------------------------------------------------------------------------
# Number formats (one place, so that a table reads the same wherever it is generated)


def _int(x) -> str:
    """An integer with thousands separators: 27188 -> '27,188'."""
    return f"{int(x):,}"


def _fix(x, digits: int) -> str:
    """A number with `digits` decimals."""
    return f"{float(x):.{digits}f}"


def _sig(x) -> str:
    """Three significant digits, as Python's 'g' format writes them: 0.004202 -> '0.0042'."""
    return f"{float(x):.3g}"


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _table(header, rows) -> list[str]:
    """A Markdown table: the header cells, a rule, one line per row."""
    return [_row(header), "|" + "---|" * len(header)] + [_row(r) for r in rows]


# ------------------------------------------------------------------------------------------------
# One function per generated table: the parsed JSON -> Markdown lines


def table3(d: dict) -> list[str]:
    """`bhraster bench --json`: the paper's Table 3 scenes, black hole and flat space (fps = frames
    per second, Mpps = million input primitives per second, ratio = black-hole / flat frame time)."""
    frames = sorted({s["frames"] for s in d["scenes"]})
    orders = sorted({tuple(s["orders"]) for s in d["scenes"]})
    head = (f"{d['device']}, {d['width']}×{d['height']}, medians over "
            f"{', '.join(map(str, frames))} frames, image orders "
            f"{'; '.join(', '.join(map(str, o)) for o in orders)}:")
    rows = [(s["scene"], _int(s["primitives"]), _fix(s["fps"], 2), _fix(s["mpps"], 3),
             _fix(s["flat_fps"], 2), _fix(s["ratio"], 2),
             f"{_int(s['primitives_in'])} → {_int(s['primitives_out'])}", s["subdivision_levels"],
             _fix(s["paper_pc2_fps"], 1) if s.get("paper_pc2_fps") is not None else "–")
            for s in d["scenes"]]
    return [head, ""] + _table(("scene", "primitives", "fps", "Mpps", "flat fps", "black hole / flat",
                                "primitives in → out", "levels", "paper fps"), rows)


def table3_stages(d: dict) -> list[str]:
    """`bhraster bench --json`: the median time of each stage of a frame, black hole / flat (ms)."""
    stages = list(d["scenes"][0]["stage_ms"])
    rows = [[s["scene"]] + [f"{s['stage_ms'][k]:.1f} / {s['flat_stage_ms'][k]:.1f}" for k in stages]
            for s in d["scenes"]]
    return _table(["scene"] + [f"{k} ms" for k in stages], rows)


def solver(d: dict) -> list[str]:
    """`bhraster bench solver --json`: exact solves per second, per image order and quantities."""
    by = {}
    for r in d["results"]:
        by.setdefault(r["order"], {})[r["quantities"]] = r
    rays = sorted({r["rays"] for r in d["results"]})
    head = (f"{d['device']}, {d['threads']} threads, {', '.join(_int(n) for n in rays)} rays per run, "
            "million solves per second:")
    rows = [(k, _fix(q["psi,gamma"]["solves_per_s"] / 1e6, 2), _fix(q["all"]["solves_per_s"] / 1e6, 2))
            for k, q in sorted(by.items())]
    return [head, ""] + _table(("order", "ψ, γ (and b)", "all quantities"), rows)


_ODE_QUANTITIES = (("psi", "ψ", "rad"), ("gamma", "γ", "rad"), ("length", "length", "relative"),
                   ("time", "time", "relative"), ("redshift", "redshift", "relative"),
                   ("magnification", "magnification", "relative"))


def solver_vs_ode(d: dict) -> list[str]:
    """`python -m tests.reference.ode --compare N --json`: the exact solver against the independent
    ODE-shooting reference, largest error per quantity and where it occurs."""
    rows = []
    for key, name, unit in _ODE_QUANTITIES:
        err = d[f"max_abs_{key}"] if unit == "rad" else d[f"max_rel_{key}"]
        worst = d[f"worst_{key}"]
        where = f"({_sig(worst[0])}, {_sig(worst[1])} rad, {_sig(worst[2])}, {int(worst[3])})"
        rows.append((name, f"{float(err):.2g} {unit}" if err else "0", f"{d['limits'][key]:g}",
                     d[f"n_fail_{key}"], where))
    head = (f"{_int(d['n'])} points; the solver took {_fix(d['solver_seconds'], 1)} s, the reference "
            f"{_fix(d['reference_seconds'], 0)} s:")
    return [head, ""] + _table(("quantity", "largest error", "limit", "points over the limit",
                                "where (p, φ, v, k)"), rows)


def tables_build(d: dict) -> list[str]:
    """`bhraster bench tables --json`: a table build in a fresh process, with and without numba's cache."""
    rows = [(label, _fix(d[key]["build_seconds"], 1), _fix(d[key]["process_seconds"], 1),
             _fix(d[key]["cpu_seconds"], 1))
            for key, label in (("fresh", "fresh (numba JIT included)"), ("rebuild", "rebuild (numba cache warm)"))]
    return _table(("run", "build s", "process s", "CPU s"), rows)


_REPORT_QUANTITIES = (("psi", "°"), ("gamma", "°"), ("length", "rel."), ("time", "rel."),
                      ("magnification", "rel."))


def tables_report(d: dict) -> list[str]:
    """`bhraster tables report --json`: table − exact per image order and quantity."""
    rows = [(k, q, _sig(o[q]["max"]), _sig(o[q]["p99"]), _sig(o[q]["mean"]), _sig(o[q]["mean_3sigma"]), unit)
            for k, o in d["orders"].items() for q, unit in _REPORT_QUANTITIES]
    return _table(("order", "quantity", "max", "p99", "mean", "mean + 3σ", "unit"), rows)


def tables_report_photon_sphere(d: dict) -> list[str]:
    """`bhraster tables report --json`: the samples with the viewer or the vertex next to r = 1.5."""
    rows = []
    for k, o in d["orders"].items():
        for key, label in (("photon_sphere_v", "viewer within 0.003 of 1.5"),
                           ("photon_sphere_p", "vertex within 0.003 of 1.5")):
            s = o[key]
            rows.append((k, label, _sig(s["psi"]["max"]), _sig(s["psi"]["p99"]), _sig(s["gamma"]["max"]),
                         _sig(s["length"]["max"]), _sig(s["magnification"]["max"])))
    return _table(("order", "sample", "ψ max", "ψ p99", "γ max", "length max", "magnification max"), rows)


def shadow(d: dict) -> list[str]:
    """`bhraster bench shadow --json`: the shadow's equivalent radius in a bright shell against theory."""
    head = f"{d['device']}, viewer at r = {d['viewer_r']:g} inside a shell of radius {d['shell_r']:g}:"
    rows = [(", ".join(map(str, r["orders"])), f"{r['speed']:g} c", f"{r['width']}×{r['height']}",
             _fix(r["r_eq_px"], 3), _fix(r["r_theory_px"], 3), f"{r['error_pct']:+.4f} %",
             _int(r["primitives_out"]), r["levels"])
            for r in d["results"]]
    return [head, ""] + _table(("orders", "viewer speed", "pixels", "radius px", "theory px", "error",
                                "primitives", "levels"), rows)


def fuzz(d: dict) -> list[str]:
    """`bhraster bench fuzz --json`: fuzzed inputs per loader, loaded, refused in one line, or broken."""
    rows = [(r["loader"], _int(r["cases"]), _int(r["ok"]), _int(r["errors"]), _int(r["failures"]),
             _fix(r["seconds"], 0))
            for r in d["loaders"]]
    return [f"`{d['command']}`; {d['machine']}:", ""] + _table(
        ("loader", "cases", "loaded", "refused (one line)", "broken", "seconds"), rows)


def compare(d: dict) -> list[str]:
    """`bhraster bench compare --json`: the rasterizer against the reference ray tracer per scene."""
    t = d["targets"]
    head = (f"{d['width']}×{d['height']}, orders {', '.join(map(str, d['orders']))}, "
            f"{d['samples_per_side']}×{d['samples_per_side']} reference rays per boundary pixel; targets: classified "
            f"differently ≤ {100 * t['class_diff']:g} %, unambiguous edge p99 ≤ {t['edge_p99_px']:g} px and max ≤ "
            f"{t['edge_max_px']:g} px, |signed mean offset| ≤ {t['edge_offset_abs_px']:g} px:")
    rows = [(m["scene"], f"{100 * m['class_diff']:.3f} % ({100 * m['class_diff_unambiguous']:.3f} %)",
             f"{100 * m['ambiguous_share']:.2f} % ({100 * m['ambiguous_edge_share']:.0f} %)",
             f"{m['edge_p99_px']:.1f} / {m['edge_max_px']:.2f} ({m['edge_max_all_px']:.2f}) px",
             _int(m["edge_pixels_over_2px"]), f"{m['edge_offset_mean_px']:+.3f} px ({_int(m['edge_offset_crossings'])})",
             _fix(m["colour_diff_mean_objects"], 2), "met" if m["meets_targets"] else "not met")
            for m in d["scenes"]]
    return [head, ""] + _table(("scene", "classified differently (unambiguous)", "ambiguous share (of edge pixels)",
                                "edge p99 / max (all) px", "edge pixels over 2 px", "signed mean offset (crossings)",
                                "colour diff, objects", "targets"), rows)


def soak(d: dict) -> list[str]:
    """`bhraster bench soak SCENE --json`, one run per scene: memory and frame time over many frames."""
    rows = []
    for r in d["runs"]:
        rss, buf, ms = r["rss_mib"], r["buffer_bytes"], r["frame_ms"]
        rows.append((r["scene"], _int(r["frames"]), _int(r["warmup"]), _fix(rss["warm"], 1), _fix(rss["end"], 1),
                     f"{rss['growth']:+.2f}", _fix(buf["warm"] / 2**20, 1), f"{buf['growth'] / 2**20:+.2f}",
                     f"{ms['warm']:.1f} / {ms['end']:.1f}", _fix(ms["ratio"], 3)))
    return [f"`{d['command']}`; {d['machine']}:", ""] + _table(
        ("scene", "frames", "warm-up", "resident MiB after warm-up", "at the end", "growth MiB",
         "GPU buffers MiB", "growth MiB", "frame ms after warm-up / end", "ratio"), rows)


def kerr(d: dict) -> list[str]:
    """`bhraster bench kerr --json`: the Kerr two-point solver against the ODE integrator, per spin
    and kind of point."""
    def e(x):
        return "–" if x is None or x != x else f"{float(x):.1e}"

    rows = [(_fix(r["chi"], 3), r["kind"], _int(r["cases"]), _int(r["found"]), _int(r["errors"]),
             _int(r["checked"]),
             e(r["arrival_max_rad"]), e(r["emission_max_rad"]), e(r["redshift_max_rel"]),
             e(r["length_max_rel"]), e(r["time_max_rel"]), _fix(r["seconds_median"], 3))
            for r in d["results"]]
    lines = [f"{_int(d['points_per_spin'])} points per spin, {d['workers']} worker(s), "
             f"{_fix(d['wall_seconds'], 0)} s in all; largest errors of the rays found:", ""] + _table(
        ("χ", "kind of point", "cases", "found", "solver errors", "checked by the ODE", "arrival (rad)",
         "emission (rad)", "redshift (rel.)", "length (rel.)", "time (rel.)", "s per ray (median)"), rows)
    sweep = d.get("worst_emission_vs_ode_tolerance")
    if sweep:
        errs = ", ".join(f"{e['rtol']:.0e}: {float(e['emission']):.1e}" for e in sweep["errors"])
        lines += ["", f"The largest emission error (χ = {sweep['chi']:g}, {sweep['kind']}, order {sweep['order']}, "
                  f"ψ_K = {sweep['phase'] / math.pi:.2f}π) against the ODE's tolerance: {errs} rad."]
    return lines


def kerr_tables(d: dict) -> list[str]:
    """`bhraster bench kerr-tables --json`: the per-viewer Kerr tables against the closed-form solver,
    per spin, viewer inclination and image order."""
    rows = [(_fix(r["chi"], 3), _fix(r["inclination_deg"], 0), str(r["order"]), _int(r["solved"]),
             _fix(100 * r["missing_share"], 1), _fix(100 * r["other_image_share"], 1), _fix(r["px_median"], 3),
             _fix(r["px_p99"], 2), _fix(r["px_max"], 2), f"{r['emission_median_rad']:.1e}",
             f"{r['redshift_median_rel']:.1e}", _fix(r["magnification_median_rel"], 3), _fix(r["build_seconds"], 1),
             _fix(r["table_mib"], 0))
            for r in d["results"]]
    return [f"Viewer at r = {_fix(d['viewer_radius'], 0)}, {d['results'][0]['points']} random points per row, "
            f"{d['workers']} worker(s), {_fix(d['wall_seconds'], 0)} s in all; image errors in pixels of a "
            f"640-pixel, 60° picture ({_fix(d['px_per_rad'], 0)} px/rad):", ""] + _table(
        ("χ", "inclination °", "order", "solved", "missed %", "another image %", "px median", "px p99", "px max",
         "emission median (rad)", "redshift median (rel.)", "magnification median (rel.)", "build s", "MiB"), rows) \
        + _kerr_tables_forward(d)


def _kerr_tables_forward(d: dict) -> list[str]:
    """The forward check's rows of `bench kerr-tables --json` (none in a file written without it)."""
    if "forward" not in d["results"][0]:
        return []
    rows = [(_fix(r["chi"], 3), _fix(r["inclination_deg"], 0), str(r["order"]), _int(r["forward"]["crossings"]),
             _fix(100 * r["forward"]["missing_share"], 1), _fix(100 * r["forward"]["refined_share"], 1),
             _fix(r["forward"]["px_median"], 3), _fix(r["forward"]["px_p99"], 1),
             _fix(100 * r["forward"]["over_1px_share"], 1), _fix(100 * r["forward"]["over_5px_share"], 1),
             _fix(r["forward"]["axis_cone_deg"], 0), _fix(100 * r["forward"]["over_1px_outside_share"], 1),
             _fix(100 * r["forward_tables"]["over_1px_share"], 1))
            for r in d["results"]]
    radii = ", ".join(f"{x:.3g}" for x in d["forward_radii"])
    return ["", f"Forward check: {_int(d['forward_rays'])} rays per spin and inclination, crossing r = {radii}:",
            ""] + _table(("χ", "inclination °", "order", "crossings", "missed %", "refined %", "px median", "px p99",
                          "> 1 px %", "> 5 px %", "cone of > 1 px (° from the axis, p99)", "> 1 px beyond 20° %",
                          "> 1 px %, tables alone"), rows)


def kerr_shadow(d: dict) -> list[str]:
    """`bhraster bench kerr-shadow --json`: the ray tracer's shadow of a spinning hole against the analytic
    critical curve, per spin and inclination."""
    p0 = d["results"][0]["picture"]
    rows = [(_fix(r["chi"], 3), _fix(r["inclination_deg"], 0), f"{r['edge']['tracer_step']['max_abs_px']:.1e}",
             f"{r['edge']['tracer_step']['mean_px']:+.1e}", f"{r['edge']['fine_step']['max_abs_px']:.1e}",
             _int(r["picture"]["dark_pixels"]), _int(r["picture"]["misclassified"]),
             _fix(r["picture"]["r_eq_px"], 3), _fix(r["picture"]["r_theory_px"], 3),
             f"{100 * r['picture']['r_eq_rel']:+.3f}",
             f"{100 * (r['picture']['r_eq_px'] / r['picture']['r_sampled_px'] - 1):+.3f}")
            for r in d["results"]]
    return [f"ZAMO at r = {_fix(d['viewer_radius'], 0)}, {p0['width']}×{p0['height']}, {_fix(d['fov_deg'], 0)}°; "
            f"edge bisected at {d['edge_angles']} position angles; {_fix(d['wall_seconds'], 0)} s in all:",
            ""] + _table(
        ("χ", "inclination °", "edge: largest offset px", "edge: mean offset px", "largest offset, step / 4",
         "dark pixels", "pixels classified otherwise", "r_eq px", "theory px", "r_eq − theory %",
         "r_eq − sampled theory %"), rows)


#: Section name -> (JSON file in docs/benchmarks/, the function that writes its table).
SECTIONS: dict[str, tuple[str, Callable[[dict], list[str]]]] = {
    "table3": ("table3-cpu-lavapipe.json", table3),
    "table3-stages": ("table3-cpu-lavapipe.json", table3_stages),
    "solver": ("solver-cpu.json", solver),
    "solver-vs-ode": ("solver-vs-ode.json", solver_vs_ode),
    "tables-build": ("tables-build-cpu.json", tables_build),
    "tables-report": ("tables-report-orders0123-cpu.json", tables_report),
    "tables-report-photon-sphere": ("tables-report-orders0123-cpu.json", tables_report_photon_sphere),
    "shadow": ("shadow-cpu-lavapipe.json", shadow),
    "fuzz": ("fuzz-cpu.json", fuzz),
    "compare": ("compare-640x360.json", compare),
    "soak": ("soak-cpu-lavapipe.json", soak),
    "kerr": ("kerr-rays-cpu.json", kerr),
    "kerr-tables": ("kerr-tables-cpu.json", kerr_tables),
    "kerr-shadow": ("kerr-shadow-cpu.json", kerr_shadow),
}

_BLOCK = re.compile(r"(<!-- begin bench ([\w-]+) -->\n)(.*?)(<!-- end bench ([\w-]+) -->)", re.S)


def render_page(text: str, bench_dir: Path, page: str = "page") -> str:
    """The Markdown `text` with every marked section regenerated from the JSON files in `bench_dir`.
    An unknown section name, a begin without its end, or a missing or malformed JSON file is an
    InputError naming the page and the section."""
    cache: dict[str, dict] = {}

    def load(name: str) -> dict:
        if name not in cache:
            path = bench_dir / name
            try:
                cache[name] = json.loads(path.read_text(encoding="utf-8"))
            except OSError as e:
                raise InputError(f"{page}: cannot read {path} ({e.strerror})") from None
            except json.JSONDecodeError as e:
                raise InputError(f"{page}: {path} is not valid JSON ({e.msg}, line {e.lineno})") from None
        return cache[name]

    def block(m: re.Match) -> str:
        name, end = m.group(2), m.group(5)
        if name != end:
            raise InputError(f"{page}: section {name!r} ends with the marker of {end!r}")
        if name not in SECTIONS:
            raise InputError(f"{page}: unknown benchmark section {name!r} (known: {', '.join(SECTIONS)})")
        file, make = SECTIONS[name]
        try:
            lines = make(load(file))
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise InputError(f"{page}: {bench_dir / file} lacks what section {name!r} needs "
                             f"({type(e).__name__}: {e})") from None
        return m.group(1) + "\n".join(lines) + "\n" + m.group(4)

    out = _BLOCK.sub(block, text)
    if out.count("<!-- begin bench ") != out.count("<!-- end bench "):
        raise InputError(f"{page}: a '<!-- begin bench NAME -->' marker has no matching end marker")
    return out


def docs_dir() -> Path:
    """docs/ of the checkout this module runs from (src/bhraster/cli/ -> the checkout)."""
    return Path(__file__).resolve().parents[3] / "docs"


def generate(docs: Path) -> dict[Path, tuple[str, str]]:
    """Every page docs/*.md with a marked section -> (its text, its regenerated text)."""
    if not (docs / "benchmarks").is_dir():
        raise InputError(f"no benchmark folder {docs / 'benchmarks'} (run this in a checkout)")
    pages = {}
    for path in sorted(docs.glob("*.md")):
        text = path.read_text(encoding="utf-8")
        if "<!-- begin bench " in text:
            pages[path] = (text, render_page(text, docs / "benchmarks", page=path.name))
    return pages


def run(args) -> int:
    """Rewrite (or, with --check, compare) the generated sections of docs/*.md."""
    docs = Path(args.docs) if getattr(args, "docs", None) else docs_dir()
    stale = []
    for path, (old, new) in generate(docs).items():
        if old == new:
            continue
        stale.append(path)
        if not args.check:
            write_atomic(path, new.encode("utf-8"))
    verb = "out of date" if args.check else "rewritten"
    for path in stale:
        print(f"bhraster docs benchmarks: {path.name} {verb}", file=sys.stderr)
    if not stale:
        print("bhraster docs benchmarks: every page is up to date", file=sys.stderr)
    return 1 if (args.check and stale) else 0

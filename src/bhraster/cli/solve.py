"""`bhraster solve [--method exact|table] [--spin CHI]`: light rays for CSV rows on standard input
(the documented contract, docs/conventions.md).

Input header `p,phi_deg,v,order`; output header adds psi_deg, gamma_deg, length, time, redshift,
magnification.  A ray that does not exist (radii outside 1.01…500) gives empty fields.  With
`--spin CHI` the hole spins (Kerr): the input header is `p,theta_p_deg,phi_deg,v,theta_v_deg,order`
and the output adds alpha_deg, beta_deg (where the viewer sees the ray), psi_deg, gamma_deg,
emit_alpha_deg, emit_beta_deg (the emission direction at P), length, time, redshift, magnification
(bhraster.physics.kerr_rays; docs/physics.md).  Malformed
input: exit status 2, one line on standard error naming the row and the problem, nothing on
standard output (all input is validated before anything is written).
"""

import csv
import io
import math
import sys

import numpy as np

from ..errors import InputError

IN_HEADER = ["p", "phi_deg", "v", "order"]
OUT_HEADER = IN_HEADER + ["psi_deg", "gamma_deg", "length", "time", "redshift", "magnification"]
KERR_IN_HEADER = ["p", "theta_p_deg", "phi_deg", "v", "theta_v_deg", "order"]
KERR_OUT_HEADER = KERR_IN_HEADER + ["alpha_deg", "beta_deg", "psi_deg", "gamma_deg", "emit_alpha_deg",
                                    "emit_beta_deg", "length", "time", "redshift", "magnification"]


def add_parser(sub):
    p = sub.add_parser("solve", help="solve light rays for CSV rows p,phi_deg,v,order on stdin",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--method", choices=("exact", "table"), default="exact",
                   help="exact: the closed-form solver (default); table: the renderer's tables and "
                        "float32 interpolation, exactly as the GPU computes them")
    p.add_argument("--spin", type=float, default=None, metavar="CHI",
                   help="a spinning hole of spin CHI = J/M^2 (0 to 0.998): Kerr rays, with the input "
                        "header p,theta_p_deg,phi_deg,v,theta_v_deg,order (exact method only)")
    p.add_argument("--table-size", default="default", help=argparse_hidden())
    p.set_defaults(func=run)
    return p


def argparse_hidden():
    import argparse

    return argparse.SUPPRESS


def read_rows(text, header, context=""):
    """(line number, raw cells, numbers, image order) per data row of CSV text whose header is
    `header`: every column a number but the last, the image order 0-3.  Blank rows are skipped;
    InputError naming the row and the problem (context: words before "header" in that message)."""
    reader = csv.reader(io.StringIO(text))
    want = ",".join(header)
    names = header[:-1]
    try:
        first = next(reader, None)
        if first is None:
            raise InputError(f"row 1: empty input, expected the header {want}")
        if [h.strip() for h in first] != header:
            raise InputError(f"row 1: {context}header must be {want}, got {','.join(first)!r}")
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise InputError(f"row {lineno}: expected {len(header)} fields ({want}), got {len(row)}")
            cells = [c.strip() for c in row]
            try:
                nums = [float(c) for c in cells[:-1]]
            except ValueError:
                raise InputError(f"row {lineno}: {', '.join(names[:-1])} and {names[-1]} must be numbers, "
                                 f"got {','.join(cells[:-1])!r}") from None
            for name, x in zip(names, nums):
                if not math.isfinite(x):
                    raise InputError(f"row {lineno}: {name} is not a finite number ({x})")
            try:
                order = int(cells[-1])
            except ValueError:
                raise InputError(f"row {lineno}: order must be an integer 0-3, got {cells[-1]!r}") from None
            if order not in (0, 1, 2, 3):
                raise InputError(f"row {lineno}: order must be 0, 1, 2 or 3, got {order}")
            rows.append((lineno, cells, nums, order))
    except csv.Error as e:
        raise InputError(f"row {reader.line_num}: malformed CSV ({e})") from None
    return rows


def _in_range(lineno, name, x, lo, hi, open_ends=False, why=""):
    inside = lo < x < hi if open_ends else lo <= x <= hi
    if not inside:
        span = f"strictly between {lo:g} and {hi:g}" if open_ends else f"in [{lo:g}, {hi:g}]"
        raise InputError(f"row {lineno}: {name} must lie {span}{why}, got {x}")


def parse_rows(text):
    """(raw rows, p, phi_rad, v, order) from CSV text; InputError naming row and problem."""
    raw, vals = [], []
    for lineno, cells, (p, phi, v), order in read_rows(text, IN_HEADER):
        _in_range(lineno, "phi_deg", phi, 0.0, 180.0)
        raw.append(cells)
        vals.append((p, math.radians(phi), v, order))
    arr = np.array(vals, dtype=np.float64).reshape(-1, 4)
    return raw, arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3].astype(np.int64)


def parse_kerr_rows(text):
    """(raw rows, array (N, 6) of p, θ_P, φ, v, θ_V in radians and order) from Kerr CSV text."""
    raw, vals = [], []
    for lineno, cells, (p, th_p, phi, v, th_v), order in read_rows(text, KERR_IN_HEADER, "with --spin the "):
        _in_range(lineno, "theta_p_deg", th_p, 0.0, 180.0)
        _in_range(lineno, "theta_v_deg", th_v, 0.0, 180.0, open_ends=True,
                  why=" (the viewer's ZAMO frame is singular on the spin axis)")
        raw.append(cells)
        vals.append((p, math.radians(th_p), math.radians(phi), v, math.radians(th_v), order))
    return raw, np.array(vals, dtype=np.float64).reshape(-1, 6)


def _fmt(x):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return repr(float(x))


def compute(p, phi, v, order, method, table_size="default"):
    """(N, 6) float64 columns psi_deg, gamma_deg, length, time, redshift, magnification."""
    from .. import R_MAX, R_MIN
    from ..physics import redshift

    out = np.full((p.size, 6), np.nan)
    if p.size == 0:
        return out
    inside = (p >= R_MIN) & (p <= R_MAX) & (v >= R_MIN) & (v <= R_MAX)
    if method == "exact":
        from ..physics import solve_rays

        s = solve_rays(p, phi, v, order)
        cols = [np.degrees(s.psi), np.degrees(s.gamma), s.length, s.time, s.redshift,
                s.magnification]
        for i, c in enumerate(cols):
            out[:, i] = c
    else:
        from ..tables import get_tables
        from ..tables.interp import lookup

        ts = get_tables(orders=tuple(sorted(set(int(k) for k in order))), size=table_size)
        for k in ts.orders:
            sel = order == k
            r = lookup(ts[k], p[sel], phi[sel], v[sel])
            out[sel, 0] = np.degrees(r["psi"].astype(np.float64))
            out[sel, 1] = np.degrees(r["gamma"].astype(np.float64))
            out[sel, 2] = r["length"]
            out[sel, 3] = r["time"]
            out[sel, 5] = r["magnification"]
        with np.errstate(invalid="ignore"):
            out[:, 4] = redshift(p.astype(np.float32), v.astype(np.float32)).astype(np.float32)
    out[~inside] = np.nan
    return out


def read_stdin() -> str:
    """Standard input as text; InputError naming the row of the first byte that is not UTF-8."""
    stream = getattr(sys.stdin, "buffer", None)
    if stream is None:
        return sys.stdin.read()
    data = stream.read()
    try:
        return data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")  # universal newlines
    except UnicodeDecodeError as e:
        row = data[:e.start].count(b"\n") + 1
        raise InputError(f"row {row}: not UTF-8 text (byte {e.start})") from None


def compute_kerr(chi, rows):
    """(N, 10) float64 columns of KERR_OUT_HEADER after the input; NaN where no ray is found or a
    radius lies outside (r₊(1 + 1e-6), 500]."""
    from .. import R_MAX
    from ..physics import kerr
    from ..physics.kerr_rays import solve_kerr

    out = np.full((len(rows), 10), np.nan)
    r_min = kerr.horizon_radius(chi) * (1.0 + kerr.HORIZON_MARGIN)
    for i, (p, th_p, phi, v, th_v, order) in enumerate(rows):
        if not (r_min < p <= R_MAX and r_min < v <= R_MAX):
            continue
        x_p = p * np.array([math.sin(th_p) * math.cos(phi), math.sin(th_p) * math.sin(phi), math.cos(th_p)])
        x_v = v * np.array([math.sin(th_v), 0.0, math.cos(th_v)])
        with np.errstate(divide="ignore", invalid="ignore"):  # degenerate rows come out as NaN
            sol = solve_kerr(chi, x_p, x_v, int(order))
        if sol is None:
            continue
        ea, eb = kerr.world_to_sky(sol.emit, th_p, phi)
        out[i] = [math.degrees(sol.alpha), math.degrees(sol.beta), math.degrees(sol.psi),
                  math.degrees(sol.gamma), math.degrees(float(ea)), math.degrees(float(eb)), sol.length,
                  sol.time, sol.redshift, sol.magnification]
    return out


def run(args):
    text = read_stdin()
    if args.spin is not None:
        from ..physics.kerr import check_spin

        chi = check_spin(args.spin)
        if args.method != "exact":
            raise InputError("--spin needs --method exact: the renderer's tables are for a hole without spin")
        raw, rows = parse_kerr_rows(text)
        out = compute_kerr(chi, rows)
        header = KERR_OUT_HEADER
    else:
        raw, p, phi, v, order = parse_rows(text)
        out = compute(p, phi, v, order, args.method, args.table_size)
        header = OUT_HEADER
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for cells, row in zip(raw, out):
        w.writerow(cells + [_fmt(x) for x in row])
    sys.stdout.write(buf.getvalue())
    return 0


"""Independent reference for Schwarzschild light rays by direct ODE shooting.

Units: the Schwarzschild radius a = 2GM/c^2 = 1 (horizon r = 1, photon sphere r = 1.5).

Method
------
Rays are integrated in the orbit plane with the swept azimuth ``phi`` as the independent variable
and ``u = 1/r``::

    u'' = -u + (3/2) u^2                      (regular through periapses and apoapses)
    j'' = (-1 + 3u) j                         (Jacobi / variational equation, j = du/dx)
    Lam' = 1/u^2,   T' = 1/(u^2 (1 - u))       (length = Lam/b, time = T/b, with E = 1)

with scipy ``solve_ivp(method="DOP853", rtol=1e-13)`` (absolute tolerances scaled per component),
starting at one end point (normally the viewer V, i.e. backwards along the light) with launch
angle ``chi`` measured from the inward radial direction in the static frame there, parametrised by
``x = ln tan(chi/2)`` so that both ends of (0, pi) stay accurate: ``u(0) = u0``,
``u'(0) = u0 sqrt(1-u0) cot chi = -u0 sqrt(1-u0) sinh x``, ``b = sin chi / (u0 sqrt(1-u0))``,
``sin chi = 1/cosh x``.  From V, chi is psi.  The ray of image order k reaches the other end point
at the swept azimuth ``Phi_k`` = phi, 2pi-phi, 2pi+phi, 4pi-phi.

Shooting: ``F(x) = u(Phi_k; x) - 1/p``.  Rays that are captured (cross, moving inwards, a radius
inside the photon sphere, the start and the target) or escape (cross 2 max(p, v) moving outwards)
before ``Phi_k`` are clamped to ``u_cap - 1/p > 0`` or ``u_esc - 1/p < 0``; F is then continuous
in x, positive as x -> -inf (chi -> 0) and negative as x -> +inf, and vanishes only for the unique
ray of that order, so a safeguarded Newton iteration (derivative from the Jacobi field, bisection
as the fallback) converges to it; one last evaluation follows the final Newton step (|dx| <= 1e-11,
so the remaining error is quadratic, far below the integration error).  The radial ray
(phi = 0, k = 0, b = 0) is handled analytically.

Magnification: ``mu = D^2 sin psi / (p sin phi W)``, with ``W`` the in-plane width of the bundle at P
(perpendicular to the ray, P's static frame) per unit d psi:
``W = |sin gamma| p^2 |du/dpsi|_(Phi fixed) / sqrt(1 - 1/p)`` (Jacobi field), checked against central
finite differences of the traced ``Phi(psi)`` at fixed r = p: ``W = p |cos gamma| |dPhi/dpsi|``.
In flat space the law of sines gives mu = 1.  Closed forms used as checks: mu = 1 - 1/v on the radial
ray (phi = 0, k = 0), mu = 2 tan(phi/2) / sinh(Phi) on the circular orbit p = v = 1.5, and
mu(v, phi, p) = mu(p, phi, v) (1 - 1/p)/(1 - 1/v) (reciprocity between static frames).
Length and time are moved along the ray from Phi_k to the exact end radius (the shooting residual,
amplified up to e^(4 pi) on near-critical rays, would otherwise cost ~1e-8 relative).

Command line: ``python -m tests.reference.ode --compare N [--json] [--seed S]`` compares N random
points (log-uniform p, v in [1.01, 500], uniform phi, orders 0..3) plus the stress points against
``bhraster.physics.solve_rays``; ``--selfcheck N`` reports the reference's internal consistency.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time as _time

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-13
R_MIN = 1.01
R_MAX = 500.0
B_CRIT = 1.5 * math.sqrt(3.0)  # critical impact parameter 3*sqrt(3)/2 (a = 1)

_TWO_PI = 2.0 * math.pi


def swept_azimuth(phi: float, order: int) -> float:
    """Azimuth swept by the ray of image order k around the hole."""
    k = int(order)
    if k < 0:
        raise ValueError("order must be >= 0")
    m = (k + 1) // 2
    return _TWO_PI * m + (phi if k % 2 == 0 else -phi)


def psi_critical(v: float) -> float:
    """Shadow edge seen by a static viewer at radius v: sin psi_c = b_c sqrt(1-1/v)/v.

    psi_c < 90 deg for v > 1.5 and > 90 deg inside the photon sphere.
    """
    s = min(1.0, B_CRIT * math.sqrt(1.0 - 1.0 / v) / v)
    a = math.asin(s)
    return a if v >= 1.5 else math.pi - a


def redshift(p: float, v: float) -> float:
    return math.sqrt((1.0 - 1.0 / p) / (1.0 - 1.0 / v))


def _rhs(_phi, y, u0):
    u = u0 + y[0]  # the state holds u - u0: full precision for short rays (P next to V)
    uu = u * u
    return np.array(
        (
            y[1],
            -u + 1.5 * uu,
            y[3],
            (-1.0 + 3.0 * u) * y[2],
            1.0 / uu,
            1.0 / (uu * (1.0 - u)),
        )
    )


def _launch(u0: float, x: float):
    """Initial state for launch parameter x = ln tan(chi/2) (chi from the inward radial direction):
    sin chi = 1/cosh x, cot chi = -sinh x, dchi/dx = sin chi; both ends of (0, pi) stay accurate."""
    g = u0 * math.sqrt(1.0 - u0)
    w0 = -g * math.sinh(x)
    jp0 = -g * math.cosh(x)  # d w0 / dx
    return np.array((0.0, w0, 0.0, jp0, 0.0, 0.0)), g


def _limits(u0: float, ut: float):
    """Clamping radii (as u): capture and escape thresholds valid for monotone shooting."""
    um = max(u0, ut)
    u_cap = 0.5 * (um + 1.0) if um > 2.0 / 3.0 else 0.9  # inside photon sphere, start, target
    u_esc = 0.5 * min(u0, ut)  # outside photon sphere, start and target
    return u_cap, u_esc


class _Ray:
    __slots__ = ("x", "clamped", "y", "F", "dF", "nfev")


def _integrate(u0, x, Phi, u_cap, u_esc, rtol=RTOL, events_extra=None, t_end=None):
    y0, g = _launch(u0, x)
    umin = u_esc
    jsc = abs(y0[3])
    # Lam, T are b * (length, time): their absolute tolerance scales with b, so that nearly radial
    # rays (tiny b) keep the relative accuracy of length and time
    lsc = 1e-3 * rtol * (1.0 / (g * math.cosh(x))) * (1e-3 / u0)
    short = min(1.0, Phi)  # u - u0 ~ Phi^2 and u' ~ Phi near a turning point
    atol = np.array(
        (1e-3 * rtol * umin * short * short, 1e-3 * rtol * umin * short,
         1e-6 * rtol * jsc * umin, 1e-6 * rtol * jsc * umin, lsc, lsc)
    )
    d_cap, d_esc = u_cap - u0, u_esc - u0

    def ev_cap(_t, y, _u0):
        return y[0] - d_cap

    ev_cap.terminal = True
    ev_cap.direction = 1.0

    def ev_esc(_t, y, _u0):
        return y[0] - d_esc

    ev_esc.terminal = True
    ev_esc.direction = -1.0
    events = [ev_cap, ev_esc]
    if events_extra is not None:
        events = events + list(events_extra)
    sol = solve_ivp(
        _rhs, (0.0, Phi if t_end is None else t_end), y0, method="DOP853",
        rtol=rtol, atol=atol, events=events, args=(u0,),
    )
    if sol.status < 0:
        raise RuntimeError(f"integration failed: {sol.message}")
    return sol


def _eval(u0, dut, x, Phi, u_cap, u_esc, rtol=RTOL):
    """One shot; dut = ut - u0 (target minus start, computed accurately by the caller)."""
    sol = _integrate(u0, x, Phi, u_cap, u_esc, rtol=rtol)
    r = _Ray()
    r.x = x
    r.nfev = sol.nfev
    if sol.status == 1 and (len(sol.t_events[0]) or len(sol.t_events[1])):
        r.clamped = True
        r.y = None
        r.F = ((u_cap - u0) if len(sol.t_events[0]) else (u_esc - u0)) - dut
        r.dF = None
    else:
        r.clamped = False
        y = sol.y[:, -1].copy()
        r.F = y[0] - dut
        y[0] += u0  # hand out u itself
        r.y = y
        r.dF = y[2]
    return r


def chi_of_x(x):
    return 2.0 * math.atan(math.exp(x))


def shoot(r0: float, rt: float, Phi: float, rtol=RTOL, x_guess=None, max_iter=300):
    """Find the launch parameter x = ln tan(chi/2) (chi measured from the inward radial direction
    at r0) of the ray from radius r0 that reaches radius rt after sweeping the azimuth Phi > 0.
    Returns (x, end state [u, du/dphi, du/dx, ., Lam, T], info).
    """
    u0, ut = 1.0 / r0, 1.0 / rt
    dut = (r0 - rt) / (r0 * rt)
    u_cap, u_esc = _limits(u0, ut)
    x_lo, x_hi = -45.0, 45.0  # F > 0 at x_lo (captured at once), F < 0 at x_hi (escapes at once)
    x = 0.0 if x_guess is None else x_guess
    nfev = 0
    best = None
    converged = False
    for n_it in range(1, max_iter + 1):
        ray = _eval(u0, dut, x, Phi, u_cap, u_esc, rtol=rtol)
        nfev += ray.nfev
        if converged:
            best = ray
            break
        if ray.F > 0.0:
            x_lo = max(x_lo, x)
        elif ray.F < 0.0:
            x_hi = min(x_hi, x)
        else:
            best = ray
            break
        if not ray.clamped and ray.dF != 0.0:
            step = -ray.F / ray.dF
            new = x + step
            if abs(step) <= 1e-11:
                # Newton has converged quadratically: one last evaluation at the update
                converged = True
                if step == 0.0:
                    best = ray
                    break
                x = new
                continue
            if x_lo < new < x_hi:
                x = new
                continue
        if x_hi - x_lo < 1e-14:
            if ray.clamped:
                raise RuntimeError(f"shooting ended on a clamped ray (r0={r0}, rt={rt}, Phi={Phi})")
            best = ray
            break
        x = 0.5 * (x_lo + x_hi)
    else:
        raise RuntimeError(f"shooting did not converge (r0={r0}, rt={rt}, Phi={Phi})")
    if best.clamped:
        raise RuntimeError(f"shooting ended on a clamped ray (r0={r0}, rt={rt}, Phi={Phi})")
    return best.x, best.y, {"iterations": n_it, "nfev": nfev, "residual": best.F}


def _phi_at_radius(u0, ut, x, Phi_target, direction, rtol=RTOL):
    """Swept azimuth where the ray launched at x crosses u = ut with the given sign of du/dphi,
    the crossing nearest Phi_target."""
    u_cap, u_esc = _limits(u0, ut)

    dut = ut - u0

    def ev(_t, y, _u0):
        return y[0] - dut

    ev.terminal = False
    ev.direction = direction
    sol = _integrate(u0, x, Phi_target, u_cap, u_esc, rtol=rtol, events_extra=[ev],
                     t_end=Phi_target + 1.0)
    ts = sol.t_events[2]
    if len(ts) == 0:
        return math.nan
    return float(ts[np.argmin(np.abs(ts - Phi_target))])


def _radial(p, v):
    dr = abs(p - v)
    return dict(
        psi=0.0 if p < v else math.pi,
        gamma=0.0 if p < v else math.pi,
        length=dr,
        time=dr + abs(math.log((p - 1.0) / (v - 1.0))),
        redshift=redshift(p, v),
        magnification=1.0 - 1.0 / v,
        magnification_fd=1.0 - 1.0 / v,
        b=0.0,
    )


def _end_corrected(y, res, i):
    """Lam (i = 4) or T (i = 5) moved along the computed ray from its end at Phi_k to the exact
    end radius u = ut.  The shooting cannot make u(Phi_k) - ut smaller than the integration noise,
    which near-critical rays amplify by up to e^(4 pi) (~1e-11); where the ray then runs nearly
    radially (large dLam/dphi = 1/u^2) that residual alone would shift the length by ~1e-8."""
    u, w = y[0], y[1]
    if res == 0.0 or abs(w) < 1e-3 * u:  # (near-)grazing end: no along-ray correction
        return y[i]
    rate = 1.0 / (u * u) if i == 4 else 1.0 / (u * u * (1.0 - u))
    return y[i] - rate * res / w


def trace(p: float, phi: float, v: float, order: int, rtol: float = RTOL,
          fd: bool = False, direction: str = "backward") -> dict:
    """Reference ray from P (radius p, angle phi [rad] from the O-V axis) to the static viewer at
    radius v, of image order ``order``.

    Returns dict(psi, gamma [rad], length, time, redshift, magnification, b[, magnification_fd]).
    ``direction="forward"`` shoots from P instead of V (independent cross-check; no magnification).
    """
    p, phi, v = float(p), float(phi), float(v)
    if not (R_MIN <= p <= R_MAX and R_MIN <= v <= R_MAX):
        raise ValueError("radii outside [1.01, 500]")
    if not (0.0 <= phi <= math.pi):
        raise ValueError("phi outside [0, pi]")
    Phi = swept_azimuth(phi, order)
    if Phi == 0.0:
        if p == v:
            raise ValueError("P coincides with V")
        return _radial(p, v)
    D = math.hypot(p - v, 2.0 * math.sqrt(p * v) * math.sin(0.5 * phi))  # no cancellation
    uv, up = 1.0 / v, 1.0 / p
    gv, gp = uv * math.sqrt(1.0 - uv), up * math.sqrt(1.0 - up)
    if direction == "forward":
        x, y, info = shoot(p, v, Phi, rtol=rtol)
        b = 1.0 / (math.cosh(x) * gp)
        return dict(
            psi=math.atan2(gv, -y[1]),
            gamma=chi_of_x(-x),  # pi - chi
            length=_end_corrected(y, info["residual"], 4) / b,
            time=_end_corrected(y, info["residual"], 5) / b,
            redshift=redshift(p, v),
            magnification=math.nan, b=b,
        )
    x, y, info = shoot(v, p, Phi, rtol=rtol)
    psi = chi_of_x(x)
    sin_psi = 1.0 / math.cosh(x)
    b = sin_psi / gv
    gamma = math.atan2(gp, y[1])
    sin_g = gp / math.hypot(gp, y[1])
    sphi = math.sin(phi)
    # W per d psi = |sin gamma| p^2 |du/dpsi| / sqrt(1-1/p), du/dpsi = (du/dx) / sin psi
    denom = p * p * p * sphi * sin_g * abs(y[2])
    mu = D * D * sin_psi * sin_psi * math.sqrt(1.0 - up) / denom if denom > 0 else math.inf
    out = dict(psi=psi, gamma=gamma, length=_end_corrected(y, info["residual"], 4) / b,
               time=_end_corrected(y, info["residual"], 5) / b, redshift=redshift(p, v),
               magnification=mu, b=b)
    if fd:
        out["magnification_fd"] = _magnification_fd(p, phi, v, Phi, x, gamma, D, rtol)
    return out


def _magnification_fd(p, phi, v, Phi, x, gamma, D, rtol=RTOL):
    """mu from central differences of Phi(psi) at fixed r = p (independent of the Jacobi field)."""
    cos_g = math.cos(gamma)
    if abs(cos_g) < 0.05 or math.sin(phi) == 0.0:
        return math.nan
    uv, up = 1.0 / v, 1.0 / p
    psi = chi_of_x(x)
    # step in x, small compared with the distance to the critical ray (high orders)
    xc = math.log(math.tan(0.5 * psi_critical(v))) if v != 1.5 else 0.0
    h = 1e-4 * min(abs(x - xc), 0.1)
    direction = 1.0 if cos_g > 0 else -1.0  # sign of du/dphi of the backward ray at P
    fp = _phi_at_radius(uv, up, x + h, Phi, direction, rtol)
    fm = _phi_at_radius(uv, up, x - h, Phi, direction, rtol)
    dphidpsi = (fp - fm) / (2.0 * h) / math.sin(psi)  # dpsi/dx = sin psi
    return D * D * math.sin(psi) / (p * p * math.sin(phi) * abs(cos_g) * abs(dphidpsi))


# --------------------------------------------------------------------------------------------
# Sample sets shared by the tests and the command line.

QUANTITIES = ("psi", "gamma", "length", "time", "redshift", "magnification")


def random_points(n: int, seed: int = 12345):
    rng = np.random.default_rng(seed)
    lo, hi = math.log(R_MIN), math.log(R_MAX)
    p = np.exp(rng.uniform(lo, hi, n))
    v = np.exp(rng.uniform(lo, hi, n))
    phi = rng.uniform(0.0, math.pi, n)
    k = rng.integers(0, 4, n)
    return [(float(a), float(b), float(c), int(d)) for a, b, c, d in zip(p, phi, v, k)]


def stress_points():
    """(p, phi, v, order) tuples at the delicate corners of the domain."""
    pts = []
    eps = 1e-6
    rmin = R_MIN
    # P close to V at small phi, p == v, p slightly inside / outside v
    for v in (1.02, 1.3, 2.0, 10.0, 400.0):
        for dp in (0.0, 1e-4, -1e-4):
            p = v * (1.0 + dp)
            if p < rmin:
                continue
            for phi in (1e-3, 1e-2):
                pts.append((p, phi, v, 0))
            pts.append((p, 1e-3, v, 1))
    # P practically on top of V (chord ~ 1e-6 v)
    for v in (1.02, 2.0, 50.0, 400.0):
        for p in (v, v * (1.0 + 1e-7)):
            pts.append((p, 1e-6, v, 0))
    # radii within 1e-3 of the inner boundary
    for p in (rmin, rmin + 5e-4, rmin + 1e-3):
        for v in (rmin + 2e-4, 1.2, 3.0, 100.0, 500.0):
            for phi, k in ((0.5, 0), (2.5, 0), (1.0, 1), (2.0, 2), (1.5, 3)):
                pts.append((p, phi, v, k))
                pts.append((v, phi, p, k))
    # near the photon sphere, both sides
    for r in (1.5 - 1e-3, 1.5 - 1e-6, 1.5, 1.5 + 1e-6, 1.5 + 1e-3):
        for other in (1.1, 1.5 + 1e-4, 5.0, 300.0):
            for phi, k in ((0.3, 0), (3.0, 0), (1.0, 1), (0.2, 2), (2.8, 3)):
                pts.append((r, phi, other, k))
                pts.append((other, phi, r, k))
    # phi within 1e-6 of 0 and pi
    for p, v in ((3.0, 20.0), (20.0, 3.0), (1.2, 450.0), (450.0, 1.2), (50.0, 50.0), (1.4, 1.3)):
        for k in (0, 1, 2, 3):
            pts.append((p, eps, v, k))
            pts.append((p, math.pi - eps, v, k))
        pts.append((p, 0.0, v, 1))
        pts.append((p, math.pi, v, 0))
        if p != v:
            pts.append((p, 0.0, v, 0))
    # exactly on the photon sphere (the circular orbit) and exact ring / axis configurations
    for phi, k in ((1.0, 0), (0.3, 1), (2.0, 2), (3.0, 3)):
        pts.append((1.5, phi, 1.5, k))
    for p, v in ((3.0, 20.0), (1.2, 450.0), (450.0, 1.2)):
        for k in (2, 3):
            pts.append((p, math.pi, v, k))
            pts.append((p, 0.0, v, k))
    # p = v, p < v, p > v at moderate angles
    for p, v in ((7.0, 7.0), (2.0, 200.0), (200.0, 2.0), (1.05, 1.05), (499.0, 500.0)):
        for phi in (0.7, 1.9, 3.0):
            for k in (0, 1, 2, 3):
                pts.append((p, phi, v, k))
    return pts


def _rel(a, b):
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    return np.abs(a - b) / np.maximum(np.abs(b), 1e-300)


def ring_like(p, phi, v, k, tol=1e-3):
    """Configurations near an Einstein ring (magnification diverges): phi near pi for every order,
    phi near 0 for orders >= 1."""
    return (math.pi - phi) < tol or (k >= 1 and phi < tol)


def compare(points, solver=None, rtol=RTOL):
    """Compare solve_rays with the reference on ``points``; returns a summary dict."""
    if solver is None:
        from bhraster.physics import solve_rays as solver
    arr = np.array([pt[:3] for pt in points], float)
    ks = np.array([pt[3] for pt in points], int)
    t0 = _time.perf_counter()
    solver_errors = []
    try:
        s = solver(arr[:, 0], arr[:, 1], arr[:, 2], ks)
        got = {q: np.asarray(getattr(s, q), float).reshape(-1) for q in QUANTITIES}
    except Exception:  # one bad point must not hide the others: retry point by point
        got = {q: np.full(len(points), np.nan) for q in QUANTITIES}
        for i in range(len(points)):
            try:
                si = solver(arr[i, 0], arr[i, 1], arr[i, 2], ks[i])
                for q in QUANTITIES:
                    got[q][i] = float(np.asarray(getattr(si, q), float).reshape(-1)[0])
            except Exception as exc:
                solver_errors.append(dict(point=list(points[i]), error=repr(exc)))
    t_solver = _time.perf_counter() - t0
    ref = {q: np.empty(len(points)) for q in QUANTITIES}
    t0 = _time.perf_counter()
    ref_ok = np.ones(len(points), bool)
    ref_errors = []
    for i, (p, phi, v, k) in enumerate(points):
        try:
            r = trace(p, phi, v, k, rtol=rtol)
        except Exception as exc:  # never blame the solver for a reference failure
            ref_ok[i] = False
            ref_errors.append(dict(point=[p, phi, v, k], error=repr(exc)))
            continue
        for q in QUANTITIES:
            ref[q][i] = r[q]
    t_ref = _time.perf_counter() - t0
    mag_ok = np.array([not ring_like(*pt) for pt in points])
    with np.errstate(invalid="ignore"):
        err = _errors(got, ref, mag_ok)
    for q in QUANTITIES:
        err[q] = np.where(ref_ok, err[q], 0.0)
    limits = dict(LIMITS)
    summary = {"n": len(points), "solver_seconds": t_solver, "reference_seconds": t_ref,
               "reference_errors": ref_errors, "solver_errors": solver_errors}
    failures = []
    for q in QUANTITIES:
        e = np.where(np.isnan(err[q]), np.inf, err[q])
        i = int(np.argmax(e))
        summary["max_" + ("abs_" if q in ("psi", "gamma") else "rel_") + q] = float(e[i])
        summary["worst_" + q] = list(points[i])
        bad = np.nonzero(e > limits[q])[0]
        summary["n_fail_" + q] = int(len(bad))
        for j in bad:
            failures.append(dict(point=list(points[j]), quantity=q, solver=float(got[q][j]),
                                 reference=float(ref[q][j]), error=float(e[j])))
    summary["limits"] = limits
    summary["failures"] = failures
    return summary


LIMITS = dict(psi=1e-9, gamma=1e-9, length=1e-8, time=1e-8, redshift=1e-12, magnification=1e-5)


def _errors(got, ref, mag_ok):
    return {
        "psi": np.abs(got["psi"] - ref["psi"]),
        "gamma": np.abs(got["gamma"] - ref["gamma"]),
        "length": _rel(got["length"], ref["length"]),
        "time": _rel(got["time"], ref["time"]),
        "redshift": _rel(got["redshift"], ref["redshift"]),
        "magnification": np.where(mag_ok, _rel(got["magnification"], ref["magnification"]), 0.0),
    }


def selfcheck(points, rtol=RTOL):
    """Internal consistency of the reference: forward vs backward shooting, tolerance halving
    (rtol*10 vs rtol), Jacobi vs finite-difference magnification."""
    worst = {"psi_fwd_bwd": 0.0, "gamma_fwd_bwd": 0.0, "length_fwd_bwd": 0.0,
             "time_fwd_bwd": 0.0, "psi_tol": 0.0, "gamma_tol": 0.0, "length_tol": 0.0,
             "time_tol": 0.0, "mag_tol": 0.0, "mag_jacobi_fd": 0.0}
    samples = {key: [] for key in worst}
    where = {}
    for pt in points:
        p, phi, v, k = pt
        if swept_azimuth(phi, k) == 0.0:
            continue
        a = trace(p, phi, v, k, rtol=rtol, fd=True)
        f = trace(p, phi, v, k, rtol=rtol, direction="forward")
        c = trace(p, phi, v, k, rtol=rtol * 10)
        vals = {
            "psi_fwd_bwd": abs(a["psi"] - f["psi"]),
            "gamma_fwd_bwd": abs(a["gamma"] - f["gamma"]),
            "length_fwd_bwd": abs(a["length"] / f["length"] - 1),
            "time_fwd_bwd": abs(a["time"] / f["time"] - 1),
            "psi_tol": abs(a["psi"] - c["psi"]),
            "gamma_tol": abs(a["gamma"] - c["gamma"]),
            "length_tol": abs(a["length"] / c["length"] - 1),
            "time_tol": abs(a["time"] / c["time"] - 1),
        }
        if not ring_like(*pt):
            vals["mag_tol"] = abs(a["magnification"] / c["magnification"] - 1)
        if not ring_like(*pt) and not math.isnan(a["magnification_fd"]):
            vals["mag_jacobi_fd"] = abs(a["magnification_fd"] / a["magnification"] - 1)
        for key, val in vals.items():
            val = float(val)
            samples[key].append(val)
            if val > worst[key]:
                worst[key] = val
                where[key] = list(pt)
    median = {key: float(np.median(x)) if x else 0.0 for key, x in samples.items()}
    p99 = {key: float(np.percentile(x, 99)) if x else 0.0 for key, x in samples.items()}
    return {"worst": worst, "where": where, "median": median, "p99": p99, "n": len(points)}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m tests.reference.ode", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--compare", type=int, metavar="N", help="compare N random points + stress")
    ap.add_argument("--selfcheck", type=int, metavar="N", help="reference self-consistency")
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--no-stress", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.compare is None and args.selfcheck is None:
        ap.error("give --compare N or --selfcheck N")
    n = args.compare if args.compare is not None else args.selfcheck
    pts = random_points(n, args.seed) + ([] if args.no_stress else stress_points())
    if args.compare is not None:
        res = compare(pts)
        if not args.json:
            res = {k: v for k, v in res.items() if k != "failures"} | {
                "n_failures": len(res["failures"]), "failures_head": res["failures"][:20]}
    else:
        res = selfcheck(pts)
    if args.json:
        json.dump(res, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        for k, v in res.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

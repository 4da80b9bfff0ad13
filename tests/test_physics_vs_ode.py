"""The exact solver ``bhraster.physics.solve_rays`` against an independent ODE-shooting reference.

Default run: 24 seeded random points + every twelfth stress point (about 10 s of reference
integration on one core), an independent sample that keeps the suite short.  Full benchmark (>= 2000 random + all stress points):
``BHRASTER_FULL=1 python -m pytest -m slow tests/test_physics_vs_ode.py`` or
``python -m tests.reference.ode --compare 2000 --json``.

Thresholds (never loosen them to make a failure go away; record failures in
tests/reference/FAILURES.md instead): |dpsi|, |dgamma| <= 1e-9 rad; length, time relative <= 1e-8;
magnification relative <= 1e-5 away from Einstein-ring configurations.
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest

_ROOT = Path(__file__).resolve().parents[1]
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from tests.reference import ode as ref  # noqa: E402

LIMITS = ref.LIMITS
N_DEFAULT = 24
STRESS_STRIDE = 12
N_FULL = 2000
SEED = 20261212


@pytest.fixture(scope="module")
def solve_rays():
    from bhraster import physics

    return physics.solve_rays


def _report(summary, quantity, n_show=12):
    fails = [f for f in summary["failures"] if f["quantity"] == quantity]
    fails.sort(key=lambda f: -f["error"])
    lines = [f"{len(fails)} of {summary['n']} points exceed {LIMITS[quantity]:g} for {quantity}; "
             f"worst (p, phi[rad], v, k): solver vs reference (error)"]
    for f in fails[:n_show]:
        lines.append(f"  {tuple(f['point'])}: {f['solver']!r} vs {f['reference']!r} "
                     f"({f['error']:.3g})")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------
# The reference on its own (runs without bhraster.physics).

def test_reference_flat_limit():
    """Far from a tiny hole the ray is a straight line deflected by 2/b (a = 1; 4GM/(c^2 b))
    plus the finite-distance first-order terms: the residual is O(1/b^2) with the known
    coefficient 15 pi / 16 (second-order deflection for a = 1)."""
    for p, v, phi in ((500.0, 500.0, 2.9), (500.0, 500.0, 2.5)):
        r = ref.trace(p, phi, v, 0)
        b = r["b"]
        flat = math.pi - math.asin(b / p) - math.asin(b / v)
        cp, cv = math.sqrt(1 - (b / p) ** 2), math.sqrt(1 - (b / v) ** 2)
        d1 = ((1 + cp * cp) / cp + (1 + cv * cv) / cv) / (2 * b)
        second = (phi - flat - d1) * b * b
        assert abs(second / (15 * math.pi / 16) - 1) < 0.06, (p, v, phi, b, second)
        # the image sits outside the Euclidean direction to P, by less than the deflection 2/b
        psi_e = math.atan2(p * math.sin(phi), v - p * math.cos(phi))
        assert 0 < r["psi"] - psi_e < 2.0 / b


def test_reference_shadow_edge():
    """Higher orders converge on the shadow edge, (psi_{k+2} - psi_c) / (psi_k - psi_c) -> e^-2pi."""
    for v in (1.2, 3.0, 400.0):
        pc = ref.psi_critical(v)
        d = [ref.trace(10.0, 1.0, v, k)["psi"] - pc for k in (1, 3)]
        assert d[0] > 0 and d[1] > 0
        assert abs(d[1] / d[0] / math.exp(-2 * math.pi) - 1) < 0.15


def test_reference_self_consistency():
    """Forward shooting from P and backward shooting from V give the same ray; tighter and looser
    tolerances agree; Jacobi-field and finite-difference magnifications agree."""
    pts = [(10.0, 1.0, 20.0, 0), (10.0, 1.0, 20.0, 3), (1.2, 2.0, 1.3, 1), (300.0, 0.4, 1.05, 2),
           (1.5001, 2.8, 1.5, 3), (3.0, 1e-6, 20.0, 0), (40.0, 3.1, 41.0, 1)]
    res = ref.selfcheck(pts)
    w = res["worst"]
    assert w["psi_fwd_bwd"] < 1e-10 and w["gamma_fwd_bwd"] < 1e-10, res
    assert w["psi_tol"] < 1e-11 and w["gamma_tol"] < 1e-10, res
    assert w["length_tol"] < 1e-10 and w["time_tol"] < 1e-10 and w["mag_tol"] < 1e-9, res
    assert w["mag_jacobi_fd"] < 1e-6, res


def test_reference_radial_and_circular_exact():
    r = ref.trace(3.0, 1e-7, 20.0, 0)  # next to the radial ray: mu -> 1 - 1/v
    assert abs(r["magnification"] / (1 - 1 / 20.0) - 1) < 1e-9
    assert abs(r["length"] - 17.0) < 1e-9
    c = ref.trace(1.5, 1.0, 1.5, 1)  # photon sphere: the circular orbit
    phi_sw = 2 * math.pi - 1.0
    assert abs(c["psi"] - math.pi / 2) < 1e-12 and abs(c["gamma"] - math.pi / 2) < 1e-12
    assert abs(c["length"] / (phi_sw * math.sqrt(3) / 2) - 1) < 1e-12
    # Jacobi field about the circular orbit grows as sinh: mu = 2 tan(phi/2) / sinh(Phi)
    assert abs(c["magnification"] / (2 * math.tan(0.5) / math.sinh(phi_sw)) - 1) < 1e-10


# ------------------------------------------------------------------------------------------
# solve_rays against the reference.

def _sample(n_random, stress_stride):
    pts = ref.random_points(n_random, SEED) + ref.stress_points()[::stress_stride]
    return pts


@pytest.fixture(scope="module")
def default_summary(solve_rays):
    return ref.compare(_sample(N_DEFAULT, STRESS_STRIDE), solver=solve_rays)


@pytest.mark.parametrize("quantity", ["psi", "gamma", "length", "time", "redshift",
                                      "magnification"])
def test_solver_vs_ode(default_summary, quantity):
    assert default_summary["n_fail_" + quantity] == 0, _report(default_summary, quantity)


def test_reference_and_solver_ran_everywhere(default_summary):
    assert not default_summary["reference_errors"], default_summary["reference_errors"][:10]
    assert not default_summary["solver_errors"], default_summary["solver_errors"][:10]


def test_solver_output_shapes(solve_rays):
    p = np.array([[3.0], [20.0]])
    s = solve_rays(p, np.array([0.5, 1.0, 2.0]), 10.0, 1)
    for q in ref.QUANTITIES:
        a = np.asarray(getattr(s, q))
        assert a.shape == (2, 3), q
        assert a.dtype == np.float64, q
        assert np.all(np.isfinite(a)), q


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("BHRASTER_FULL") != "1",
                    reason="full 2000-point benchmark: set BHRASTER_FULL=1")
def test_solver_vs_ode_full(solve_rays):
    summary = ref.compare(_sample(N_FULL, 1), solver=solve_rays)
    msgs = [_report(summary, q) for q in ref.QUANTITIES if summary["n_fail_" + q]]
    if summary["reference_errors"] or summary["solver_errors"]:
        msgs.append(f"reference errors: {summary['reference_errors'][:5]}; "
                    f"solver errors: {summary['solver_errors'][:5]}")
    assert not msgs, "\n".join(msgs)

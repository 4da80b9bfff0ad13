"""The Kerr two-point solver (bhraster.physics.kerr_rays) against independent computations.

- χ = 0: the Schwarzschild exact solver (closed forms in the impact parameter, its own root finder).
- χ > 0: the reference ODE integrator kerr.ray_ode (Carter's Hamiltonian, DOP853 at 1e-12), launched
  from the viewer in the direction the solver returns and stopped where it crosses r = |P|.
The full 2,000-point comparison per spin is `bhraster bench kerr` (docs/benchmarks/kerr-rays.json).
"""

import io
import math
import sys

import numpy as np
import pytest

from bhraster.physics import kerr, solve_rays
from bhraster.physics import kerr_rays as kr
from bhraster.physics.kerr_bench import zamo_direction_of


def spherical(r, th_deg, ph_deg):
    th, ph = math.radians(th_deg), math.radians(ph_deg)
    return r * np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])


def ode_at_p(chi, x_p, x_v, sol):
    """The ODE's ray from V along sol.look, at its crossing of r = |P|: (unit position, emission
    direction, ZAMO energy at P, affine length, time)."""
    r_p, r_v = np.linalg.norm(x_p), np.linalg.norm(x_v)
    crossing = 2 if sol.leg == 2 and r_p < r_v else 1
    ray = kerr.ray_ode(chi, x_v, sol.look, r_cross=r_p, crossing=crossing, r_max=max(1000.0, 2 * r_v))
    assert ray.status == "crossing"
    emit, energy = zamo_direction_of(chi, ray.coords[-1], ray.momentum[-1])
    return ray.x_end / np.linalg.norm(ray.x_end), emit, energy, ray.affine[-1] * ray.E, -ray.coords[-1, 0]


def test_schwarzschild_limit_matches_the_exact_solver():
    """χ = 0: ψ, γ, length, time, redshift and magnification of every order equal solve_rays' values
    for the same P and V, and the angular phase is the angle swept, within [kπ, (k + 1)π]."""
    x_v = spherical(30.0, 57.3, 0.0)
    for x_p in (np.array([3.0, 4.0, -2.0]), spherical(1.3, 80.0, -40.0)):
        u_p, u_v = x_p / np.linalg.norm(x_p), x_v / 30.0
        angle = math.atan2(np.linalg.norm(np.cross(u_p, u_v)), u_p @ u_v)
        for k in range(4 if np.linalg.norm(x_p) > 2.0 else 3):  # order 3 at r = 1.3 takes seconds
            sol = kr.solve_kerr(0.0, x_p, x_v, k)
            ref = solve_rays(np.linalg.norm(x_p), angle, 30.0, k)
            assert sol.psi == pytest.approx(float(ref.psi), abs=1e-12)
            assert sol.gamma == pytest.approx(float(ref.gamma), abs=1e-12)
            assert sol.length == pytest.approx(float(ref.length), rel=1e-10)
            assert sol.time == pytest.approx(float(ref.time), rel=1e-10)
            assert sol.redshift == pytest.approx(float(ref.redshift), rel=1e-14)
            assert sol.magnification == pytest.approx(float(ref.magnification), rel=1e-5)
            assert k * math.pi <= sol.phase < (k + 1) * math.pi


@pytest.mark.parametrize("chi", [0.5, 0.998])
def test_rays_against_the_ode(chi):
    """Random-ish P and V, orders 0 and 1: the ODE's ray from V along the solver's direction reaches
    P within 1e-9 rad, and leaves P in the solver's emission direction (1e-9), with its redshift
    (1e-10), affine length and time (1e-9)."""
    rng = np.random.default_rng(5)
    for _ in range(3):
        x_v = spherical(rng.uniform(8.0, 50.0), rng.uniform(20.0, 160.0), 0.0)
        x_p = spherical(rng.uniform(2.0, 20.0), rng.uniform(5.0, 175.0), rng.uniform(-180.0, 180.0))
        for k in (0, 1):
            sol = kr.solve_kerr(chi, x_p, x_v, k)
            assert sol is not None
            end, emit, energy, length, time = ode_at_p(chi, x_p, x_v, sol)
            assert np.linalg.norm(end - x_p / np.linalg.norm(x_p)) < 1e-9
            assert np.linalg.norm(emit - sol.emit) < 1e-9
            assert 1.0 / energy == pytest.approx(sol.redshift, rel=1e-10)
            assert length == pytest.approx(sol.length, rel=1e-9)
            assert time == pytest.approx(sol.time, rel=1e-9)


@pytest.mark.parametrize("name, x_p, x_v, k", [
    ("in the ergosphere", spherical(0.8, 88.0, 40.0), spherical(20.0, 80.0, 0.0), 0),
    ("next to the horizon", spherical(kerr.horizon_radius(0.9) * 1.001, 70.0, -60.0), spherical(15.0, 60.0, 0.0), 0),
    ("next to the pole", spherical(6.0, 0.01, 30.0), spherical(25.0, 40.0, 0.0), 0),
    ("on the pole", spherical(6.0, 180.0, 0.0), spherical(25.0, 40.0, 0.0), 0),
    ("over the pole", spherical(6.0, 0.3, 180.0), spherical(25.0, 3.0, 0.0), 1),
    ("an equatorial ray", spherical(5.0, 90.0, 100.0), spherical(30.0, 90.0, 0.0), 0),
    ("a vortical ray (η < 0)", spherical(1.2, 30.0, 3.0), spherical(10.0, 25.0, 0.0), 0),
    ("a winding ray", spherical(8.0, 100.0, 175.0), spherical(30.0, 75.0, 0.0), 2),
])
def test_stress_rays_against_the_ode(name, x_p, x_v, k):
    chi = 0.9
    sol = kr.solve_kerr(chi, x_p, x_v, k)
    assert sol is not None, name
    if name.startswith("a vortical"):
        assert sol.eta < 0.0
    end, emit, energy, length, _ = ode_at_p(chi, x_p, x_v, sol)
    assert np.linalg.norm(end - x_p / np.linalg.norm(x_p)) < 1e-9, name
    if name != "on the pole":  # there the reference's ZAMO components are L / e^ψ with both ~1e-11
        assert np.linalg.norm(emit - sol.emit) < 1e-8, name
    assert 1.0 / energy == pytest.approx(sol.redshift, rel=1e-9), name


def test_negative_control_a_nearby_direction_misses():
    """The ODE check resolves the solver's answer: a direction 1e-7 rad off misses P by far more
    than the tolerance used above."""
    chi = 0.9
    x_v, x_p = spherical(30.0, 60.0, 0.0), spherical(10.0, 90.0, 180.0)
    sol = kr.solve_kerr(chi, x_p, x_v, 0)
    off = kr.KerrSolution(**{**sol.__dict__, "look": kerr.sky_to_world(sol.alpha + 1e-7, sol.beta, math.radians(60.0))})
    end, *_ = ode_at_p(chi, x_p, x_v, off)
    assert np.linalg.norm(end - x_p / np.linalg.norm(x_p)) > 1e-8


def test_spin_breaks_the_mirror_symmetry():
    """For χ = 0, P mirrored in the plane y = 0 (which holds V and the axis) is seen mirrored,
    (α, β) → (−α, β); frame dragging breaks that symmetry for χ > 0."""
    x_v = spherical(30.0, 90.0, 0.0)
    x_p = spherical(10.0, 70.0, 150.0)
    mirror = x_p * np.array([1.0, -1.0, 1.0])
    s0a, s0b = kr.solve_kerr(0.0, x_p, x_v, 0), kr.solve_kerr(0.0, mirror, x_v, 0)
    assert s0a.alpha == pytest.approx(-s0b.alpha, abs=1e-12) and s0a.beta == pytest.approx(s0b.beta, abs=1e-12)
    a, b = kr.solve_kerr(0.9, x_p, x_v, 0), kr.solve_kerr(0.9, mirror, x_v, 0)
    assert abs(a.alpha + b.alpha) > 1e-3


def test_no_ray_and_bad_input():
    with pytest.raises(Exception, match="off the spin axis"):
        kr.solve_kerr(0.5, [5.0, 0.0, 0.0], [0.0, 0.0, 20.0], 0)
    with pytest.raises(Exception, match="outside the horizon"):
        kr.solve_kerr(0.5, [0.1, 0.0, 0.0], [20.0, 0.0, 0.0], 0)
    with pytest.raises(Exception, match="order"):
        kr.solve_kerr(0.5, [5.0, 0.0, 0.0], [20.0, 0.0, 0.0], 7)


def run_cli(args, text, monkeypatch, capsys):
    """(exit status, stdout, stderr) of bhraster.cli.main.main(args) with `text` on standard input."""
    from bhraster.cli.main import main

    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(text.encode())))
    rc = main(list(args))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_solve_cli_with_spin(monkeypatch, capsys):
    rows = "p,theta_p_deg,phi_deg,v,theta_v_deg,order\n10,90,180,30,60,0\n10,90,180,30,60,1\n600,90,0,30,60,0\n"
    rc, out, err = run_cli(["solve", "--spin", "0.9"], rows, monkeypatch, capsys)
    assert rc == 0, err
    lines = out.strip().split("\n")
    assert lines[0].split(",") == ["p", "theta_p_deg", "phi_deg", "v", "theta_v_deg", "order", "alpha_deg",
                                   "beta_deg", "psi_deg", "gamma_deg", "emit_alpha_deg", "emit_beta_deg",
                                   "length", "time", "redshift", "magnification"]
    first = [float(x) for x in lines[1].split(",")]
    sol = kr.solve_kerr(0.9, spherical(10.0, 90.0, 180.0), spherical(30.0, 60.0, 0.0), 0)
    assert first[6] == pytest.approx(math.degrees(sol.alpha), abs=1e-12)
    assert first[15] == pytest.approx(sol.magnification, rel=1e-12)
    assert lines[3].split(",")[6:] == [""] * 10  # p beyond 500: no ray
    for bad, why in (("p,phi_deg,v,order\n10,0,30,0\n", "header"),
                     ("p,theta_p_deg,phi_deg,v,theta_v_deg,order\n10,90,0,30,0,0\n", "theta_v_deg"),
                     ("p,theta_p_deg,phi_deg,v,theta_v_deg,order\n10,x,0,30,60,0\n", "numbers")):
        rc, out, err = run_cli(["solve", "--spin", "0.9"], bad, monkeypatch, capsys)
        assert rc == 2 and out == "" and why in err
        assert len(err.strip().split("\n")) == 1
    rc, out, err = run_cli(["solve", "--spin", "0.9", "--method", "table"], rows, monkeypatch, capsys)
    assert rc == 2 and out == "" and "--method exact" in err


def test_higher_orders_converge_on_the_independent_shadow_edge():
    """The images of orders 1, 2, 3 of a point behind the hole lie outside the shadow's edge of
    kerr.critical_curve (photon-shell constants through the viewer's ZAMO tetrad, computed without
    the solver), each closer than the last, the order-3 image within 2e-4 rad of it."""
    chi, th_v = 0.9, math.radians(60.0)
    x_v = spherical(30.0, 60.0, 0.0)
    cc = kerr.critical_curve(chi, 30.0, th_v, 4096)
    edge = np.stack([cc.alpha, cc.beta], axis=1)
    centre = edge.mean(axis=0)

    def outside_distance(sol):
        ab = np.array([sol.alpha, sol.beta])
        d = np.min(np.linalg.norm(edge - ab, axis=1))
        # outside when farther from the centre than the edge point in the same direction
        ang = np.arctan2(*(edge - centre).T[::-1])
        a = math.atan2(ab[1] - centre[1], ab[0] - centre[0])
        i = int(np.argmin(np.abs(np.angle(np.exp(1j * (ang - a))))))
        return d if np.linalg.norm(ab - centre) > np.linalg.norm(edge[i] - centre) else -d

    x_p = spherical(50.0, 100.0, 160.0)
    d = [outside_distance(kr.solve_kerr(chi, x_p, x_v, k)) for k in (1, 2, 3)]
    assert 0.0 < d[2] < d[1] < d[0] and d[1] < 2e-3 and d[2] < 2e-4, d


@pytest.mark.parametrize("k", [0, 1])
def test_magnification_from_neighbouring_ode_rays(k):
    """|dΩ_V/dΩ_P| = D²/D_A² with D_A² = dA⊥/dΩ_V, the cross-section measured by P's ZAMO of the
    bundle between four ODE rays launched 1e-6 rad around the solver's direction (central
    differences), equals the solver's magnification (the formula itself is checked against the
    Schwarzschild solver at χ = 0, above)."""
    chi, th_v = 0.9, math.radians(60.0)
    x_v, x_p = spherical(30.0, 60.0, 0.0), spherical(10.0, 80.0, 140.0)
    sol = kr.solve_kerr(chi, x_p, x_v, k)
    r_p = np.linalg.norm(x_p)
    crossing = 2 if sol.leg == 2 else 1
    h = 1e-6
    d = []
    for da, db in ((h, 0.0), (-h, 0.0), (0.0, h), (0.0, -h)):
        look = kerr.sky_to_world(sol.alpha + da, sol.beta + db, th_v)
        ray = kerr.ray_ode(chi, x_v, look, r_cross=r_p, crossing=crossing)
        d.append(np.append(ray.x_end / r_p, ray.coords[-1, 0]))
    d_alpha, d_beta = (d[0] - d[1]) / (2 * h), (d[2] - d[3]) / (2 * h)
    th, ph = math.acos(x_p[2] / r_p), math.atan2(x_p[1], x_p[0])
    sig, _, a_, e_nu, e_psi, _, e_mu2, omega = (float(v) for v in kerr._kerr_scalars(chi / 2, r_p, th))
    _, th_hat, ph_hat = kerr.spherical_basis(th, ph)
    r_hat = x_p / r_p
    n = np.array([sol.emit @ r_hat, sol.emit @ th_hat, sol.emit @ ph_hat])  # (r, θ, φ) ZAMO components
    cols = []
    for dd in (d_alpha, d_beta):
        du, dt = dd[:3], dd[3]
        xi = np.array([0.0, e_mu2 * du @ th_hat, math.sqrt(a_ / sig) * du @ ph_hat - e_psi * omega * dt])
        xi = xi - e_nu * dt * n
        cols.append(xi - (xi @ n) * n)
    area = np.linalg.norm(np.cross(cols[0], cols[1])) / math.cos(sol.beta)
    assert np.sum((x_p - x_v) ** 2) / area == pytest.approx(sol.magnification, rel=1e-4)

"""Public, numpy-facing entry points of the exact solver."""

from dataclasses import dataclass

import numpy as np

from .solver import solve_many


@dataclass(frozen=True)
class RaySolution:
    """Rays from P to a static viewer V for one image order (arrays, float64; NaN: no ray).

    psi, gamma: radians (docs/conventions.md: ψ at V from the direction to the hole, γ at P from outward radial);
    length: affine length with unit energy at infinity; time: coordinate time; redshift ν_V/ν_P of
    static emitter and viewer; magnification |dΩ'/dΩ|; impact: impact parameter b = L/E.
    """

    psi: np.ndarray
    gamma: np.ndarray
    length: np.ndarray
    time: np.ndarray
    redshift: np.ndarray
    magnification: np.ndarray
    impact: np.ndarray


def redshift(p, v):
    """f = ν_V/ν_P = sqrt((1 − 1/p)/(1 − 1/v)) for a static emitter at radius p, static viewer at v."""
    p = np.asarray(p, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    return np.sqrt((1.0 - 1.0 / p) / (1.0 - 1.0 / v))


def solve_rays(p, phi, v, order, full=True) -> RaySolution:
    """Solve the light-ray boundary value problem exactly (closed form + bracketed root-finding).

    p, v: radii of P and V in Schwarzschild radii (valid 1.01 … 500); phi: angle P–O–V in radians,
    [0, π]; order: image order k ∈ {0, 1, 2, 3}.  Arguments broadcast against each other.
    full=False computes only ψ, γ and the impact parameter (about twice as fast).
    """
    args = [np.asarray(p, dtype=np.float64), np.asarray(phi, dtype=np.float64),
            np.asarray(v, dtype=np.float64), np.asarray(order, dtype=np.int64)]
    shape = np.broadcast_shapes(*(x.shape for x in args))
    # C-contiguous, writeable 1-D copies where broadcasting gives read-only views (np.broadcast_to;
    # numba would compile another signature for read-only arrays)
    flat = [np.require(np.broadcast_to(x, shape).ravel(), requirements=("C", "W")) for x in args]
    out = np.empty((flat[0].shape[0], 6), dtype=np.float64)
    solve_many(flat[0], flat[1], flat[2], flat[3], out, bool(full))
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(np.isnan(out[:, 0]), np.nan, redshift(flat[0], flat[2]))
    cols = [out[:, i].reshape(shape) for i in range(6)]
    return RaySolution(psi=cols[0], gamma=cols[1], length=cols[2], time=cols[3],
                       redshift=f.reshape(shape), magnification=cols[4], impact=cols[5])

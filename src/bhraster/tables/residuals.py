"""Ray quantities ↔ the smooth residuals stored in the tables (module doc of coords.py)."""

import numpy as np

from .coords import chord_angles, chord_lengths, chord_psi, ring_weight, shadow_angle


def encode_psi(psi, p, phi, v, order):
    """Stored ψ channel (float64): ψ − ψ_R for order 0, ψ − ψ_c(v) for orders ≥ 1."""
    if order == 0:
        return psi - chord_psi(p, phi, v)
    return psi - shadow_angle(v)


def decode_psi(stored, p, phi, v, order, dtype=np.float32):
    if order == 0:
        return (stored + chord_psi(p, phi, v, dtype)).astype(dtype)
    return (stored + shadow_angle(v, dtype)).astype(dtype)


def encode_aux(sol, p, phi, v, order):
    """(N, 4) float64: γ residual, length residual, log magnification residual, t/length − 1.

    Orders ≥ 1 run close to the critical ray: γ ≈ π − ψ_c(p) (the shadow's edge seen from P) and
    μ ∝ D_E²/(p v)² · 1/w(φ), so these are divided out."""
    out = np.empty(np.shape(p) + (4,), dtype=np.float64)
    w = ring_weight(phi, order)
    with np.errstate(divide="ignore", invalid="ignore"):
        if order == 0:
            de, dr = chord_lengths(p, phi, v)
            out[..., 0] = sol.gamma - chord_angles(p, phi, v)[1]
            out[..., 1] = sol.length / dr
            out[..., 2] = np.log(sol.magnification * w * (dr / de) ** 2)
        else:
            de, _ = chord_lengths(p, phi, v)
            pv = np.asarray(p) * np.asarray(v)
            out[..., 0] = sol.gamma - (np.pi - shadow_angle(p))
            out[..., 1] = sol.length - (np.asarray(p) + np.asarray(v))
            out[..., 2] = np.log(sol.magnification * w * (pv / de) ** 2)
        out[..., 3] = sol.time / sol.length - 1.0
    return out


def decode_aux(stored, p, phi, v, order, dtype=np.float32):
    """Inverse of encode_aux → dict(gamma, length, magnification, time), in `dtype`."""
    stored = stored.astype(dtype)
    w = ring_weight(phi, order, dtype)
    with np.errstate(divide="ignore", invalid="ignore"):
        if order == 0:
            de, dr = chord_lengths(p, phi, v, dtype)
            gamma = stored[..., 0] + chord_angles(p, phi, v, dtype)[1]
            length = stored[..., 1] * dr
            mag = np.exp(stored[..., 2]) * (de / dr) ** 2 / w
        else:
            de, _ = chord_lengths(p, phi, v, dtype)
            pv = np.asarray(p, dtype=dtype) * np.asarray(v, dtype=dtype)
            gamma = stored[..., 0] + (dtype(np.pi) - shadow_angle(p, dtype))
            length = stored[..., 1] + (np.asarray(p, dtype=dtype) + np.asarray(v, dtype=dtype))
            mag = np.exp(stored[..., 2]) * ((de / pv) * (de / pv)) / w
    time = length + length * stored[..., 3]  # lookup.wgsl: delay = length · stored
    return {"gamma": gamma.astype(dtype), "length": length.astype(dtype),
            "magnification": mag.astype(dtype), "time": time.astype(dtype)}

"""Tone mapping: the linear image (Renderer.render) -> display-referred linear RGB in [0, 1] for the PNG.

    tonemap(linear, scene) -> (H, W, 3) float32 in [0, 1]   (then renderer.write_png encodes sRGB)

The linear image holds linear sRGB after the scene's `exposure` factor (Renderer.render applies it);
with physical radiance its luminance is that of a black body relative to a 6500 K black body at rest
(docs/photometry.md). The stages, in order, each one set by a Scene field:

1. `bloom` b in [0, 1]: the image becomes (1 − b)·L + b·(L ∗ G), G a normalised Gaussian of
   σ = BLOOM_SIGMA_FRACTION × image width: a share b of every pixel's light is spread into a wide halo
   (the total light is kept), so that bright sprites glow.
2. `auto_exposure`: the image is scaled by AUTO_KEY / L̄, L̄ = exp(mean(ln L)) the log-average
   luminance (Rec. 709 weights) over the lit pixels (L > AUTO_FLOOR; the black sky and the hole's
   shadow would otherwise pull it to zero).
3. `tonemap`: "clip" clips each channel to [0, 1] (ordinary scenes: the PNG is the sRGB encoding of the
   linear image, bit for bit); "aces" maps each channel through the fitted ACES filmic curve
   x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14) (Narkowicz 2015), which keeps the shadows linear and
   rolls highlights off smoothly towards 1.
"""

from __future__ import annotations

import numpy as np

#: Bloom halo: Gaussian σ as a fraction of the image width.
BLOOM_SIGMA_FRACTION = 0.01
#: Auto exposure: the log-average luminance of the lit pixels is mapped to this (a mid grey).
AUTO_KEY = 0.18
#: Auto exposure: pixels at or below this linear luminance do not count as lit.
AUTO_FLOOR = 1e-4
#: Largest finite value of the rgba16float target: an overflowed (infinite) pixel counts as this.
HALF_MAX = 65504.0
#: Rec. 709 / sRGB luminance weights of linear RGB.
LUMA = np.array([0.2126, 0.7152, 0.0722])


def luminance(linear: np.ndarray) -> np.ndarray:
    """Relative luminance Y of linear sRGB (..., 3) (Rec. 709 weights)."""
    return np.asarray(linear, float) @ LUMA


def auto_exposure_scale(linear: np.ndarray) -> float:
    """The factor AUTO_KEY / (log-average luminance of the lit pixels) of linear RGB (H, W, 3); 1 when
    no pixel is lit."""
    y = luminance(np.nan_to_num(linear, nan=0.0))
    lit = y[y > AUTO_FLOOR]
    if lit.size == 0:
        return 1.0
    return float(AUTO_KEY / np.exp(np.mean(np.log(lit))))


def aces_fitted(x: np.ndarray) -> np.ndarray:
    """Fitted ACES filmic curve (Narkowicz 2015) of linear values x >= 0, clipped to [0, 1]."""
    x = np.clip(x, 0.0, 1e4)  # (the curve is 1 to 6 digits there; larger values would overflow)
    return np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)


def bloom(linear: np.ndarray, strength: float) -> np.ndarray:
    """(1 − strength)·L + strength·(L ∗ G), G a normalised Gaussian of σ = BLOOM_SIGMA_FRACTION × width."""
    if strength <= 0.0:
        return linear
    from scipy.ndimage import gaussian_filter

    sigma = max(BLOOM_SIGMA_FRACTION * linear.shape[1], 0.5)
    halo = gaussian_filter(linear, sigma=(sigma, sigma, 0.0), mode="constant")
    return ((1.0 - strength) * linear + strength * halo).astype(np.float32)


def tonemap(linear: np.ndarray, scene=None, tonemap: str | None = None, auto_exposure: bool | None = None,
            bloom_strength: float | None = None) -> np.ndarray:
    """Display-referred linear RGB in [0, 1] of the linear image (H, W, 3), by the scene's tone-map
    settings (keyword arguments override them; no scene: clip only). Ordinary scenes ("clip", no auto
    exposure, no bloom) give the linear image clipped, exactly as the sRGB encoder would."""
    curve = tonemap if tonemap is not None else getattr(scene, "tonemap", "clip")
    auto = auto_exposure if auto_exposure is not None else getattr(scene, "auto_exposure", False)
    strength = bloom_strength if bloom_strength is not None else getattr(scene, "bloom", 0.0)
    img = np.nan_to_num(np.asarray(linear, np.float32), nan=0.0, posinf=HALF_MAX, neginf=0.0)
    img = bloom(img, float(strength))
    if auto:
        img = img * np.float32(auto_exposure_scale(img))
    if curve == "clip":
        return np.clip(img, 0.0, 1.0)
    if curve == "aces":
        return aces_fitted(img).astype(np.float32)
    raise ValueError(f"unknown tone curve {curve!r}")


def display_srgb(linear: np.ndarray, scene=None) -> np.ndarray:
    """(H, W, 3) uint8 sRGB of a linear frame through the scene's tone-map stage: what a PNG, a video
    frame and the viewer show."""
    from .renderer import encode_srgb

    return encode_srgb(tonemap(linear, scene))

"""Black-body colour as a 1D table: temperature (kelvin) -> linear sRGB.

Built once from Planck's law and the CIE 1931 2° colour-matching functions (colour-science data), then
cached as a .npy file in the user cache directory.

Normalisation (the choice): a texel holds (r, g, b, Y) where (r, g, b) is the linear-sRGB colour of a
black body at T scaled to unit luminance (Y_rgb = 1, negatives clipped) — so every temperature at rest
is equally bright and 6500 K is near white — and Y is the black body's luminance relative to 6500 K.
A static emitter at T seen with redshift f has an observed spectrum that is exactly a black body at
T' = f·T (I_ν/ν³ is invariant), so the shaders draw  rgb(T') · Y(T')/Y(T): the colour shifts and the
luminance changes by the physical ratio, while an unshifted object keeps unit luminance.

Radiance modes (RADIANCE_CODES, the value the shaders read in Material.bb.x / style.color.w; see
blackbody.wgsl): "color" draws rgb(T')·Y(T')/Y(T) as above (unit luminance at rest: ordinary objects);
"blackbody" draws the physical black body rgb(T')·Y(T'), whose luminance is the CIE Y of B_ν(T')
relative to a 6500 K black body at rest — the ratio of two pixels' luminances is then the ratio of their
black bodies' photopic luminances. Point sprites in "blackbody" mode are stars by flux (points.wgsl).

The table is uniform in ln T over [LUT_T_MIN, LUT_T_MAX]; above it the shader clamps, below it (and
for T = 0) it draws black.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import atomic_open

LUT_T_MIN = 200.0
#: Radiance mode name -> the code the shaders read (1: colour only, 2: physical black body / by flux).
RADIANCE_CODES = {"color": 1.0, "blackbody": 2.0}
LUT_T_MAX = 100000.0
LUT_SIZE = 1024
_VERSION = 2

# h c / k_B in nm·K
_C2 = 1.438776877e7


def _cmfs() -> tuple[np.ndarray, np.ndarray]:
    """CIE 1931 2° colour-matching functions: wavelengths (nm), values (n, 3)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour

    c = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    return np.asarray(c.wavelengths, float), np.asarray(c.values, float)


# XYZ -> linear sRGB (IEC 61966-2-1, D65)
_XYZ_TO_SRGB = np.array([[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]])


def _build(temps: np.ndarray) -> np.ndarray:
    """(len(temps), 4) float32 texels (r, g, b, Y/Y6500) as described in the module docstring."""
    lam, cmf = _cmfs()
    def xyz(t):
        planck = 1.0 / (lam[None, :] ** 5 * np.expm1(_C2 / (lam[None, :] * np.asarray(t, float)[:, None])))
        return planck @ cmf  # (n, 3), arbitrary common scale
    xyz_t = xyz(temps)
    y_ref = xyz(np.array([6500.0]))[0, 1]
    rgb = xyz_t @ _XYZ_TO_SRGB.T
    rgb = np.clip(rgb, 0.0, None)
    lum = rgb @ np.array([0.2126, 0.7152, 0.0722])
    out = np.empty((len(temps), 4), np.float32)
    out[:, :3] = rgb / lum[:, None]
    out[:, 3] = xyz_t[:, 1] / y_ref
    return out


def _cache_path() -> Path:
    import platformdirs

    return Path(platformdirs.user_cache_dir("bhraster")) / f"blackbody_lut_v{_VERSION}_{LUT_SIZE}.npy"


def blackbody_lut() -> np.ndarray:
    """The (LUT_SIZE, 4) float32 table, texel i at T = T_MIN·(T_MAX/T_MIN)^(i/(LUT_SIZE−1))."""
    path = _cache_path()
    try:
        lut = np.load(path)
        if lut.shape == (LUT_SIZE, 4):
            return lut
    except Exception:
        pass
    temps = LUT_T_MIN * (LUT_T_MAX / LUT_T_MIN) ** np.linspace(0.0, 1.0, LUT_SIZE)
    lut = _build(temps)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_open(path, suffix=".npy") as fh:
            np.save(fh, lut)
    except OSError:
        pass
    return lut


def blackbody_rgb(temperature, rest_temperature=None, radiance: str = "color") -> np.ndarray:
    """Linear sRGB the shaders draw for an emitter at rest temperature T seen at temperature T' (CPU
    reference of the shader's lookup; T' = temperature, T = rest_temperature or T')."""
    lut = blackbody_lut()
    def texel(t):
        x = np.log(np.clip(t, LUT_T_MIN, LUT_T_MAX) / LUT_T_MIN) / np.log(LUT_T_MAX / LUT_T_MIN) * (LUT_SIZE - 1)
        i = np.minimum(np.floor(x).astype(int), LUT_SIZE - 2)
        w = (x - i)[..., None]
        return lut[i] * (1 - w) + lut[i + 1] * w
    t1 = texel(np.asarray(temperature, float))
    if radiance == "blackbody":
        return t1[..., :3] * t1[..., 3:4]
    t0 = texel(np.asarray(rest_temperature if rest_temperature is not None else temperature, float))
    return t1[..., :3] * (t1[..., 3] / t0[..., 3])[..., None]

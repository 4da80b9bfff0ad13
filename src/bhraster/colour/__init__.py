"""Black-body colour (see blackbody.py)."""

from .blackbody import LUT_T_MAX, LUT_T_MIN, RADIANCE_CODES, blackbody_lut, blackbody_rgb

__all__ = ["blackbody_lut", "blackbody_rgb", "LUT_T_MIN", "LUT_T_MAX", "RADIANCE_CODES"]

"""Black-body colour (see blackbody.py)."""

from .blackbody import LUT_T_MAX, LUT_T_MIN, blackbody_lut, blackbody_rgb

__all__ = ["blackbody_lut", "blackbody_rgb", "LUT_T_MIN", "LUT_T_MAX"]

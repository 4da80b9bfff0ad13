"""Exact light rays of the Schwarzschild metric between a point and a static viewer."""

from .api import RaySolution, redshift, solve_rays

__all__ = ["RaySolution", "solve_rays", "redshift"]

"""Exact solutions and error norms for verification problems.

Noh implosion (:func:`noh_solution`), Sedov-Taylor blast wave
(:func:`sedov_solution`, :func:`sedov_alpha`), the ideal-gas Riemann problem (shock tubes:
:func:`riemann_solution`, :func:`riemann_star`), and norms for comparing
particle results with them (:func:`l1_error`, :func:`shock_position`,
:func:`peak_position`, :func:`mean_in_window`).  Units: cm, g, microseconds.
"""

from .noh import noh_post_shock_density, noh_solution
from .riemann import RiemannStar, riemann_solution, riemann_star
from .norms import l1_error, mean_in_window, peak_position, shock_position, sorted_radial_profile
from .sedov import sedov_alpha, sedov_solution

__all__ = [
    "noh_solution",
    "noh_post_shock_density",
    "sedov_solution",
    "sedov_alpha",
    "riemann_solution",
    "riemann_star",
    "RiemannStar",
    "l1_error",
    "shock_position",
    "peak_position",
    "mean_in_window",
    "sorted_radial_profile",
]

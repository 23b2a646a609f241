"""Error norms and feature locators for comparing particle data with exact solutions.

All functions take 1-D particle data (radius ``r`` in cm and a field sampled at
those radii, in the field's own units) in any order; they sort by radius
internally.

The L1 norm follows the "grid p-norm" of LLNL Spheral's test utilities
(``Pnorm.gridpnorm`` in src/SimulationControl/Pnorm.py, used by
tests/functional/Hydro/Noh/Noh-spherical-1d.py to check its density, pressure,
velocity, energy and h errors between r = 0.05 and 0.35).  What that
definition does, re-implemented here from its description:

* each particle, sorted by radius, owns the interval between the midpoints to
  its neighbours; the first and last particles' intervals end at the particle
  itself (so they get half the gap to their single neighbour);
* each interval is clipped to [r_min, r_max], and its clipped length is the
  particle's weight (particles wholly outside the window weigh zero; one just
  outside whose interval reaches into the window gets the overlapping part);
* L1 = sum(w_i |f_i - f_exact_i|) / sum(w_i).

So the result is the mean absolute error in the window, in the units of the
field: the integral over the window of the piecewise-constant error divided by
the window length covered by particles.  (The same Spheral script also writes
a cruder sum(|rho - rho_exact|) / N over all particles to its convergence
file; that is not what its pass/fail check uses.)
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["l1_error", "shock_position", "peak_position", "mean_in_window"]


def _profile(r, values, values_name: str = "values"):
    """Validate and return (r, values) as 1-D float arrays of equal length."""
    r = np.asarray(r, dtype=float)
    values = np.asarray(values, dtype=float)
    if r.ndim != 1:
        raise ValueError(f"r must be a 1-D array; got shape {r.shape}")
    if values.ndim != 1:
        raise ValueError(f"{values_name} must be a 1-D array; got shape {values.shape}")
    if r.size == 0:
        raise ValueError("r must not be empty")
    if values.size != r.size:
        raise ValueError(
            f"{values_name} must have the same length as r ({values.size} != {r.size})"
        )
    if not np.all(np.isfinite(r)):
        raise ValueError("r must contain only finite values")
    return r, values


def sorted_radial_profile(stress_fields: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Radius [cm] (the first coordinate), density [g/cc] and pressure [Mbar] of a 1D run's
    stress particles (``Simulation.fields()["stress"]``), sorted by radius."""
    r = stress_fields["positions"][:, 0]
    order = np.argsort(r)
    return r[order], stress_fields["density"][order], stress_fields["pressure"][order]


def _window(r: np.ndarray, r_min, r_max) -> np.ndarray:
    """Validate the window and return the mask of particles inside it."""
    try:
        r_min = float(r_min)
        r_max = float(r_max)
    except (TypeError, ValueError):
        raise ValueError(f"r_min and r_max must be real numbers; got {r_min!r}, {r_max!r}") from None
    if math.isnan(r_min) or math.isnan(r_max):
        raise ValueError("r_min and r_max must not be NaN")
    if not r_min < r_max:
        raise ValueError(f"r_min must be < r_max; got r_min={r_min}, r_max={r_max}")
    mask = (r >= r_min) & (r <= r_max)
    if not np.any(mask):
        raise ValueError(
            f"the window r_min={r_min} <= r <= r_max={r_max} contains no particles"
        )
    return mask


def _cell_weights(r: np.ndarray, r_min: float, r_max: float) -> np.ndarray:
    """Length of each particle's 1-D cell clipped to [r_min, r_max] (see module doc)."""
    order = np.argsort(r, kind="stable")
    rs = r[order]
    mid = 0.5 * (rs[1:] + rs[:-1])
    lower = np.concatenate(([rs[0]], mid))
    upper = np.concatenate((mid, [rs[-1]]))
    lower = np.clip(lower, r_min, r_max)
    upper = np.clip(upper, r_min, r_max)
    weights = np.empty_like(r)
    weights[order] = upper - lower
    return weights


def l1_error(r, values, exact_values, r_min, r_max, weights=None) -> float:
    """Weighted mean absolute error of ``values`` against ``exact_values``.

    L1 = sum_i w_i |values_i - exact_values_i| / sum_i w_i, the sums running
    over the window r_min <= r <= r_max.

    By default w_i is the particle's spacing: the distance between the
    midpoints to its two sorted neighbours (half the distance between the two
    neighbours), one-sided at the ends (half the gap to the single neighbour),
    with every such cell clipped to [r_min, r_max].  This matches LLNL
    Spheral's ``Pnorm.gridpnorm(1, rmin, rmax)`` as used by its Noh tests (see
    the module docstring); because of the clipping, a particle just outside the
    window whose cell reaches into it contributes the overlapping part.

    With explicit ``weights`` (e.g. particle volumes or masses), the particles
    with r_min <= r <= r_max are used with those weights, unclipped.

    Parameters
    ----------
    r : array_like, shape (N,)
        Particle radii (or positions) in cm; any order.
    values, exact_values : array_like, shape (N,)
        Computed and exact field values at ``r`` (any units).
    r_min, r_max : float
        Window limits in cm, r_min < r_max; the window must contain a particle.
    weights : array_like, shape (N,), optional
        Non-negative weights replacing the default spacing.

    Returns
    -------
    float
        The mean absolute error, in the units of the field.  NaN values inside
        the window propagate to the result.

    Raises
    ------
    ValueError
        On mismatched lengths or non-1-D input (naming ``values``,
        ``exact_values`` or ``weights``), r_min >= r_max, an empty window,
        negative weights, or zero total weight in the window.
    """
    r, values = _profile(r, values, "values")
    _, exact_values = _profile(r, exact_values, "exact_values")
    inside = _window(r, r_min, r_max)
    r_min, r_max = float(r_min), float(r_max)

    if weights is None:
        w = _cell_weights(r, r_min, r_max)
        # Cells of particles beyond the window have zero length after
        # clipping; selecting them out keeps NaNs there from leaking in.
        use = w > 0.0
    else:
        _, w = _profile(r, weights, "weights")
        if np.any(~np.isfinite(w)) or np.any(w < 0.0):
            raise ValueError("weights must be finite and non-negative")
        use = inside
    total = float(np.sum(w[use]))
    if not total > 0.0:
        raise ValueError(
            "weights sum to zero inside the window (need at least two distinct radii "
            "or positive weights there)"
        )
    err = np.abs(values[use] - exact_values[use])
    return float(np.sum(w[use] * err) / total)


def shock_position(r, values, level) -> float:
    """Outermost radius where a profile falls through ``level`` going outward.

    The profile is sorted by radius; a crossing is a pair of consecutive
    particles with values[i] >= level > values[i+1].  The outermost such pair
    is used and the radius is interpolated linearly between the two particles
    (e.g. level = 32 g/cc locates the Noh shock, whose density jumps from 64 to
    16 for spherical gamma = 5/3).

    Parameters
    ----------
    r : array_like, shape (N,)
        Radii in cm, any order.
    values : array_like, shape (N,)
        Field values at ``r``.
    level : float
        The level to cross (field units).

    Returns
    -------
    float
        Radius in cm of the crossing, or NaN if the profile never falls
        through ``level``.

    Raises
    ------
    ValueError
        On mismatched lengths (naming ``values``) or a non-finite ``level``.
    """
    r, values = _profile(r, values, "values")
    try:
        level = float(level)
    except (TypeError, ValueError):
        raise ValueError(f"level must be a real number; got {level!r}") from None
    if not math.isfinite(level):
        raise ValueError(f"level must be finite; got {level!r}")
    order = np.argsort(r, kind="stable")
    rs, vs = r[order], values[order]
    falls = np.flatnonzero((vs[:-1] >= level) & (vs[1:] < level))
    if falls.size == 0:
        return math.nan
    i = falls[-1]
    v0, v1 = vs[i], vs[i + 1]
    # v0 >= level > v1, so v0 - v1 > 0 and the fraction lies in [0, 1).
    frac = (v0 - level) / (v0 - v1)
    return float(rs[i] + frac * (rs[i + 1] - rs[i]))


def peak_position(r, values, refine: bool = True) -> tuple[float, float]:
    """Radius and value of a profile's maximum (e.g. the Sedov peak pressure).

    The largest sample (ignoring NaNs) is found after sorting by radius.  With
    ``refine`` and an interior maximum, the parabola through it and its two
    neighbours is used instead: its vertex gives a sub-spacing estimate of the
    peak position and height.  Refinement is skipped (the sample itself is
    returned) at the ends, for coincident radii, or when the three points are
    not strictly concave.

    Parameters
    ----------
    r, values : array_like, shape (N,)
        Radii in cm (any order) and the field values there, as for
        :func:`shock_position`.
    refine : bool
        Whether to apply the parabolic refinement (default True).

    Returns
    -------
    (float, float)
        (radius in cm, peak value in field units).

    Raises
    ------
    ValueError
        On mismatched lengths (naming ``values``) or if every value is NaN.
    """
    r, values = _profile(r, values, "values")
    if np.all(np.isnan(values)):
        raise ValueError("values must contain at least one non-NaN entry")
    order = np.argsort(r, kind="stable")
    rs, vs = r[order], values[order]
    i = int(np.nanargmax(vs))
    r_peak, v_peak = float(rs[i]), float(vs[i])
    if not refine or i == 0 or i == rs.size - 1:
        return r_peak, v_peak
    x0, x1, x2 = rs[i - 1 : i + 2]
    y0, y1, y2 = vs[i - 1 : i + 2]
    if not (x0 < x1 < x2) or not np.all(np.isfinite([y0, y2])):
        return r_peak, v_peak
    # Newton divided differences: p(x) = y0 + d01 (x - x0) + c (x - x0)(x - x1).
    d01 = (y1 - y0) / (x1 - x0)
    d12 = (y2 - y1) / (x2 - x1)
    c = (d12 - d01) / (x2 - x0)
    if not c < 0.0:
        return r_peak, v_peak
    x_vertex = 0.5 * (x0 + x1) - d01 / (2.0 * c)
    y_vertex = y0 + d01 * (x_vertex - x0) + c * (x_vertex - x0) * (x_vertex - x1)
    return float(x_vertex), float(y_vertex)


def mean_in_window(r, values, r_min, r_max) -> float:
    """Arithmetic mean of ``values`` over the particles with r_min <= r <= r_max.

    Parameters
    ----------
    r : array_like, shape (N,)
        Radii in cm.
    values : array_like, shape (N,)
        Field values at ``r``.
    r_min, r_max : float
        Window limits in cm, r_min < r_max; at least one particle must lie in
        the window.

    Returns
    -------
    float
        The unweighted mean, in the units of the field.

    Raises
    ------
    ValueError
        On mismatched lengths (naming ``values``), r_min >= r_max, or an empty
        window.
    """
    r, values = _profile(r, values, "values")
    inside = _window(r, r_min, r_max)
    return float(np.mean(values[inside]))

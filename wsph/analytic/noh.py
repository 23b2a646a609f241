"""Exact solution of the Noh (1987) implosion problem.

A cold (zero-pressure) ideal gas of uniform density ``rho0`` moves towards the
origin (the symmetry plane, axis or centre) with uniform speed ``u0``.  An
infinitely strong shock forms at the origin at ``t = 0`` and moves outward at
constant speed, leaving the gas behind it at rest.

References (facts used, not text): W. F. Noh, "Errors for calculations of strong
shocks using an artificial viscosity and an artificial heat flux", J. Comput.
Phys. 72, 78-120 (1987); the general-gamma / general-geometry form as written in
Gehmeyr, Cheng & Mihalas, Shock Waves 7, 255-274 (1997).

Units: cm, g, microseconds.  Velocity cm/us, density g/cc, pressure Mbar,
specific internal energy Mbar*cc/g (= 1e12 erg/g = (cm/us)^2).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["noh_solution", "noh_post_shock_density"]

_GEOMETRY_NAMES = {"planar": 1, "cylindrical": 2, "spherical": 3}


def _geometry_dimension(geometry) -> int:
    """Return the symmetry dimension n (1, 2 or 3) of ``geometry``.

    Accepts "planar", "cylindrical", "spherical" (case-insensitive) or the
    integers 1, 2, 3.  Shared with :mod:`wsph.analytic.sedov`.
    """
    # bool is an int subclass; True/False as a geometry is surely a mistake.
    if isinstance(geometry, (int, np.integer)) and not isinstance(geometry, bool):
        if int(geometry) in (1, 2, 3):
            return int(geometry)
    elif isinstance(geometry, str):
        key = geometry.strip().lower()
        if key in _GEOMETRY_NAMES:
            return _GEOMETRY_NAMES[key]
    raise ValueError(
        f"geometry must be 'planar', 'cylindrical', 'spherical' or 1, 2, 3; got {geometry!r}"
    )


def _check_positive(name: str, value, allow_zero: bool = False) -> float:
    """Convert a scalar parameter to float, rejecting non-finite / non-positive values."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number; got {value!r}") from None
    if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}; got {value!r}")
    return value


def _check_gamma(gamma) -> float:
    """Validate the ratio of specific heats (must be a finite number > 1)."""
    try:
        gamma = float(gamma)
    except (TypeError, ValueError):
        raise ValueError(f"gamma must be a real number > 1; got {gamma!r}") from None
    if not math.isfinite(gamma) or gamma <= 1.0:
        raise ValueError(f"gamma must be finite and > 1; got {gamma!r}")
    return gamma


def _check_radii(r) -> np.ndarray:
    """Return ``r`` as a float array, rejecting negative or non-finite radii."""
    r = np.asarray(r, dtype=float)
    if r.size and not np.all(np.isfinite(r)):
        raise ValueError("r must contain only finite values")
    if r.size and np.any(r < 0.0):
        raise ValueError("r must be non-negative (a distance from the origin)")
    return r


def noh_post_shock_density(gamma: float, geometry="spherical", rho0: float = 1.0) -> float:
    """Density of the shocked gas in the Noh problem.

    rho_shocked = rho0 * ((gamma + 1) / (gamma - 1))**n, with n = 1, 2, 3 for
    planar, cylindrical, spherical geometry.  For gamma = 5/3 this is 4, 16 and
    64 times ``rho0``.

    Parameters
    ----------
    gamma : float
        Ratio of specific heats, > 1.
    geometry : {"planar", "cylindrical", "spherical"} or {1, 2, 3}
    rho0 : float
        Initial (unshocked, t = 0) density in g/cc, > 0.

    Returns
    -------
    float
        Post-shock density in g/cc.
    """
    gamma = _check_gamma(gamma)
    n = _geometry_dimension(geometry)
    rho0 = _check_positive("rho0", rho0)
    return rho0 * ((gamma + 1.0) / (gamma - 1.0)) ** n


def noh_solution(r, t, gamma: float = 5.0 / 3.0, geometry="spherical",
                 rho0: float = 1.0, u0: float = 1.0) -> dict:
    """Exact Noh implosion solution at radii ``r`` and time ``t``.

    The gas starts cold (p = e = 0) with density ``rho0`` and radial velocity
    ``-u0`` everywhere.  The shock sits at r_s = (gamma - 1) u0 t / 2.

    * Shocked region, r <= r_s (for t > 0): rho = rho0 ((gamma+1)/(gamma-1))**n,
      u = 0, e = u0**2 / 2, p = (gamma - 1) rho e.
    * Unshocked region, r > r_s: the gas is still in free fall, so converging
      flow piles it up as rho = rho0 (1 + u0 t / r)**(n - 1); u = -u0, p = e = 0.

    A point lying exactly on the shock gets the shocked state.  At t = 0 every
    point, r = 0 included, has the initial state (rho0, -u0, 0, 0).

    Parameters
    ----------
    r : array_like, shape (N,) (any shape is accepted)
        Distance from the symmetry plane / axis / centre in cm, >= 0.
    t : float
        Time in microseconds, >= 0.
    gamma : float
        Ratio of specific heats, > 1 (default 5/3).
    geometry : {"planar", "cylindrical", "spherical"} or {1, 2, 3}
    rho0 : float
        Initial density in g/cc, > 0.
    u0 : float
        Initial inflow speed in cm/us, > 0 (the velocity is -u0).

    Returns
    -------
    dict
        ``rho`` (g/cc), ``u`` (radial velocity, cm/us, negative = inflow),
        ``p`` (Mbar), ``e`` (specific internal energy, Mbar*cc/g): float arrays
        with the shape of ``r``; ``shock_radius`` (cm) and ``shock_speed``
        (cm/us): floats.

    Raises ``ValueError`` naming the offending parameter if gamma <= 1, t < 0,
    rho0 <= 0, u0 <= 0, r has a negative or non-finite entry, or geometry is unknown.
    """
    gamma = _check_gamma(gamma)
    n = _geometry_dimension(geometry)
    t = _check_positive("t", t, allow_zero=True)
    rho0 = _check_positive("rho0", rho0)
    u0 = _check_positive("u0", u0)
    r = _check_radii(r)
    shape, r = r.shape, r.reshape(-1)  # a flat copy: scalar input behaves like any other shape

    shock_speed = 0.5 * (gamma - 1.0) * u0
    shock_radius = shock_speed * t

    shocked = (r <= shock_radius) if t > 0.0 else np.zeros(r.shape, dtype=bool)

    # Unshocked gas: mass conservation for uniform inflow gives the (n - 1)
    # power of the area ratio.  Evaluate u0*t/r only where r > 0 so that the
    # origin (which is shocked for t > 0, and has ratio 0 at t = 0) never
    # produces 0/0.
    ratio = np.zeros(r.shape, dtype=float)
    np.divide(u0 * t, r, out=ratio, where=r > 0.0)
    rho = rho0 * (1.0 + ratio) ** (n - 1)
    u = np.full(r.shape, -u0, dtype=float)
    e = np.zeros(r.shape, dtype=float)

    rho_shocked = rho0 * ((gamma + 1.0) / (gamma - 1.0)) ** n
    rho[shocked] = rho_shocked
    u[shocked] = 0.0
    # All of the inflow kinetic energy is converted to heat at the shock.
    e[shocked] = 0.5 * u0 * u0
    p = (gamma - 1.0) * rho * e

    return {
        "rho": rho.reshape(shape),
        "u": u.reshape(shape),
        "p": p.reshape(shape),
        "e": e.reshape(shape),
        "shock_radius": float(shock_radius),
        "shock_speed": float(shock_speed),
    }

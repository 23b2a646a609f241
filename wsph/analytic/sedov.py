"""Sedov-Taylor point-blast similarity solution (uniform, cold background).

An energy ``energy`` is released at t = 0 on the symmetry plane (planar), axis
(cylindrical) or point (spherical) of a uniform ideal gas with density ``rho0``
and zero pressure.  The resulting strong shock is at

    r_s(t) = (energy / (alpha * rho0))**(1/(n+2)) * t**(2/(n+2)),

n = 1, 2, 3, and the flow behind it is self-similar in xi = r / r_s.

Method
------
Write rho = rho0 R(xi), u = D phi(xi), p = rho0 D^2 P(xi) with D = dr_s/dt =
2 r_s / ((n+2) t).  Substituting into the 1-D Euler equations (continuity,
momentum, and entropy conservation along particle paths) gives three linear
equations in R', phi', P' which are solved explicitly (see ``_rhs``).  They are
integrated inward from the strong-shock (Rankine-Hugoniot) state at xi = 1 with
an adaptive Dormand-Prince 5(4) Runge-Kutta scheme, using x = ln(xi) as the
independent variable and ln R, Phi = phi/xi, P as unknowns: all three stay
finite and smooth as xi -> 0 whereas R itself falls off like xi**(n/(gamma-1)).

Integrating all three equations as they stand is numerically unstable near
the centre (a saddle point, where round-off grows like xi**-n inward), so
Sedov's energy integral -- energy conservation inside every similarity
surface -- is used to express R xi^2 / P through Phi; Phi then obeys a
one-dimensional equation whose central fixed point Phi = 1/gamma attracts the
inward integration, and P follows by quadrature.  Once the flow has reached
its central asymptotic regime (R xi^2 / P < 1e-12) the leading-order
expansion (Phi -> 1/gamma, P -> P_centre, R ~ xi**(n/(gamma-1))) plus its
first correction, matched to the last integrated point, is used down to
xi = 0.

The constant alpha follows from energy conservation,
alpha = (2/(n+2))^2 * sigma_n * integral_0^1 (R phi^2/2 + P/(gamma-1)) xi^(n-1) dxi,
with sigma_n = 4 pi, 2 pi, 2 for spherical, cylindrical, planar; the
integral is carried along with the ODE solution as an extra unknown.

Energy convention
-----------------
``energy`` is always the TOTAL energy of the blast: Mbar*cc for spherical,
Mbar*cc per cm of length for cylindrical, and Mbar*cc per cm^2 of area for
planar, counting the WHOLE slab (both sides of the plane, -r_s < x < r_s).
Values of alpha obtained here for gamma = 1.4:

    spherical    0.851072    (Kamm & Timmes 2007, LA-UR-07-2849: 0.8510)
    cylindrical  0.984074    (Kamm & Timmes: 0.9840)
    planar       1.077486    (= 2 x 0.538743; Kamm & Timmes: 0.5385)

Kamm & Timmes's planar value is for half of the slab: their energy integral
uses dV = dr over 0 <= r <= r_s only (as do the LANL ExactPack "standard
planar Sedov" parameters, E0 = 0.0673185 for r_s = 0.5 at t = 1, i.e.
alpha = 0.538548).  To reproduce a half-slab (Kamm & Timmes) planar problem
pass ``energy = 2 * E0``.  The ExactPack parameters imply planar and
cylindrical alphas (0.538548 and 0.984042) smaller than the ones here by
3.6e-4 and 3.3e-5 (relative).  The values here were checked during
development against a separate fine quadrature of Sedov's closed-form
solution (agreement ~1e-10); the gap behaves like energy missed very near
the centre, where only planar and cylindrical geometry carry much of it.

Range of validity: any gamma > 1 for planar and cylindrical geometry,
1 < gamma < 7 for spherical.  For a uniform spherical background gamma = 7
is the singular case and gamma > 7 the "vacuum" case of Kamm & Timmes 2007
(the shocked gas leaves an evacuated core); neither is implemented and both
raise ValueError.

Units: cm, g, microseconds; velocity cm/us, pressure Mbar, specific internal
energy Mbar*cc/g.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .noh import _check_gamma, _check_positive, _check_radii, _geometry_dimension

__all__ = ["sedov_solution", "sedov_alpha"]

# Integration accuracy: alpha and the profiles come out accurate to ~1e-9.
_RTOL = 1.0e-10
_ATOL = 1.0e-12
# Largest step in x = ln(xi): keeps the stored table dense enough for cubic
# Hermite interpolation between its points to be about as accurate as the
# integration itself.
_MAX_STEP = 0.02
# Hand over to the central asymptotic expansion once R xi^2 / P, the size of
# the terms it neglects, drops below this (the first correction is kept, so
# the remaining error is of order its square)...
_SWITCH_LEVEL = 1.0e-12
# ...or at the latest at this xi, which only bounds the work for large gamma,
# where R falls off slowly.
_XI_FLOOR = 1.0e-10

# Dormand & Prince (1980) RK5(4)7M coefficients.
_DP_C = (0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0)
_DP_A = (
    (),
    (1.0 / 5.0,),
    (3.0 / 40.0, 9.0 / 40.0),
    (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0),
    (19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0),
    (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0),
    (35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0),
)
_DP_B5 = np.array([35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0,
                   -2187.0 / 6784.0, 11.0 / 84.0, 0.0])
_DP_B4 = np.array([5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0,
                   -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0])

_SIGMA = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


def _rhs(x: float, y: np.ndarray, gamma: float, n: int) -> np.ndarray:
    """d/dx of [ln R, Phi, P, Q] for x = ln(xi).

    The Euler equations in similarity form (primes are d/dxi, w = phi - xi,
    k = n/2, j = n - 1) are linear in the derivatives:

        w R' + R phi'           = -j R phi / xi
        w phi' + P' / R         =  k phi
        w P' + gamma P phi'     = -gamma j P phi / xi + 2 k P

    Eliminating P' gives phi' in terms of Phi = phi/xi and s = R xi^2 / P.
    Energy conservation inside every similarity surface (Sedov's energy
    integral, (xi - phi)(R phi^2/2 + P/(gamma-1)) = P phi) fixes s as a
    function of Phi alone, s = 2 (gamma Phi - 1) / ((gamma-1)(1-Phi) Phi^2).
    Using it makes Phi obey a one-dimensional equation whose central fixed
    point Phi = 1/gamma attracts the inward integration; with P integrated
    independently the centre would be a saddle point and round-off would grow
    like xi^-n.  P itself then follows by quadrature.  Q accumulates the
    energy integral from xi up to 1.
    """
    ln_r, phi_red, pres, _ = y
    j = n - 1
    k = 0.5 * n
    s = 2.0 * (gamma * phi_red - 1.0) / ((gamma - 1.0) * (1.0 - phi_red) * phi_red * phi_red)
    wr = phi_red - 1.0  # w / xi
    # The denominator is (c^2 - w^2) R / P: positive because the flow behind the
    # shock is subsonic relative to the similarity lines.
    dphi = ((2.0 * k - gamma * j * phi_red) - k * wr * phi_red * s) / (gamma - wr * wr * s)
    d_phi_red = dphi - phi_red
    d_ln_r = -(dphi + j * phi_red) / wr
    dens_xi2 = math.exp(ln_r + 2.0 * x)  # R xi^2, which vanishes at the centre
    d_pres = dens_xi2 * (k * phi_red - wr * dphi)
    d_q = -(0.5 * dens_xi2 * phi_red * phi_red + pres / (gamma - 1.0)) * math.exp(n * x)
    return np.array([d_ln_r, d_phi_red, d_pres, d_q])


@dataclass(frozen=True)
class _Profile:
    """Tabulated similarity profile for one (gamma, n); read-only arrays."""

    gamma: float
    n: int
    alpha: float
    x: np.ndarray        # ln(xi), ascending, last entry 0 (the shock)
    y: np.ndarray        # (M, 3): ln R, Phi, P at x
    dy: np.ndarray       # (M, 3): their x-derivatives
    x_switch: float      # below this, the asymptotic form is used
    exponent: float      # a = n/(gamma-1): R ~ xi**a near the centre
    ln_r_switch: float
    slope_ln_r: float    # d ln R / dx at x_switch
    phi_switch: float
    p_switch: float
    p_centre: float


def _integrate(gamma: float, n: int):
    """Integrate the similarity ODEs from the shock (x = 0) towards the centre."""
    gp1, gm1 = gamma + 1.0, gamma - 1.0
    # Strong-shock jump conditions in reduced form.
    y = np.array([math.log(gp1 / gm1), 2.0 / gp1, 2.0 / gp1, 0.0])
    x = 0.0
    f = _rhs(x, y, gamma, n)
    xs, ys, fs = [x], [y], [f]

    x_floor = math.log(_XI_FLOOR)
    h = -1.0e-4
    for _ in range(200000):
        # Stage evaluations; the 7th stage is the derivative at the new point
        # (first-same-as-last), so it is reused for the next step.
        k = [f]
        for s in range(1, 7):
            ys_stage = y + h * sum(a * kk for a, kk in zip(_DP_A[s], k))
            k.append(_rhs(x + _DP_C[s] * h, ys_stage, gamma, n))
        kmat = np.array(k)
        y5 = y + h * (_DP_B5 @ kmat)
        err_vec = h * ((_DP_B5 - _DP_B4) @ kmat)
        scale = _ATOL + _RTOL * np.maximum(np.abs(y), np.abs(y5))
        err = math.sqrt(float(np.mean((err_vec / scale) ** 2)))
        if not math.isfinite(err) or abs(h) < 1.0e-14:
            raise RuntimeError(
                f"Sedov similarity integration failed near xi = {math.exp(x):.3g} "
                f"(gamma={gamma}, n={n})"
            )
        if err <= 1.0:
            x, y, f = x + h, y5, kmat[6]
            xs.append(x)
            ys.append(y)
            fs.append(f)
            level = math.exp(y[0] + 2.0 * x) / y[2]
            if level < _SWITCH_LEVEL or x <= x_floor:
                break
        # Standard step-size update for a 5th-order local error, bounded.
        factor = 0.9 * err ** -0.2 if err > 0.0 else 5.0
        h = h * min(5.0, max(0.2, factor))
        h = -min(abs(h), _MAX_STEP)
    else:  # pragma: no cover - would indicate a broken right-hand side
        raise RuntimeError(f"Sedov similarity integration did not converge (gamma={gamma}, n={n})")
    return np.array(xs), np.array(ys), np.array(fs)


@functools.lru_cache(maxsize=64)
def _similarity_profile(gamma: float, n: int) -> _Profile:
    """Compute (once per (gamma, n)) the similarity profile and alpha."""
    xs, ys, fs = _integrate(gamma, n)
    a = n / (gamma - 1.0)
    x_sw = float(xs[-1])
    ln_r_sw, phi_sw, p_sw, q_sw = (float(v) for v in ys[-1])
    slope_ln_r = float(fs[-1][0])
    # Inside the switch point P = P_c + C xi^(a+2): the first correction to a
    # constant central pressure scales like R xi^2.  Fix C from dP/dx there.
    c_term = float(fs[-1][2]) / (a + 2.0)
    p_centre = p_sw - c_term

    # Energy integral inside the switch radius from the asymptotic form.
    xi_sw = math.exp(x_sw)
    inner = (
        p_centre * xi_sw ** n / (n * (gamma - 1.0))
        + c_term * xi_sw ** n / ((gamma - 1.0) * (n + a + 2.0))
        + 0.5 * math.exp(ln_r_sw) * phi_sw ** 2 * xi_sw ** (n + 2) / (n + a + 2.0)
    )
    integral = q_sw + inner
    alpha = (2.0 / (n + 2.0)) ** 2 * _SIGMA[n] * integral

    # Store in ascending x for searchsorted.
    x_tab = xs[::-1].copy()
    y_tab = ys[::-1, :3].copy()
    dy_tab = fs[::-1, :3].copy()
    for arr in (x_tab, y_tab, dy_tab):
        arr.flags.writeable = False
    return _Profile(gamma=gamma, n=n, alpha=float(alpha), x=x_tab, y=y_tab, dy=dy_tab,
                    x_switch=x_sw, exponent=a, ln_r_switch=ln_r_sw, slope_ln_r=slope_ln_r,
                    phi_switch=phi_sw, p_switch=p_sw, p_centre=p_centre)


def _hermite(prof: _Profile, x: np.ndarray) -> np.ndarray:
    """Cubic Hermite interpolation of (ln R, Phi, P) at x within the table."""
    idx = np.clip(np.searchsorted(prof.x, x, side="right") - 1, 0, prof.x.size - 2)
    x0 = prof.x[idx]
    h = prof.x[idx + 1] - x0
    s = ((x - x0) / h)[:, None]
    h = h[:, None]
    y0, y1 = prof.y[idx], prof.y[idx + 1]
    d0, d1 = prof.dy[idx], prof.dy[idx + 1]
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * d0
            + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * d1)


def _reduced_state(prof: _Profile, xi: np.ndarray):
    """ln R, Phi, P at 0 <= xi <= 1 (1-D arrays); ln R = -inf at xi = 0."""
    ln_r = np.empty_like(xi)
    phi = np.empty_like(xi)
    pres = np.empty_like(xi)
    with np.errstate(divide="ignore"):
        x = np.log(xi)
    outer = x >= prof.x_switch
    if np.any(outer):
        vals = _hermite(prof, x[outer])
        ln_r[outer], phi[outer], pres[outer] = vals[:, 0], vals[:, 1], vals[:, 2]
    inner = ~outer
    if np.any(inner):
        dx = x[inner] - prof.x_switch          # <= 0, -inf at the centre
        a = prof.exponent
        # Correction terms decay like xi^(a+2) towards the centre.
        decay = np.exp((a + 2.0) * dx)
        ln_r[inner] = (prof.ln_r_switch + a * dx
                       + (prof.slope_ln_r - a) / (a + 2.0) * (decay - 1.0))
        phi[inner] = 1.0 / prof.gamma + (prof.phi_switch - 1.0 / prof.gamma) * decay
        pres[inner] = prof.p_centre + (prof.p_switch - prof.p_centre) * decay
    return ln_r, phi, pres


def _check_sedov_gamma(gamma, n: int) -> float:
    """Validate gamma, including the spherical gamma < 7 restriction."""
    gamma = _check_gamma(gamma)
    if n == 3 and gamma >= 7.0:
        raise ValueError(
            f"gamma must be < 7 for spherical Sedov (gamma = 7 is the singular and "
            f"gamma > 7 the vacuum case, not implemented); got {gamma!r}"
        )
    return gamma


def sedov_alpha(gamma: float = 1.4, geometry="spherical") -> float:
    """Dimensionless energy constant alpha of the Sedov-Taylor blast wave.

    Defined by energy = alpha * rho0 * r_s**(n+2) / t**2 with ``energy`` the
    TOTAL blast energy (planar: both halves of the slab, per unit area).
    For gamma = 1.4: 0.851072 spherical, 0.984074 cylindrical, 1.077486
    planar (twice the half-slab value 0.5387 of the Kamm & Timmes 2007
    convention; see the module docstring).  gamma = 5/3: 0.493590 spherical.

    ``gamma`` and ``geometry`` as for :func:`sedov_solution`.  Returns alpha
    (dimensionless), computed once per (gamma, geometry) and cached.
    """
    n = _geometry_dimension(geometry)
    gamma = _check_sedov_gamma(gamma, n)
    return _similarity_profile(gamma, n).alpha


def sedov_solution(r, t, energy, rho0: float = 1.0, gamma: float = 1.4,
                   geometry="spherical") -> dict:
    """Sedov-Taylor blast-wave solution at radii ``r`` and time ``t``.

    Parameters
    ----------
    r : array_like, shape (N,) (any shape is accepted)
        Distance from the blast plane / axis / point in cm, >= 0.
    t : float
        Time since the energy release in microseconds, >= 0.  At t = 0 the
        background state is returned everywhere (the energy is a delta
        function at the origin) and shock_radius is 0.
    energy : float
        Total blast energy, > 0: Mbar*cc (spherical), Mbar*cc/cm (cylindrical,
        per unit length), Mbar*cc/cm^2 (planar, per unit area of the WHOLE slab
        on both sides of the plane; see the module docstring).
    rho0 : float
        Background density in g/cc, > 0.  The background pressure is zero.
    gamma : float
        Ratio of specific heats, > 1 (and < 7 for spherical geometry).
    geometry : {"planar", "cylindrical", "spherical"} or {1, 2, 3}

    Returns
    -------
    dict
        Arrays with the shape of ``r``: ``rho`` (g/cc), ``u`` (radial velocity,
        cm/us), ``p`` (Mbar), ``e`` (specific internal energy, Mbar*cc/g).
        Scalars: ``shock_radius`` (cm), ``shock_speed`` (cm/us), ``alpha``.

        For r <= shock_radius the similarity profile is used (a point exactly
        on the shock gets the post-shock state); for r > shock_radius the
        undisturbed background (rho0, 0, 0, 0).  Towards the centre rho -> 0
        like r**(n/(gamma-1)), u -> 0 and p -> a finite value; e = p/((gamma-1)
        rho) therefore diverges, and at r = 0 exactly it is returned as +inf
        (never NaN).  Exclude the centre when forming error norms of ``e``.

    Raises
    ------
    ValueError
        If gamma <= 1 (or >= 7 for spherical), t < 0, energy <= 0, rho0 <= 0,
        r has a negative or non-finite entry, or geometry is unknown (the
        parameter is named).
    """
    n = _geometry_dimension(geometry)
    gamma = _check_sedov_gamma(gamma, n)
    t = _check_positive("t", t, allow_zero=True)
    energy = _check_positive("energy", energy)
    rho0 = _check_positive("rho0", rho0)
    r = _check_radii(r)
    prof = _similarity_profile(gamma, n)
    shock_radius, shock_speed = 0.0, math.inf
    if t > 0.0:
        shock_radius = (energy / (prof.alpha * rho0)) ** (1.0 / (n + 2)) * t ** (2.0 / (n + 2))
        shock_speed = 2.0 * shock_radius / ((n + 2) * t)
    fields = _blast_fields(prof, r.reshape(-1), shock_radius, shock_speed, rho0, gamma)
    out = {name: values.reshape(r.shape) for name, values in fields.items()}
    out.update(shock_radius=float(shock_radius), shock_speed=float(shock_speed), alpha=prof.alpha)
    return out


def _blast_fields(prof: _Profile, r: np.ndarray, shock_radius: float, shock_speed: float, rho0: float,
                  gamma: float) -> dict:
    """``rho``, ``u``, ``p``, ``e`` at the radii ``r`` (N,) [cm]: the similarity profile up to
    ``shock_radius`` [cm] (none when it is 0: the blast at t = 0), the background outside."""
    rho = np.full(r.shape, rho0, dtype=float)
    u = np.zeros(r.shape, dtype=float)
    p = np.zeros(r.shape, dtype=float)
    e = np.zeros(r.shape, dtype=float)
    inside = r <= shock_radius
    if shock_radius > 0.0 and np.any(inside):
        xi = r[inside] / shock_radius
        ln_r, phi, pres = _reduced_state(prof, xi)
        rho[inside] = rho0 * np.exp(ln_r)
        u[inside] = shock_speed * xi * phi
        p[inside] = rho0 * shock_speed ** 2 * pres
        # e from logarithms so that the vanishing central density cannot
        # produce 0/0; it only overflows to +inf (at, or absurdly near, r = 0).
        with np.errstate(over="ignore"):
            e[inside] = shock_speed ** 2 * pres * np.exp(-ln_r) / (gamma - 1.0)
    return {"rho": rho, "u": u, "p": p, "e": e}

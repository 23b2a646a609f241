"""Exact solution of the Riemann problem for ideal and stiffened gases (planar shock tubes).

Two uniform states ``left = (rho, u, p)`` for x < x0 and ``right`` for x > x0 at t = 0, each an
ideal gas ``p = (gamma - 1) rho e`` (the two sides may have different ``gamma``). The solution
is self-similar in ``xi = (x - x0) / t``: a left wave (shock or rarefaction fan), the contact
moving at ``u*``, and a right wave, with the pressure ``p*`` and velocity ``u*`` the same on
both sides of the contact and the densities ``rho*_L``, ``rho*_R`` different.

``p*`` is the root of ``f_L(p) + f_R(p) + u_R - u_L = 0``, where ``f_K`` is the velocity change
across the wave of side K (the shock branch from the Rankine-Hugoniot conditions for
``p > p_K``, the rarefaction branch from the isentrope and the Riemann invariant for
``p <= p_K``). ``f = f_L + f_R`` increases monotonically with ``p``, so the root is bracketed
and found by Newton's method safeguarded by bisection in ``log p``, to double precision for
any pressure ratio (the LeBlanc tube has 1e9). When ``2 c_L/(gamma_L - 1) + 2 c_R/(gamma_R - 1)
<= u_R - u_L`` the two rarefactions do not meet: a vacuum opens between them
(``p* = 0``, :attr:`RiemannStar.vacuum`).

Stiffened gases, ``p = (gamma - 1) rho e - gamma p_inf`` (water: ``gamma = 4.4``,
``p_inf = 6e-3 Mbar``, Saurel & Abgrall 1999): the sound speed is ``c^2 = gamma (p + p_inf)/rho``,
and the shock and isentrope relations are the ideal-gas ones in the shifted pressure
``P = p + p_inf`` (Toro's book, section 4.9 "the covolume gas" and its stiffened-gas exercise;
S. J. Ivings, D. M. Causon and E. F. Toro, Int. J. Numer. Meth. Fluids 28, 1998, 395-418).
So each side's wave function is the ideal one evaluated in ``P_K = p + p_inf,K``, and ``p*`` is
the root of ``f_L(p + p_inf,L) + f_R(p + p_inf,R) + u_R - u_L = 0``; with ``p_inf = 0`` (the
default) every formula reduces to the ideal-gas one.

Reference for the equations (not for the code): E. F. Toro, *Riemann Solvers and Numerical
Methods for Fluid Dynamics*, 3rd ed., Springer 2009, chapter 4 (sections 4.2-4.6), whose
Table 4.3 lists the star states of its five tests (Sod: p* = 0.30313, u* = 0.92745).

Units are those of the inputs (wsph: g/cc, cm/us, Mbar; Mbar cc/g for ``e``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["RiemannStar", "riemann_star", "riemann_solution"]


@dataclass(frozen=True)
class RiemannStar:
    """The star region and the wave speeds of one Riemann problem.

    Attributes:
        p, u: pressure and velocity between the two waves (``p = 0`` and ``u`` undefined
            (NaN) when a vacuum opens).
        rho_left, rho_right: density left and right of the contact (0 in a vacuum).
        left_shock, right_shock: True where that wave is a shock.
        left_head, left_tail: speeds of the left wave's edges (both the shock speed for a
            shock; head ``u_L - c_L`` and tail ``u* - c*_L`` for a fan; with a vacuum the tail
            is the vacuum front ``u_L + 2 c_L / (gamma_L - 1)``).
        right_head, right_tail: the same for the right wave (head ``u_R + c_R``).
        contact: speed of the contact (``u``); with a vacuum NaN.
        vacuum: True when the rarefactions leave a vacuum between them.
        iterations: Newton/bisection iterations used for ``p``.
    """

    p: float
    u: float
    rho_left: float
    rho_right: float
    left_shock: bool
    right_shock: bool
    left_head: float
    left_tail: float
    right_head: float
    right_tail: float
    contact: float
    vacuum: bool
    iterations: int


def _state(state, name: str, p_inf: float = 0.0) -> tuple[float, float, float]:
    try:
        rho, u, p = (float(v) for v in state)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be (rho, u, p) numbers (got {state!r})") from None
    if not (math.isfinite(rho) and rho > 0):
        raise ValueError(f"{name}: density must be > 0 and finite (got {rho!r})")
    if not math.isfinite(u):
        raise ValueError(f"{name}: velocity must be finite (got {u!r})")
    if not (math.isfinite(p) and p + p_inf > 0):
        more = f" (here > -p_inf = {-p_inf!r})" if p_inf else ""
        raise ValueError(f"{name}: pressure must be > 0{more} and finite (got {p!r})")
    return rho, u, p


def _p_inf(p_inf, name: str) -> float:
    try:
        q = float(p_inf)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number (got {p_inf!r})") from None
    if not (math.isfinite(q) and q >= 0.0):
        raise ValueError(f"{name}: must be >= 0 and finite (got {p_inf!r})")
    return q


def _gamma(gamma, name: str) -> float:
    try:
        g = float(gamma)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number (got {gamma!r})") from None
    if not (math.isfinite(g) and g > 1.0):
        raise ValueError(f"{name}: must be > 1 and finite (got {gamma!r})")
    return g


def _wave_function(p: float, rho: float, pk: float, g: float) -> tuple[float, float]:
    """Velocity change ``f_K(p)`` across the wave of one side and its derivative ``df/dp``."""
    c = math.sqrt(g * pk / rho)
    if p > pk:  # shock: Rankine-Hugoniot
        a = 2.0 / ((g + 1.0) * rho)
        b = (g - 1.0) / (g + 1.0) * pk
        root = math.sqrt(a / (p + b))
        return (p - pk) * root, root * (1.0 - 0.5 * (p - pk) / (p + b))
    # rarefaction: isentrope and Riemann invariant
    ratio = p / pk
    z = 0.5 * (g - 1.0) / g
    return 2.0 * c / (g - 1.0) * (ratio**z - 1.0), ratio ** (-0.5 * (g + 1.0) / g) / (rho * c)


def _newton_bisection(f, lo: float, hi: float, guess: float, tolerance: float, max_iterations: int):
    """Root ``p`` in the bracket ``[lo, hi]`` of the increasing ``f`` (``f(p) -> (value, slope)``), by
    Newton's method from ``guess`` with bisection in ``log p`` where a step leaves the bracket."""
    p = guess if lo < guess < hi else math.sqrt(lo * hi)
    iterations = 0
    for iterations in range(1, max_iterations + 1):
        value, slope = f(p)
        if value == 0.0:
            break
        if value < 0.0:
            lo = p
        else:
            hi = p
        step = p - value / slope if slope > 0.0 else -1.0
        if abs(step - p) <= tolerance * p or hi - lo <= tolerance * p:
            p = step if lo <= step <= hi else p
            break
        # a Newton step that leaves the bracket is replaced by bisection in log p
        p = step if lo < step < hi else math.sqrt(lo * hi)
    else:
        raise RuntimeError(f"riemann_star: no convergence in {max_iterations} iterations (p in [{lo}, {hi}])")
    return p, iterations


def _sides(left, right, gamma, gamma_right, p_inf, p_inf_right) -> tuple[tuple, tuple]:
    """The checked data of a Riemann problem, ``(rho, u, p, gamma, p_inf)`` of the left and of the
    right side (the right one's gamma and p_inf default to the left's); errors name the argument."""
    ql = _p_inf(p_inf, "p_inf")
    qr = ql if p_inf_right is None else _p_inf(p_inf_right, "p_inf_right")
    rl, ul, pl = _state(left, "left", ql)
    rr, ur, pr = _state(right, "right", qr)
    gl = _gamma(gamma, "gamma")
    gr = gl if gamma_right is None else _gamma(gamma_right, "gamma_right")
    return (rl, ul, pl, gl, ql), (rr, ur, pr, gr, qr)


def riemann_star(left, right, gamma: float = 1.4, gamma_right: float | None = None,
                 tolerance: float = 1.0e-15, max_iterations: int = 400, p_inf: float = 0.0,
                 p_inf_right: float | None = None) -> RiemannStar:
    """Star state and wave speeds of the Riemann problem ``left | right``.

    Args:
        left, right: ``(rho, u, p)`` [g/cc, cm/us, Mbar], density > 0, ``p + p_inf > 0``.
        gamma: ratio of specific heats of the left gas (and of the right one unless
            ``gamma_right`` is given).
        tolerance: relative change of ``p*`` at which the iteration stops.
        p_inf: stiffening pressure [Mbar] of the left stiffened gas (and of the right one unless
            ``p_inf_right`` is given); 0: ideal gases.
    """
    (rl, ul, pl, gl, ql), (rr, ur, pr, gr, qr) = _sides(left, right, gamma, gamma_right, p_inf, p_inf_right)
    # the iteration runs in x = p + q0, with each side's shifted pressure P_K = p + q_K = x + (q_K - q0)
    q0 = min(ql, qr)
    sl_, sr_ = ql - q0, qr - q0
    pl_x, pr_x = pl + q0, pr + q0  # the initial pressures in x
    big_pl, big_pr = pl + ql, pr + qr  # P_L, P_R
    cl = math.sqrt(gl * big_pl / rl)
    cr = math.sqrt(gr * big_pr / rr)
    du = ur - ul
    escape_l = 2.0 * cl / (gl - 1.0)
    escape_r = 2.0 * cr / (gr - 1.0)
    if ql == qr and escape_l + escape_r <= du:  # the fans never meet: vacuum (P = 0) in between
        return RiemannStar(p=0.0, u=math.nan, rho_left=0.0, rho_right=0.0, left_shock=False, right_shock=False,
                           left_head=ul - cl, left_tail=ul + escape_l, right_head=ur + cr, right_tail=ur - escape_r,
                           contact=math.nan, vacuum=True, iterations=0)

    def f(p):
        fl, dl = _wave_function(p + sl_, rl, big_pl, gl)
        fr, dr = _wave_function(p + sr_, rr, big_pr, gr)
        return fl + fr + du, dl + dr

    # bracket the root (in x): f increases with x, f(0+) = du - escape_l - escape_r < 0
    hi = max(pl_x, pr_x)
    while f(hi)[0] < 0.0:
        hi *= 4.0
    lo = min(pl_x, pr_x)
    while f(lo)[0] > 0.0 and lo > 1e-300:
        lo *= 0.25
    # start from the two-rarefaction pressure (exact when both waves are fans, equal gammas)
    if gl == gr and ql == qr:
        z = 0.5 * (gl - 1.0) / gl
        guess = ((cl + cr - 0.5 * (gl - 1.0) * du) / (cl / big_pl**z + cr / big_pr**z)) ** (1.0 / z)
    else:
        guess = math.sqrt(lo * hi)
    p, iterations = _newton_bisection(f, lo, hi, guess, tolerance, max_iterations)
    fl, _ = _wave_function(p + sl_, rl, big_pl, gl)
    fr, _ = _wave_function(p + sr_, rr, big_pr, gr)
    u = 0.5 * (ul + ur) + 0.5 * (fr - fl)
    # the star pressure ratios in the shifted pressures (p / p_K for ideal gases)
    ratio_l = (p + sl_) / big_pl
    ratio_r = (p + sr_) / big_pr
    p = p - q0
    if ratio_l > 1.0:
        m = (gl - 1.0) / (gl + 1.0)
        rho_l = rl * (ratio_l + m) / (m * ratio_l + 1.0)
        sl = ul - cl * math.sqrt(0.5 * (gl + 1.0) / gl * ratio_l + 0.5 * (gl - 1.0) / gl)
        left_head = left_tail = sl
    else:
        rho_l = rl * ratio_l ** (1.0 / gl)
        left_head, left_tail = ul - cl, u - cl * ratio_l ** (0.5 * (gl - 1.0) / gl)
    if ratio_r > 1.0:
        m = (gr - 1.0) / (gr + 1.0)
        rho_r = rr * (ratio_r + m) / (m * ratio_r + 1.0)
        sr = ur + cr * math.sqrt(0.5 * (gr + 1.0) / gr * ratio_r + 0.5 * (gr - 1.0) / gr)
        right_head = right_tail = sr
    else:
        rho_r = rr * ratio_r ** (1.0 / gr)
        right_head, right_tail = ur + cr, u + cr * ratio_r ** (0.5 * (gr - 1.0) / gr)
    return RiemannStar(p=p, u=u, rho_left=rho_l, rho_right=rho_r, left_shock=ratio_l > 1.0, right_shock=ratio_r > 1.0,
                       left_head=left_head, left_tail=left_tail, right_head=right_head, right_tail=right_tail,
                       contact=u, vacuum=False, iterations=iterations)


def riemann_solution(x, t: float, left, right, gamma: float = 1.4, x0: float = 0.0,
                     gamma_right: float | None = None, p_inf: float = 0.0, p_inf_right: float | None = None) -> dict:
    """Exact solution at positions ``x`` [cm] and time ``t`` [us] of the Riemann problem with
    the diaphragm at ``x0`` [cm].

    Returns ``{"rho", "u", "p", "e"}`` (arrays like ``x``; ``e = (p + gamma p_inf) / ((gamma - 1)
    rho)`` with the gamma and p_inf of the gas at that point; in a vacuum ``rho = p = 0`` and
    ``u = e = NaN``) and ``"star"``: the :class:`RiemannStar`. At ``t = 0`` it is the initial data.
    ``p_inf`` / ``p_inf_right``: stiffened gases (:func:`riemann_star`).
    """
    star = riemann_star(left, right, gamma, gamma_right, p_inf=p_inf, p_inf_right=p_inf_right)
    (rl, ul, pl, gl, ql), (rr, ur, pr, gr, qr) = _sides(left, right, gamma, gamma_right, p_inf, p_inf_right)
    x = np.asarray(x, dtype=np.float64)
    t = float(t)
    if not (math.isfinite(t) and t >= 0.0):
        raise ValueError(f"t: must be >= 0 and finite (got {t!r})")
    rho = np.empty_like(x)
    u = np.empty_like(x)
    p = np.empty_like(x)
    gam = np.empty_like(x)
    stiff = np.empty_like(x)
    if t == 0.0:
        side = x < x0
        rho[:] = np.where(side, rl, rr)
        u[:] = np.where(side, ul, ur)
        p[:] = np.where(side, pl, pr)
        gam[:] = np.where(side, gl, gr)
        stiff[:] = np.where(side, ql, qr)
    else:
        xi = (x - x0) / t
        cl = math.sqrt(gl * (pl + ql) / rl)
        cr = math.sqrt(gr * (pr + qr) / rr)
        # start from the undisturbed states, then overwrite wave by wave
        rho[:], u[:], p[:], gam[:], stiff[:] = rr, ur, pr, gr, qr
        on_left = xi < (star.contact if not star.vacuum else star.left_tail)
        rho[on_left], u[on_left], p[on_left], gam[on_left], stiff[on_left] = rl, ul, pl, gl, ql
        # left wave
        if star.vacuum or not star.left_shock:
            fan = (xi >= star.left_head) & (xi < star.left_tail)
            base = 2.0 / (gl + 1.0) + (gl - 1.0) / ((gl + 1.0) * cl) * (ul - xi[fan])
            rho[fan] = rl * base ** (2.0 / (gl - 1.0))
            u[fan] = 2.0 / (gl + 1.0) * (cl + 0.5 * (gl - 1.0) * ul + xi[fan])
            p[fan] = (pl + ql) * base ** (2.0 * gl / (gl - 1.0)) - ql
        if not star.vacuum:
            star_l = (xi >= star.left_tail) & (xi < star.contact)
            rho[star_l], u[star_l], p[star_l] = star.rho_left, star.u, star.p
            star_r = (xi >= star.contact) & (xi < star.right_tail)
            rho[star_r], u[star_r], p[star_r] = star.rho_right, star.u, star.p
        # right wave
        if star.vacuum or not star.right_shock:
            fan = (xi >= star.right_tail) & (xi < star.right_head)
            base = 2.0 / (gr + 1.0) - (gr - 1.0) / ((gr + 1.0) * cr) * (ur - xi[fan])
            rho[fan] = rr * base ** (2.0 / (gr - 1.0))
            u[fan] = 2.0 / (gr + 1.0) * (-cr + 0.5 * (gr - 1.0) * ur + xi[fan])
            p[fan] = (pr + qr) * base ** (2.0 * gr / (gr - 1.0)) - qr
        if star.vacuum:
            gap = (xi >= star.left_tail) & (xi < star.right_tail)
            rho[gap], u[gap], p[gap] = 0.0, math.nan, 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(rho > 0.0, (p + gam * stiff) / ((gam - 1.0) * np.where(rho > 0.0, rho, 1.0)), math.nan)
    return {"rho": rho, "u": u, "p": p, "e": e, "star": star}

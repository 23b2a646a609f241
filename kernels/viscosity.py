"""Von Neumann-Richtmyer artificial viscosity at stress particles (1D scalar form).

Sign convention: stress is tension-positive, so the viscous stress ``Q`` is negative
(compressive) along the direction being compressed and zero in expansion.
"""

import warp as wp

from .views import StressSet


@wp.kernel
def scalar_viscosity(stress: StressSet, c_linear: wp.float64, c_quadratic: wp.float64, hoop_factor: wp.float64):
    """1D scalar form: ``q = rho du (C1 c + C2 du)`` with ``du = h |L_rr|`` in compression.

    Only the radial (component 0) rate switches it on, so a uniformly converging flow,
    which compresses only through its hoop rates (the Noh inflow), is left unviscous.

    ``Q = -q diag(1, f, f)`` [Mbar] with ``f = hoop_factor``: ``f = 1`` is the seed's
    isotropic ``Q = -q I``, ``f = 0`` a purely radial viscous stress. The viscous heating
    is ``Q : D = q (|L_rr| - 2 f v_r / r)`` (spherical; one hoop direction in cylindrical),
    so in a converging shock (``v_r < 0``) the hoop entries change the entropy produced by a
    share ``~ 2 f h / r`` that grows towards the centre. A shock of finite width ``~h`` in
    the converging, steepening Noh inflow already over-produces entropy by about
    ``1.15 h / r_shock`` (measured); the isotropic form adds to that, a small hoop tension
    (``f < 0``) removes most of it. ``f`` has no effect in planar geometry, where the hoop
    rates are zero.
    """
    s = wp.tid()
    rate = stress.velocity_gradient[s][0, 0]
    q = wp.float64(0.0)
    if rate < wp.float64(0.0):
        du = stress.spacing[s] * (-rate)
        q = stress.density[s] * du * (c_linear * stress.sound_speed[s] + c_quadratic * du)
    qh = hoop_factor * q
    stress.viscous_stress[s] = wp.mat33d(-q, 0.0, 0.0, 0.0, -qh, 0.0, 0.0, 0.0, -qh)

"""Tensor von Neumann-Richtmyer viscosity at stress particles (2D, RZ and 3D).

The deformation rate ``D = (L + L^T)/2`` is diagonalised, ``D = R diag(eps_k) R^T`` (in RZ
the hoop rate ``L_22 = v_r / r`` is one more principal direction). In each compressed
direction (``eps_k < 0``) the viscous stress is ``Q_kk = rho h eps_k (C1 c - C2 h eps_k)``
(negative: compressive, with stress tension-positive), zero in expansion, and
``Q = R diag(Q_kk) R^T``. In uniaxial compression this is exactly the scalar 1D form on the
compressed component. The eigen-decomposition is a cyclic Jacobi iteration in float64
(Warp's ``eig3`` is float32-accurate and returns unordered eigenvalues); the order does not
matter here because each direction is treated on its own.

Shock-normal form (``TensorViscosity.transverse_factor = f``, a number): the viscous
pressure is set by the most compressive principal direction ``n`` alone (hoop direction
included among the candidates, ``eps_n < 0``), ``q = rho h |eps_n| (C1 c + C2 h |eps_n|)``,
and acts along ``n``; every other used direction ``t`` (in-plane and hoop) carries ``f q``::

    Q = -q (n n^T + f (P - n n^T)),   P = projector on the used directions

This is the multi-dimensional counterpart of the 1D scalar form with its hoop factor
(:mod:`.viscosity`): a shock is a one-dimensional structure, and the compression across
it is along ``n``; the transverse compression of a converging flow (the tangential and hoop
rates ``~ v / r`` of the Noh inflow, present ahead of and inside the shock) is smooth and
resolved, and the seed form, which heats it as if it were a shock, over-produces entropy
the more the flow converges. ``f = 0`` is viscous along ``n`` only, ``f < 0`` a small
transverse tension that removes most of the excess entropy a finite-width converging shock
produces (the 1D spherical study behind ``ScalarViscosity.hoop_factor``). In uniaxial
compression it is the scalar 1D form; it vanishes in expansion. Where two principal rates
are equal the first in the eigen-solver's order is taken as ``n``.
"""

import warp as wp

from .mls import symmetric_eigen
from .views import StressSet

@wp.func
def principal_viscous_stress(eps: wp.vec3d, r: wp.mat33d, rho: wp.float64, c: wp.float64, h: wp.float64,
                             c_linear: wp.float64, c_quadratic: wp.float64) -> wp.mat33d:
    """Q [Mbar] from the principal rates ``eps`` [1/us] and directions (columns of ``r``) of D:
    ``rho h eps_k (C1 c - C2 h eps_k)`` on each compressed direction, zero on the others."""
    q = wp.mat33d(0.0)
    for k in range(3):
        e = eps[k]
        if e < wp.float64(0.0):
            qk = rho * h * e * (c_linear * c - c_quadratic * h * e)
            col = wp.vec3d(r[0, k], r[1, k], r[2, k])
            q += qk * wp.outer(col, col)
    return q


@wp.func
def tensor_viscous_stress(lg: wp.mat33d, rho: wp.float64, c: wp.float64, h: wp.float64, c_linear: wp.float64,
                          c_quadratic: wp.float64) -> wp.mat33d:
    """Q [Mbar] for velocity gradient ``lg`` [1/us], density [g/cc], sound speed [cm/us], spacing [cm]."""
    d = wp.float64(0.5) * (lg + wp.transpose(lg))
    eps, r = symmetric_eigen(d)
    return principal_viscous_stress(eps, r, rho, c, h, c_linear, c_quadratic)


@wp.func
def shock_normal_viscous_stress(lg: wp.mat33d, rho: wp.float64, c: wp.float64, h: wp.float64, c_linear: wp.float64,
                                c_quadratic: wp.float64, transverse_factor: wp.float64, n_used: int) -> wp.mat33d:
    """Q [Mbar] of the shock-normal form; ``n_used`` = dim + number of hoop directions."""
    d = wp.float64(0.5) * (lg + wp.transpose(lg))
    eps, r = symmetric_eigen(d)
    q = wp.mat33d(0.0)
    kn = int(-1)
    en = wp.float64(0.0)
    for k in range(3):
        if eps[k] < en:
            en = eps[k]
            kn = k
    if kn >= 0:
        qn = rho * h * (-en) * (c_linear * c - c_quadratic * h * en)
        for k in range(3):
            col = wp.vec3d(r[0, k], r[1, k], r[2, k])
            # unused directions (padded rows of L) are exact unit eigenvectors with eps = 0
            weight = wp.float64(0.0)
            for l in range(3):
                if l < n_used:
                    weight += col[l] * col[l]
            factor = transverse_factor
            if k == kn:
                factor = wp.float64(1.0)
            if weight > wp.float64(0.5):
                q -= factor * qn * wp.outer(col, col)
    return q


@wp.kernel
def tensor_viscosity(stress: StressSet, c_linear: wp.float64, c_quadratic: wp.float64):
    """Viscous stress Q [Mbar] of every stress particle."""
    s = wp.tid()
    stress.viscous_stress[s] = tensor_viscous_stress(stress.velocity_gradient[s], stress.density[s],
                                                     stress.sound_speed[s], stress.spacing[s], c_linear, c_quadratic)


@wp.kernel
def shock_normal_viscosity(stress: StressSet, c_linear: wp.float64, c_quadratic: wp.float64,
                           transverse_factor: wp.float64, n_used: int):
    """Viscous stress Q [Mbar] of every stress particle, shock-normal form with
    ``transverse_factor``; ``n_used`` used directions (dim plus hoop)."""
    s = wp.tid()
    stress.viscous_stress[s] = shock_normal_viscous_stress(stress.velocity_gradient[s], stress.density[s],
                                                           stress.sound_speed[s], stress.spacing[s], c_linear,
                                                           c_quadratic, transverse_factor, n_used)

"""Velocity and velocity gradient at stress particles (the seed paper's MLS fit).

Stress particles carry no velocity of their own. For stress particle ``s`` with motion
neighbours ``a`` (offsets ``d_a = x_a - y_s``, weights ``w_a = |d_a|^-3``):

* velocity ``v_s = sum_a phi_a v_a``: the weighted-least-squares intercept (exact for linear
  fields), ``phi_a = w_a (1/W - dbar . M^-1 (d_a - dbar))`` with ``W = sum w``,
  ``dbar = sum w d / W``, ``M = sum w (d - dbar)(d - dbar)^T``; prescribed components
  (fixed-velocity, symmetry) replace the interpolated ones;
* velocity gradient through the now known ``v_s``::

      B = (sum_a w_a d_a d_a^T)^-1,   L = sum_a w_a (v_a - v_s) (B d_a)^T
        = sum_a w_a v_a (B d_a)^T - v_s e^T,      e = sum_a w_a B d_a

* hoop rates for curvilinear geometry: ``L_kk = v_r / r`` for each hoop direction (the limit
  ``dv_r/dr`` on the axis or at the centre).

The fit depends only on positions, so it is split in two kernels: ``stress_fit_geometry``
stores ``B, M^-1, dbar, W, e`` per stress particle (before the momentum sweep, which needs
the same coefficients), and ``stress_velocity_gradient`` applies them to the new velocities.
``D = (L + L^T)/2`` is the deformation rate and ``(L - L^T)/2`` the spin.

Integration-constraint correction (``Scene.integration_correction``, docs/exactness.md): the
gradient weights ``G_sa`` (``L_s = sum_a v_a (x) G_sa``) get a correction

    f_sa = xi_a - Xi_a d_a                    (a vector and a matrix per motion particle)
    Delta_sa = w_a (f_sa - fbar_s - C_s (d_a - dbar)),

with ``fbar_s + C_s (d - dbar)`` the weighted linear least-squares fit of ``f_s.`` over the
neighbourhood of s, so ``sum_a Delta_sa = 0`` and ``sum_a Delta_sa (x) d_a = 0``: constants and
linear fields keep their exact gradients whatever ``xi, Xi`` are. They are chosen
(:mod:`.quadrature`) so that the force of a uniform stress vanishes at every motion particle
away from open surfaces while the force's first moments (the motion particles' effective
volumes) stay those of the uncorrected fit.
"""

import warp as wp

from .constraints import impose_prescribed
from .mirror import MirrorPlanes, entry_code, entry_index, image_position, reflect_tensor, reflect_vector
from .mls import complete_velocity_gradient, moment_inverse, mls_weight, smallest_spacing, spacing_tensor
from .views import Correction, MlsFit, MotionSet, Rows, StressSet


@wp.func
def intercept_weight(d: wp.vec3d, w: wp.float64, wsum: wp.float64, dbar: wp.vec3d, minv: wp.mat33d) -> wp.float64:
    """phi for one neighbour: weight of its value in the WLS intercept (sum phi = 1)."""
    return w * (wp.float64(1.0) / wsum - wp.dot(dbar, minv * (d - dbar)))


@wp.func
def correction_of(correction: Correction, j: int, code: int, d: wp.vec3d) -> wp.vec3d:
    """``f = xi - Xi d`` of motion particle ``j`` at offset ``d`` [cm], in the frame of its image
    under the reflections of ``code``."""
    return reflect_vector(correction.xi[j], code) - reflect_tensor(correction.xi_m[j], code) * d


@wp.func
def correction_value(entry: int, d: wp.vec3d, correction: Correction) -> wp.vec3d:
    """:func:`correction_of` the neighbour list ``entry`` (the image it stands for)."""
    return correction_of(correction, entry_index(entry), entry_code(entry), d)


@wp.func
def gradient_weights(s: int, d: wp.vec3d, w: wp.float64, base: wp.float64, fit: MlsFit):
    """The weights of a neighbour at offset ``d`` [cm] with MLS weight ``w`` in stress particle
    ``s``'s fit, times ``base``: ``phi`` (its value's weight in the intercept) and ``w B d`` (in
    the gradient). The adjoint sweeps (:mod:`.momentum`, :mod:`.quadrature`) gather them."""
    phi = base * w * (wp.float64(1.0) / fit.wsum[s] - wp.dot(fit.dbar[s], fit.minv[s] * (d - fit.dbar[s])))
    return phi, base * w * (fit.b[s] * d)


@wp.func
def correction_weight(d: wp.vec3d, w: wp.float64, f: wp.vec3d, mean: wp.vec3d, slope: wp.mat33d,
                      dbar: wp.vec3d) -> wp.vec3d:
    """Delta for one neighbour at offset ``d`` [cm] with weight ``w`` [cm^-3] and correction
    value ``f`` (:func:`correction_value`); ``mean``/``slope`` are the stress particle's linear
    fit of ``f`` (:func:`correction_fit`)."""
    return w * (f - mean - slope * (d - dbar))


@wp.kernel
def correction_fit(stress: StressSet, rows: Rows, motion: MotionSet, field: Correction, planes: MirrorPlanes,
                   fit: MlsFit):
    """Weighted linear least-squares fit ``mean + slope (d - dbar)`` of the correction values
    ``f = xi - Xi d`` of each stress particle's neighbours (the weights and moment matrix of
    :func:`stress_fit_geometry`)."""
    s = wp.tid()
    n = wp.min(rows.count[s], rows.neighbors.shape[1])
    ys = stress.positions[s]
    hs = stress.spacing[s]
    dbar = fit.dbar[s]
    xsum = wp.vec3d(0.0, 0.0, 0.0)
    for k in range(n):
        entry = rows.neighbors[s, k]
        d = image_position(entry, motion.positions, planes) - ys
        xsum += mls_weight(d, hs) * correction_value(entry, d, field)
    xbar = xsum / fit.wsum[s]
    moment = wp.mat33d(0.0)
    for k in range(n):
        entry = rows.neighbors[s, k]
        d = image_position(entry, motion.positions, planes) - ys
        xi = correction_value(entry, d, field)
        moment += mls_weight(d, hs) * wp.outer(xi - xbar, d - dbar)
    field.mean[s] = xbar
    field.slope[s] = moment * fit.minv[s]


@wp.kernel
def stress_fit_geometry(stress: StressSet, fit: MlsFit, rows: Rows, motion: MotionSet, planes: MirrorPlanes, dim: int):
    """Per stress particle: B [cm], M^-1 [cm], dbar [cm], W [cm^-3], e [cm^-2], and the
    smallest principal spacing [cm] of its neighbourhood (:func:`.mls.spacing_tensor`).

    ``weight_map[s]`` maps an offset before its weight is taken, ``w = mls_weight(G d)``: the
    identity (the isotropic 1/r^3 weight) except with the support that follows the stretch
    (:mod:`.support`, ``G = Bhat^-1/2``, the weight of the offset's reference length)."""
    s = wp.tid()
    n = wp.min(rows.count[s], rows.neighbors.shape[1])
    ys = stress.positions[s]
    hs = stress.spacing[s]
    gmap = fit.weight_map[s]
    wsum = wp.float64(0.0)
    dsum = wp.vec3d(0.0, 0.0, 0.0)
    for k in range(n):
        d = image_position(rows.neighbors[s, k], motion.positions, planes) - ys
        w = mls_weight(gmap * d, hs)
        wsum += w
        dsum += w * d
    dbar = dsum / wsum
    m = wp.mat33d(0.0)
    b = wp.mat33d(0.0)
    for k in range(n):
        d = image_position(rows.neighbors[s, k], motion.positions, planes) - ys
        w = mls_weight(gmap * d, hs)
        dd = d - dbar
        m += w * wp.outer(dd, dd)
        b += w * wp.outer(d, d)
    binv = moment_inverse(b, dim)
    esum = wp.vec3d(0.0, 0.0, 0.0)
    for k in range(n):
        d = image_position(rows.neighbors[s, k], motion.positions, planes) - ys
        esum += mls_weight(gmap * d, hs) * (binv * d)
    fit.b[s] = binv
    fit.minv[s] = moment_inverse(m, dim)
    fit.dbar[s] = dbar
    fit.wsum[s] = wsum
    fit.e[s] = esum
    fit.min_spacing[s] = smallest_spacing(spacing_tensor(b, hs, dim), dim)


@wp.kernel
def stress_velocity_gradient(stress: StressSet, fit: MlsFit, rows: Rows, motion: MotionSet, planes: MirrorPlanes,
                             correction: Correction, dim: int, n_hoop: int, velocity: wp.array(dtype=wp.vec3d),
                             velocity_gradient: wp.array(dtype=wp.mat33d)):
    """velocity [cm/us] and velocity gradient L [1/us] at each stress particle.

    ``fixed_mask`` bit k set: velocity component k is prescribed as ``fixed_velocity[s][k]``.
    ``use_correction`` 1: add the integration-constraint correction ``sum_a v_a (x) Delta_sa``
    (module docstring); the arrays are then per motion / per stress particle, else unread.
    """
    s = wp.tid()
    n = wp.min(rows.count[s], rows.neighbors.shape[1])
    ys = stress.positions[s]
    hs = stress.spacing[s]
    binv = fit.b[s]
    minv = fit.minv[s]
    dbar = fit.dbar[s]
    wsum = fit.wsum[s]
    vs = wp.vec3d(0.0, 0.0, 0.0)
    g = wp.mat33d(0.0)
    for k in range(n):
        entry = rows.neighbors[s, k]
        d = image_position(entry, motion.positions, planes) - ys
        w = mls_weight(fit.weight_map[s] * d, hs)  # the fit's weight (stress_fit_geometry)
        va = reflect_vector(motion.velocity[entry_index(entry)], entry_code(entry))
        vs += intercept_weight(d, w, wsum, dbar, minv) * va
        g += w * wp.outer(va, binv * d)
        if correction.on != 0:
            f = correction_value(entry, d, correction)
            g += wp.outer(va, correction_weight(d, w, f, correction.mean[s], correction.slope[s], dbar))
    vs = impose_prescribed(vs, stress.fixed_mask[s], stress.fixed_velocity[s], dim)
    lg = g - wp.outer(vs, fit.e[s])
    lg = complete_velocity_gradient(lg, vs, ys[0], hs, dim, n_hoop)
    velocity[s] = vs
    velocity_gradient[s] = lg


@wp.kernel
def stress_power_heating(clock: wp.array(dtype=wp.float64), velocity_gradient: wp.array(dtype=wp.mat33d),
                         stress: StressSet, heat: wp.array(dtype=wp.float64)):
    """Half of the step's stress work into the specific energy [Mbar cc/g] (and ``heat`` [Mbar cc],
    cumulative): ``e += (dt_kick / 2) V (sigma + Q) : L / m`` with ``L`` the gradient of one of the
    two velocities around the kick (called once before it with ``v^{n-1/2}``, once after with
    ``v^{n+1/2}``), ``sigma + Q`` the stress the force used and ``dt_kick = (dt + dt_prev)/2``.
    The two calls give ``dt_kick V (sigma + Q) : L(vbar)``, ``vbar = (v^{n-1/2} + v^{n+1/2})/2``, which
    is exactly minus the work of the compatible force, ``-dt_kick sum_a F_a . vbar_a``, i.e. the
    change of ``sum m |v|^2 / 2`` over the kick: kinetic plus internal energy is conserved to
    round-off, the prescribed velocities' work apart (docs/exactness.md)."""
    s = wp.tid()
    dt_kick = wp.float64(0.5) * (clock[1] + clock[2])
    volume = stress.mass[s] / stress.density[s]
    sigma = stress.stress[s] + stress.viscous_stress[s]
    work = wp.float64(0.5) * dt_kick * volume * wp.ddot(sigma, velocity_gradient[s])
    stress.energy[s] = stress.energy[s] + work / stress.mass[s]
    heat[s] = heat[s] + work

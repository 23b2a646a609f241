"""The integration constraint of the compatible force, solved for the correction vectors ``xi``.

The compatible force of a uniform stress ``sigma`` on motion particle ``a`` is
``F_a = -sigma . sum_s V_s G_sa`` (planar; curvilinear geometry adds the hoop rates), where
``L_s = sum_a v_a (x) G_sa`` is the stress particles' velocity gradient. A uniform stress is an
equilibrium only if the discrete divergence theorem ``sum_s V_s G_sa = 0`` holds at every
motion particle away from open surfaces, which the MLS weights do not satisfy where the
spacing varies. :mod:`.deformation` adds to ``G_sa`` a correction ``Delta_sa(xi)`` that keeps
the gradient exact for linear fields whatever the per-motion-particle vectors ``xi`` are
(``sum_a Delta_sa = 0``, ``sum_a Delta_sa (x) d_a = 0``); this module finds ``xi`` with

    r_a = F_a[sigma = -I, m = 1] = 0                             (the integration constraint)
    sum_s V_s Delta_sa (x) (y_s - x_a) = 0                       (first moments unchanged)

for every motion particle a in the interior set I, and ``xi_a = 0, Xi_a = 0`` elsewhere. The
second condition is optional (``IntegrationCorrection.moment_penalty`` > 0; by default ``Xi``
stays 0 and the first moments are free): holding it did not improve a Sod rarefaction
(docs/exactness.md).

The conditions are affine in ``u = (xi, Xi)``; their linear part is
``<v, K u> = sum_s V_s f_s(v) . W_s (1 - P_s) f_s(u)`` (``P_s`` the weighted linear
least-squares projector of stress particle s, hoop rate on the axis included), symmetric
positive semi-definite, and consistent on its null space. The solve is a Jacobi-preconditioned
conjugate gradient started from the previous step's ``u`` (the exact diagonal of K), followed
by damped Jacobi sweeps on ``xi`` (not ``Xi``), which reduce every particle's residual relative
to its own row. Dot products are two-pass reductions (strided partial sums, then one thread):
no atomics, deterministic, capture-safe.
The CG scalars live in ``cg``: 0 r.z, 1 p.Kp, 2 new r.z.
"""

import warp as wp

from .deformation import correction_of, correction_weight, gradient_weights
from .mirror import MirrorPlanes, entry_code, entry_index, reflect_point, reflect_tensor, reflect_vector
from .mls import mask_unused, mask_unused_matrix, mls_weight
from .momentum import constrained_rates, constraint_frame
from .views import CgState, ContactState, Correction, Csr, MlsFit, MotionSet, StressSet

RZ = 0
PKP = 1
RZ_NEW = 2
CG_SIZE = 3


@wp.kernel
def interior_set(owners: Csr, stress_open: wp.array(dtype=wp.int32), faces: ContactState, motion: MotionSet,
                 interior: wp.array(dtype=wp.int32)):
    """interior[a] = 1 when motion particle ``a`` has no prescribed velocity and no stress
    particle with an open (one-sided, or prescribed-velocity) neighbourhood lists it. A surface
    particle in contact (``faces.normal[s]``, the contact normal, set, and no free side:
    ``faces.tangent[s]`` zero) is closed: the contact traction replaces the missing
    side, and its face vector carries the face's area into the constraint."""
    a = wp.tid()
    inside = 1
    if motion.fixed_mask[a] != 0:
        inside = 0
    for idx in range(owners.offsets[a], owners.offsets[a + 1]):
        s = entry_index(owners.values[idx])
        if stress_open[s] != 0:
            closed = wp.length_sq(faces.normal[s]) > wp.float64(0.25) \
                and wp.length_sq(faces.tangent[s]) < wp.float64(0.25)
            if not closed:
                inside = 0
    interior[a] = inside


@wp.kernel
def correction_moments(motion: MotionSet, owners: Csr, stress: StressSet, fit: MlsFit, faces: ContactState,
                       field: Correction, base: wp.float64, solve: CgState, moment_penalty: wp.float64,
                       planes: MirrorPlanes, dim: int, n_hoop: int):
    """For the correction ``(field, field_moment)`` (its per-stress fit in ``field_mean``,
    ``field_slope``): ``zeroth[a]`` = the compatible force of the stress ``-I`` with unit mass
    (the uncorrected weights scaled by ``base``: 1 gives the residual of the integration
    constraint, 0 the linear part), ``first[a] = sum_s V_s kappa Delta_sa (x) (y_s - x_a)``
    (the correction's first moments); both 0 off the interior set. Mirrors the force of
    :func:`wsph.kernels.momentum.compatible_acceleration` term by term (``kappa``: the hoop
    rate of a particle on the axis, ``L_hoop = L_00``)."""
    a = wp.tid()
    xa = motion.positions[a]
    force = wp.vec3d(0.0, 0.0, 0.0)
    moment = wp.mat33d(0.0)
    for idx in range(owners.offsets[a], owners.offsets[a + 1]):
        s = entry_index(owners.values[idx])
        code = entry_code(owners.values[idx])
        ys = stress.positions[s]
        d = reflect_point(xa, code, planes) - ys
        w = mls_weight(d, stress.spacing[s])
        dbar = fit.dbar[s]
        phi, bd = gradient_weights(s, d, w, base, fit)
        delta = correction_weight(d, w, correction_of(field, a, code, d), field.mean[s], field.slope[s], dbar)
        bd = bd + delta
        e = fit.e[s]
        volume = stress.mass[s] / stress.density[s]
        mask = stress.fixed_mask[s]
        on_axis = ys[0] <= wp.float64(1.0e-9) * stress.spacing[s]
        image_force = wp.vec3d(0.0, 0.0, 0.0)
        kappa_delta = delta
        nc = faces.normal[s]
        if wp.length_sq(nc) > wp.float64(0.25):
            # a contact face particle (velocity prescribed along nc): the constrained branch of
            # compatible_acceleration with sigma = -I, its face vector e' included
            proj, ec, bde = constraint_frame(nc, mask, dim, faces.face_e[s], e, bd, phi)
            rates = constrained_rates(bde, bde, proj * ec, phi, proj, ec, wp.float64(n_hoop), ys[0], on_axis, dim,
                                      n_hoop)
            for alpha in range(3):
                if alpha < dim:
                    image_force[alpha] = volume * rates[alpha]
            if on_axis and n_hoop > 0:
                kappa_delta[0] = kappa_delta[0] + wp.float64(n_hoop) * delta[0]
            force += reflect_vector(image_force, code)
            moment += reflect_tensor(wp.outer(volume * kappa_delta, -d), code)
            continue
        for alpha in range(3):
            if alpha < dim:
                free = (mask >> alpha) & 1 == 0
                c = bd[alpha]
                if free:
                    c = c - phi * e[alpha]
                t = c
                if alpha == 0 and n_hoop > 0:
                    c0 = bd[0]
                    if (mask & 1) == 0:
                        c0 = c0 - phi * e[0]
                    if on_axis:
                        t += wp.float64(n_hoop) * c0
                        kappa_delta[0] = kappa_delta[0] + wp.float64(n_hoop) * delta[0]
                    elif free:
                        t += wp.float64(n_hoop) * phi / ys[0]
                image_force[alpha] = volume * t
        force += reflect_vector(image_force, code)
        moment += reflect_tensor(wp.outer(volume * kappa_delta, -d), code)
    # the first moments may change, at a cost: + eta D Xi (D the Jacobi diagonal of the Xi rows)
    xm = field.xi_m[a]
    dinv = solve.inverse_diagonal_m[a]
    for k in range(3):
        for l in range(3):
            if dinv[l] > wp.float64(0.0):
                moment[k, l] = moment[k, l] + moment_penalty * xm[k, l] / dinv[l]
    if solve.interior[a] == 0:
        force = wp.vec3d(0.0, 0.0, 0.0)
        moment = wp.mat33d(0.0)
    solve.applied[a] = mask_unused(force, dim)
    solve.applied_m[a] = mask_unused_matrix(moment, dim)


@wp.kernel
def jacobi_diagonal(motion: MotionSet, owners: Csr, stress: StressSet, fit: MlsFit, solve: CgState, use_moments: int,
                    planes: MirrorPlanes, n_hoop: int):
    """Inverse diagonal of K on the interior set (0 elsewhere), per component of ``xi``:
    ``sum_s V_s [W_s (1 - P_s)]_aa`` summed over every pair of list entries of ``s`` that are
    images of ``a`` (the coupling of a particle with its own mirror image, with the sign the
    reflection gives the component, is part of the diagonal: leaving it out made the
    preconditioner 1.5-1.65 times off next to a mirror plane, docs/exactness.md), and the
    radial component of a stress particle on the axis counts ``1 + n_hoop`` times (its hoop
    rates are ``L_00``). For column k of ``Xi``: the single-entry terms times ``d_k^2``.
    ``use_moments`` 0: the ``Xi`` part is 0 (then ``Xi`` stays 0: the first moments are free)."""
    a = wp.tid()
    diag = wp.vec3d(0.0, 0.0, 0.0)
    diag_moment = wp.vec3d(0.0, 0.0, 0.0)
    xa = motion.positions[a]
    ones = wp.vec3d(1.0, 1.0, 1.0)
    axis_factor = wp.vec3d(wp.float64(1 + n_hoop), 1.0, 1.0)
    start = owners.offsets[a]
    stop = owners.offsets[a + 1]
    for idx in range(start, stop):
        s = entry_index(owners.values[idx])
        code = entry_code(owners.values[idx])
        d = reflect_point(xa, code, planes) - stress.positions[s]
        w = mls_weight(d, stress.spacing[s])
        dd = d - fit.dbar[s]
        volume = stress.mass[s] / stress.density[s]
        kappa = ones
        if stress.positions[s][0] <= wp.float64(1.0e-9) * stress.spacing[s]:
            kappa = axis_factor
        leverage = w * (wp.float64(1.0) / fit.wsum[s] + wp.dot(dd, fit.minv[s] * dd))
        term = volume * w * (wp.float64(1.0) - leverage)
        diag += term * kappa
        diag_moment += wp.max(term, wp.float64(0.0)) * wp.cw_mul(d, d)
        sign = reflect_vector(ones, code)
        # the other images of a in the same neighbourhood: -w w' (1/W + dd . M^-1 dd') M M'
        for other in range(start, stop):
            if other != idx and entry_index(owners.values[other]) == s:
                code2 = entry_code(owners.values[other])
                d2 = reflect_point(xa, code2, planes) - stress.positions[s]
                w2 = mls_weight(d2, stress.spacing[s])
                cross = w * w2 * (wp.float64(1.0) / fit.wsum[s] + wp.dot(dd, fit.minv[s] * (d2 - fit.dbar[s])))
                diag -= volume * cross * wp.cw_mul(kappa, wp.cw_mul(sign, reflect_vector(ones, code2)))
    out = wp.vec3d(0.0, 0.0, 0.0)
    out_moment = wp.vec3d(0.0, 0.0, 0.0)
    if solve.interior[a] != 0:
        for k in range(3):
            if diag[k] > wp.float64(0.0):
                out[k] = wp.float64(1.0) / diag[k]
            if use_moments != 0 and diag_moment[k] > wp.float64(1.0e-300):
                out_moment[k] = wp.float64(1.0) / diag_moment[k]
    solve.inverse_diagonal[a] = out
    solve.inverse_diagonal_m[a] = out_moment


@wp.func
def precondition(r: wp.vec3d, rm: wp.mat33d, dinv: wp.vec3d, dinv_moment: wp.vec3d):
    zm = wp.mat33d(0.0)
    for k in range(3):
        for l in range(3):
            zm[k, l] = rm[k, l] * dinv_moment[l]
    return wp.cw_mul(dinv, r), zm


@wp.kernel
def start_residual(solve: CgState):
    """r = -(conditions), z = D^-1 r, p = z."""
    a = wp.tid()
    r = -solve.applied[a]
    rm = -solve.applied_m[a]
    z, zm = precondition(r, rm, solve.inverse_diagonal[a], solve.inverse_diagonal_m[a])
    solve.residual[a] = r
    solve.residual_m[a] = rm
    solve.preconditioned[a] = z
    solve.preconditioned_m[a] = zm
    solve.direction[a] = z
    solve.direction_m[a] = zm


@wp.kernel
def relax_solution(solution: wp.array(dtype=wp.vec3d), preconditioned: wp.array(dtype=wp.vec3d),
                   weight: wp.float64):
    """u += weight D^-1 r with r computed afresh: one damped Jacobi sweep. It reduces each
    particle's residual relative to its own diagonal, where the conjugate gradient, a global
    method, weighs particles by the size of their rows: in spherical geometry the rows near the
    centre are 1e4 times smaller than the outer ones, and a few CG iterations per step left their
    residual (and so their acceleration) 100 times above the rest (docs/exactness.md)."""
    a = wp.tid()
    solution[a] = solution[a] + weight * preconditioned[a]


@wp.kernel
def partial_dot(x: wp.array(dtype=wp.vec3d), xm: wp.array(dtype=wp.mat33d), y: wp.array(dtype=wp.vec3d),
                ym: wp.array(dtype=wp.mat33d), partial: wp.array(dtype=wp.float64)):
    """partial[k] = sum of x_i . y_i + xm_i : ym_i over i = k, k + P, ... (P = partial.shape[0])."""
    k = wp.tid()
    total = wp.float64(0.0)
    for i in range(k, x.shape[0], partial.shape[0]):
        total += wp.dot(x[i], y[i]) + wp.ddot(xm[i], ym[i])
    partial[k] = total


@wp.kernel
def finish_dot(partial: wp.array(dtype=wp.float64), slot: int, cg: wp.array(dtype=wp.float64)):
    """cg[slot] = sum of the partial sums (one thread, fixed order)."""
    total = wp.float64(0.0)
    for k in range(partial.shape[0]):
        total += partial[k]
    cg[slot] = total


@wp.func
def safe_ratio(num: wp.float64, den: wp.float64) -> wp.float64:
    """num/den, 0 when den is not positive (a converged or empty system)."""
    out = wp.float64(0.0)
    if den > wp.float64(1.0e-300):
        out = num / den
    return out


@wp.kernel
def step_solution(solve: CgState):
    """alpha = r.z / p.Kp; u += alpha p; r -= alpha Kp; z = D^-1 r."""
    a = wp.tid()
    alpha = safe_ratio(solve.cg[RZ], solve.cg[PKP])
    solve.xi[a] = solve.xi[a] + alpha * solve.direction[a]
    solve.xi_m[a] = solve.xi_m[a] + alpha * solve.direction_m[a]
    r = solve.residual[a] - alpha * solve.applied[a]
    rm = solve.residual_m[a] - alpha * solve.applied_m[a]
    solve.residual[a] = r
    solve.residual_m[a] = rm
    z, zm = precondition(r, rm, solve.inverse_diagonal[a], solve.inverse_diagonal_m[a])
    solve.preconditioned[a] = z
    solve.preconditioned_m[a] = zm


@wp.kernel
def step_direction(solve: CgState):
    """beta = r.z_new / r.z_old; p = z + beta p."""
    a = wp.tid()
    beta = safe_ratio(solve.cg[RZ_NEW], solve.cg[RZ])
    solve.direction[a] = solve.preconditioned[a] + beta * solve.direction[a]
    solve.direction_m[a] = solve.preconditioned_m[a] + beta * solve.direction_m[a]


@wp.kernel
def shift_scalars(cg: wp.array(dtype=wp.float64)):
    cg[RZ] = cg[RZ_NEW]

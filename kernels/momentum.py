"""Momentum at motion particles: MLS stress divergence plus the curvilinear hoop terms.

For motion particle ``a`` with stress neighbours ``j`` (offsets ``d_j = y_j - x_a``,
weights ``w_j = |d_j|^-3``), the fit carries an intercept because the motion particle has
no stress of its own (docs/method.md section 2):

    W = sum w_j,  dbar = sum w_j d_j / W,  M = sum w_j (d_j - dbar)(d_j - dbar)^T
    g_j = M^-1 (d_j - dbar)
    (div sigma)_alpha = sum_j w_j sigma_j,alpha-beta g_j,beta      (the mean drops out)
    f(x_a) = sum_j phi_j f_j,   phi_j = w_j (1/W - dbar . g_j)    (WLS intercept)

The intercept weights ``phi_j`` give the density (through the specific volume ``1/rho``)
and the stress needed by the hoop terms at the motion particle.
"""

import warp as wp

from .deformation import correction_of, correction_weight, gradient_weights
from .mirror import MirrorPlanes, entry_code, entry_index, image_position, reflect_point, reflect_tensor, reflect_vector
from .mls import moment_inverse, mls_weight
from .views import ContactState, Correction, Csr, MlsFit, MotionSet, StressSet


@wp.kernel
def direct_acceleration(motion: MotionSet, owners: Csr, stress: StressSet, planes: MirrorPlanes, dim: int, n_hoop: int):
    """The seed's eq. (1): an MLS stress divergence at each motion particle, over a symmetric neighbour relation.

    The stress neighbours of motion particle ``a`` are the stress particles whose lists
    contain ``a`` (the exact transpose ``owners[owner_offsets[a]:owner_offsets[a+1]]`` of the
    stress->motion lists that eq. (2) uses), so ``a`` sees ``s`` exactly when ``s`` sees ``a``:
    one neighbour relation for both fits (seed section 2.4: motion particles have stress
    particles as neighbours and vice versa). An owner entry ``(s, code)`` means ``s`` sees
    the image of ``a`` under the reflections of ``code``; ``a`` then sees the image of ``s``
    under the same reflections, at the same distance. The stress particles' spacing, which
    continuity keeps equal to their own neighbourhood's, sets every radius; a motion particle
    needs no spacing of its own (its output spacing, the weighted mean of its neighbours',
    sizes only the hourglass pairs).

    Outputs: acceleration [cm/us^2] = (div(sigma + Q) + hoop terms) / rho, the WLS-interpolated
    density [g/cc] (from the specific volume ``1/rho``, seed section 2.3) and spacing [cm].
    """
    a = wp.tid()
    xa = motion.positions[a]
    ha = motion.spacing[a]
    start = owners.offsets[a]
    end = owners.offsets[a + 1]

    wsum = wp.float64(0.0)
    dsum = wp.vec3d(0.0, 0.0, 0.0)
    for idx in range(start, end):
        d = image_position(owners.values[idx], stress.positions, planes) - xa
        w = mls_weight(d, stress.spacing[entry_index(owners.values[idx])])
        wsum += w
        dsum += w * d
    if wsum <= wp.float64(0.0):
        # nobody sees this particle: no stress acts on it (a fault is flagged elsewhere if
        # that matters; a motion particle far outside every stencil carries no force)
        motion.acceleration[a] = wp.vec3d(0.0, 0.0, 0.0)
        motion.spacing[a] = ha
        return
    dbar = dsum / wsum

    m = wp.mat33d(0.0)
    for idx in range(start, end):
        d = image_position(owners.values[idx], stress.positions, planes) - xa
        w = mls_weight(d, stress.spacing[entry_index(owners.values[idx])])
        dd = d - dbar
        m += w * wp.outer(dd, dd)
    minv = moment_inverse(m, dim)

    div = wp.vec3d(0.0, 0.0, 0.0)
    s_here = wp.mat33d(0.0)
    volume_here = wp.float64(0.0)
    volume_mean = wp.float64(0.0)
    h_mean = wp.float64(0.0)
    for idx in range(start, end):
        entry = owners.values[idx]
        j = entry_index(entry)
        d = image_position(entry, stress.positions, planes) - xa
        w = mls_weight(d, stress.spacing[j])
        g = minv * (d - dbar)
        s_total = reflect_tensor(stress.stress[j] + stress.viscous_stress[j], entry_code(entry))
        div += w * (s_total * g)
        phi = w * (wp.float64(1.0) / wsum - wp.dot(dbar, g))
        s_here += phi * s_total
        volume_here += phi / stress.density[j]
        volume_mean += w / stress.density[j]
        h_mean += w * stress.spacing[j]
    # the intercept can undershoot at a steep one-sided boundary: fall back to the mean
    if volume_here <= wp.float64(0.0):
        volume_here = volume_mean / wsum
    rho = wp.float64(1.0) / volume_here

    force = div
    r = xa[0]
    if n_hoop > 0 and r > wp.float64(1.0e-12) * ha:
        hoop_sum = wp.float64(0.0)
        for k in range(3):
            if k >= dim and k < dim + n_hoop:
                hoop_sum += s_here[k, k]
        force[0] = force[0] + (wp.float64(n_hoop) * s_here[0, 0] - hoop_sum) / r
        for k in range(1, 3):
            if k < dim:
                force[k] = force[k] + wp.float64(n_hoop) * s_here[0, k] / r

    motion.acceleration[a] = force / rho
    motion.density[a] = rho
    motion.spacing[a] = h_mean / wsum


@wp.func
def constraint_frame(nc: wp.vec3d, mask: int, dim: int, face_e: wp.vec3d, e: wp.vec3d, bd: wp.vec3d, phi: wp.float64):
    """A face particle whose velocity is prescribed along the contact normal ``nc`` (and on the
    masked axes): ``dv_s/dv_a = phi P`` with ``P = diag(free components) - nc nc^T``. Returns
    (``P``, the face vector used, ``e'`` where it is set and the fit's ``e`` elsewhere, and
    ``w B d + phi (e' - e)``, the neighbour's gradient weight with ``e'`` in place of ``e``)."""
    proj = wp.mat33d(0.0) - wp.outer(nc, nc)
    for k in range(3):
        if k < dim and (mask >> k) & 1 == 0:
            proj[k, k] = proj[k, k] + wp.float64(1.0)
    ec = face_e
    if wp.length_sq(ec) == wp.float64(0.0):  # not given: the fit's own e
        ec = e
    return proj, ec, bd + phi * (ec - e)


@wp.func
def constrained_rates(lead_rates: wp.vec3d, bde: wp.vec3d, pse: wp.vec3d, phi: wp.float64, proj: wp.mat33d,
                      ec: wp.vec3d, hoop: wp.float64, r: wp.float64, on_axis: bool, dim: int, n_hoop: int) -> wp.vec3d:
    """Per used direction ``alpha``, the derivative of a constrained face particle's stress power
    per unit volume with respect to the neighbour's velocity component ``alpha``:
    ``lead_rates[alpha] - phi pse[alpha]`` plus the hoop terms (``hoop``: the hoop stress sum;
    ``r`` [cm] the radius, on the axis their limit). ``pse = P (sigma e')``, ``lead_rates =
    sigma (w B d + phi (e' - e))`` (:func:`constraint_frame`)."""
    out = wp.vec3d(0.0, 0.0, 0.0)
    for alpha in range(3):
        if alpha < dim:
            dp = lead_rates[alpha] - phi * pse[alpha]
            if n_hoop > 0:
                if on_axis:
                    lead = wp.float64(0.0)
                    if alpha == 0:
                        lead = bde[0]
                    dp += hoop * (lead - phi * proj[0, alpha] * ec[0])
                else:
                    dp += hoop * phi * proj[0, alpha] / r
            out[alpha] = dp
    return out


@wp.kernel
def compatible_acceleration(motion: MotionSet, owners: Csr, stress: StressSet, fit: MlsFit, faces: ContactState,
                            correction: Correction, base: wp.float64, planes: MirrorPlanes, dim: int, n_hoop: int):
    """Force on each motion particle as the exact adjoint of the stress-particle MLS gradient.

    The stress power is ``P = sum_s V_s sigma_s : L_s`` with ``L_s`` the (linear in v) MLS
    velocity gradient of :mod:`.deformation`, hoop rates included. The force is
    ``F_a = -dP/dv_a``, gathered over the stress particles whose lists contain ``a`` (the
    transposed list ``owners[owner_offsets[a]:owner_offsets[a+1]]``). Then
    ``sum_a F_a . v_a = -P`` exactly, so kinetic plus internal energy is conserved by the
    spatial discretisation, and because the MLS gradient of a uniform velocity is zero,
    ``sum_a F_a = 0`` (momentum is conserved) except through prescribed velocities.
    Curvilinear geometry needs no separate hoop force: it enters through ``L_kk = v_r/r``
    and the geometry-weighted volumes ``V_s = m_s/rho_s``. ``acceleration = F_a / m_a``.

    ``faces.normal[s]`` (the contact faces), a unit vector ``n`` (zero: none), marks a velocity
    prescribed along ``n`` (contact, :mod:`.contact`): then ``dv_s/dv_a = phi P`` with
    ``P = diag(free components) - n n^T`` and the force is the adjoint of that gradient.
    There ``faces.face_e[s]`` (``e'``, :func:`wsph.kernels.contact_face.face_gradient_vector`),
    where it is not zero, replaces the fit's ``e``: ``L = sum w v_a (B d)^T + v_fit (e' - e)^T
    - v_s e'^T``.

    ``use_correction`` 1 adds the integration-constraint correction ``Delta_sa`` of
    :mod:`.deformation` to the gradient weights (the same one the deformation sweep adds, so
    the force stays the exact adjoint). ``base`` multiplies the uncorrected weights (1 for the
    force).
    """
    a = wp.tid()
    xa = motion.positions[a]
    force = wp.vec3d(0.0, 0.0, 0.0)
    for idx in range(owners.offsets[a], owners.offsets[a + 1]):
        s = entry_index(owners.values[idx])
        code = entry_code(owners.values[idx])
        ys = stress.positions[s]
        # owner s sees the image of a under the reflections of code; the force on that
        # image, reflected back, is the force on a (v_image = M v_a)
        d = reflect_point(xa, code, planes) - ys
        w = mls_weight(fit.weight_map[s] * d, stress.spacing[s])  # the fit's weight
        phi, bd = gradient_weights(s, d, w, base, fit)
        if correction.on != 0:
            f = correction_of(correction, a, code, d)
            bd += correction_weight(d, w, f, correction.mean[s], correction.slope[s], fit.dbar[s])
        e = fit.e[s]
        sig = stress.stress[s] + stress.viscous_stress[s]
        volume = stress.mass[s] / stress.density[s]
        mask = stress.fixed_mask[s]
        # hoop stress sum and whether the particle sits on the axis / at the centre
        hoop = wp.float64(0.0)
        for k in range(3):
            if k >= dim and k < dim + n_hoop:
                hoop += sig[k, k]
        r = ys[0]
        on_axis = r <= wp.float64(1.0e-9) * stress.spacing[s]
        image_force = wp.vec3d(0.0, 0.0, 0.0)
        nc = faces.normal[s]
        if wp.length_sq(nc) > wp.float64(0.25):
            # velocity prescribed along nc (and on the masked axes): dv_s/dv_a = phi P
            proj, ec, bde = constraint_frame(nc, mask, dim, faces.face_e[s], e, bd, phi)
            rates = constrained_rates(sig * bde, bde, proj * (sig * ec), phi, proj, ec, hoop, r, on_axis, dim, n_hoop)
            for alpha in range(3):
                if alpha < dim:
                    image_force[alpha] = -volume * rates[alpha]
            force += reflect_vector(image_force, code)
            continue
        for alpha in range(3):
            if alpha < dim:
                free = (mask >> alpha) & 1 == 0
                c = bd
                if free:
                    c = bd - phi * e
                dp = wp.float64(0.0)
                for beta in range(3):
                    dp += sig[alpha, beta] * c[beta]
                if alpha == 0 and n_hoop > 0:
                    if on_axis:
                        dp += hoop * c[0]
                    elif free:
                        dp += hoop * phi / r
                image_force[alpha] = -volume * dp
        force += reflect_vector(image_force, code)
    motion.acceleration[a] = force / motion.mass[a]

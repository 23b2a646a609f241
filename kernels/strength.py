"""Deviatoric stress at stress particles: Jaumann-rate elasticity, radial return, Johnson-Cook.

Per step, with ``L`` the velocity gradient of the deformation stage (hoop rates on the
diagonal in curvilinear geometry, unused directions 0), ``D = (L + L^T)/2``,
``W = (L - L^T)/2``, ``D' = D - tr(D)/3 I`` (trace over all three directions, hoop included):

1. objective rotation of the old deviator, ``S_r = Q S^n Q^T`` with the Hughes-Winget
   rotation ``Q = (I - dt W/2)^-1 (I + dt W/2)``: exactly orthogonal, and to second order
   the Jaumann term ``dt (W S - S W)``, so a rigid spin rotates S and changes no invariant;
2. elastic trial ``S* = S_r + 2 G dt D'``;
3. von Mises radial return: with ``q* = sqrt(3/2 S*:S*)`` and the flow stress ``Y`` at the
   start of the step, if ``q* > Y`` the equivalent plastic strain grows by
   ``d eps_p = (q* - Y) / (3 G + H)`` and ``S^{n+1} = ((Y + H d eps_p)/q*) S*``; otherwise
   ``S^{n+1} = S*`` (elastic states are left alone). ``H`` (``hardening_modulus``) is the
   slope ``dY/d eps_p`` of a linear-hardening model, for which this return is exact (the
   consistency condition ``q^{n+1} = Y(eps_p^{n+1})`` holds at the end of the step); it is 0
   for the other models, whose return is explicit in the hardening (the stress ends on the
   start-of-step flow stress);
4. plastic work per unit mass ``dW_p = (Y + H d eps_p / 2) d(eps_p) / rho^{n+1}``; temperature
   ``T = T_room + heat_per_work * W_p`` (``heat_per_work = beta / c_v``, Taylor-Quinney
   ``beta = 0.9``; 0 without thermal softening);
5. deviatoric work per unit mass of the step, ``dt (S^n + S^{n+1})/2 : D / rho_mid``
   (elastic shear energy plus plastic heat), which the EOS stage adds to the energy.

Flow stress (Johnson & Cook 1983)::

    Y = (A + B eps_p^n) (1 + C ln(max(rate / rate_ref, 1))) (1 - T*^m),
    T* = clamp((T - T_room) / (T_melt - T_room), 0, 1),  rate = sqrt(2/3 D':D')

evaluated at the start-of-step plastic strain and temperature (explicit). Perfect
plasticity is the special case ``A = Y, B = 0, C = 0, heat_per_work = 0``; linear hardening
``Y0 + H eps_p`` is ``A = Y0, B = H, n = 1, C = 0, heat_per_work = 0`` with
``hardening_modulus = H``; power-law hardening ``Y0 + B eps_p^n`` is ``C = 0,
heat_per_work = 0``.
"""

import warp as wp

from .views import MaterialState


@wp.struct
class FlowModel:
    """A strength model as :func:`strength_update` takes it: the shear modulus [Mbar], the
    Johnson-Cook ``a, b`` [Mbar], ``n, c, m``, ``t_room, t_melt`` [K], ``rate_ref`` [1/us],
    ``heat_per_work`` [K g/(Mbar cc)] and ``hardening_modulus`` [Mbar] (H of a linear-hardening
    model, else 0)."""

    shear_modulus: wp.float64
    a: wp.float64
    b: wp.float64
    n: wp.float64
    c: wp.float64
    m: wp.float64
    t_room: wp.float64
    t_melt: wp.float64
    rate_ref: wp.float64
    heat_per_work: wp.float64
    hardening_modulus: wp.float64


def flow_model(shear_modulus: float, kernel_parameters) -> FlowModel:
    """:class:`FlowModel` of ``G`` and a model's ``kernel_parameters()`` (``A, B, n, C, m, T_room,
    T_melt, rate0, beta/c_v, H``, :mod:`wsph.materials`)."""
    out = FlowModel()
    out.shear_modulus = float(shear_modulus)
    names = ("a", "b", "n", "c", "m", "t_room", "t_melt", "rate_ref", "heat_per_work", "hardening_modulus")
    values = [float(v) for v in kernel_parameters]
    if len(values) != len(names):
        raise ValueError(f"kernel_parameters: expected {len(names)} values ({', '.join(names)}), got {len(values)}")
    for name, value in zip(names, values):
        setattr(out, name, value)
    return out


@wp.func
def johnson_cook_flow_stress(eps_p: wp.float64, rate: wp.float64, temperature: wp.float64, a: wp.float64,
                             b: wp.float64, n: wp.float64, c: wp.float64, m: wp.float64, t_room: wp.float64,
                             t_melt: wp.float64, rate_ref: wp.float64) -> wp.float64:
    """Johnson-Cook flow stress [Mbar]; strain rates [1/us], temperatures [K]."""
    hardening = a
    if eps_p > wp.float64(0.0) and b != wp.float64(0.0):
        hardening = a + b * wp.pow(eps_p, n)
    rate_factor = wp.float64(1.0)
    ratio = rate / rate_ref
    if c != wp.float64(0.0) and ratio > wp.float64(1.0):
        rate_factor = wp.float64(1.0) + c * wp.log(ratio)
    t_star = (temperature - t_room) / (t_melt - t_room)
    softening = wp.float64(1.0)
    if t_star >= wp.float64(1.0):
        softening = wp.float64(0.0)
    elif t_star > wp.float64(0.0):
        softening = wp.float64(1.0) - wp.pow(t_star, m)
    return hardening * rate_factor * softening


@wp.func
def deviator(a: wp.mat33d) -> wp.mat33d:
    tr = (a[0, 0] + a[1, 1] + a[2, 2]) / wp.float64(3.0)
    return a - wp.mat33d(tr, 0.0, 0.0, 0.0, tr, 0.0, 0.0, 0.0, tr)


@wp.func
def rotate_objectively(dev: wp.mat33d, spin: wp.mat33d, dt: wp.float64) -> wp.mat33d:
    """``Q S Q^T`` with the Hughes-Winget rotation of ``dt`` times ``spin`` [1/us]."""
    eye = wp.identity(3, dtype=wp.float64)
    half = wp.float64(0.5) * dt * spin
    q = wp.inverse(eye - half) * (eye + half)
    return q * dev * wp.transpose(q)


@wp.kernel
def strength_update(clock: wp.array(dtype=wp.float64), body: MaterialState, model: FlowModel):
    """Updates S [Mbar], eps_p [-], W_p [Mbar cc/g] of ``body``; writes this step's deviatoric work
    [Mbar cc/g] (``model``: :class:`FlowModel`)."""
    s = wp.tid()
    dt = clock[1]
    shear_modulus = model.shear_modulus
    hardening_modulus = model.hardening_modulus
    lg = body.velocity_gradient[s]
    dsym = wp.float64(0.5) * (lg + wp.transpose(lg))
    spin = wp.float64(0.5) * (lg - wp.transpose(lg))
    dprime = deviator(dsym)
    s_old = body.deviatoric_stress[s]
    # deviator() strips round-off trace so S stays exactly deviatoric over many steps
    trial = deviator(rotate_objectively(s_old, spin, dt) + (wp.float64(2.0) * shear_modulus * dt) * dprime)
    q_trial = wp.sqrt(wp.float64(1.5) * wp.ddot(trial, trial))
    rate = wp.sqrt(wp.float64(2.0) / wp.float64(3.0) * wp.ddot(dprime, dprime))
    eps_p = body.plastic_strain[s]
    w_p = body.plastic_work[s]
    temperature = model.t_room + model.heat_per_work * w_p
    y = johnson_cook_flow_stress(eps_p, rate, temperature, model.a, model.b, model.n, model.c, model.m,
                                 model.t_room, model.t_melt, model.rate_ref)
    s_new = trial
    d_eps = wp.float64(0.0)
    y_end = y
    if q_trial > y:
        d_eps = (q_trial - y) / (wp.float64(3.0) * shear_modulus + hardening_modulus)
        y_end = y + hardening_modulus * d_eps  # = y exactly when H = 0
        if q_trial > wp.float64(0.0):
            s_new = (y_end / q_trial) * trial
    rho1 = body.density[s]
    rho_mid = wp.float64(0.5) * (body.density_old[s] + rho1)
    body.plastic_strain[s] = eps_p + d_eps
    body.plastic_work[s] = w_p + wp.float64(0.5) * (y + y_end) * d_eps / rho1
    body.deviatoric_work[s] = dt * wp.float64(0.5) * wp.ddot(s_old + s_new, dsym) / rho_mid
    body.deviatoric_stress[s] = s_new

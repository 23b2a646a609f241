"""Mie-Grueneisen energy update, pressure and sound speed at stress particles.

Equation of state (docs/method.md section 4), ``eta = 1 - rho0/rho``, ``K = rho0 c0^2``::

    p_H(eta) = K eta / (1 - s eta)^2   (compression, eta > 0),   K eta   (tension)
    p(rho, e) = A(rho) + Gamma0 rho0 e,      A = p_H (1 - Gamma0 eta / 2)

Sound speed ``c^2 = dp/drho|_e + p/rho^2 dp/de|_rho`` with ``dp/de = Gamma0 rho0`` and
``dp/drho|_e = (rho0/rho^2) dA/deta``, ``dA/deta = p_H' (1 - Gamma0 eta/2) - Gamma0 p_H / 2``,
``p_H' = K (1 + s eta)/(1 - s eta)^3`` in compression, ``K`` in tension; ``c^2`` is floored at
``sound_speed_floor^2`` (deep tension can make it negative). ``eta`` is clamped below
``0.95/s``, short of the pole of the compression branch.

Energy equation: the one of :mod:`.eos_energy` (time-centred on the pressure, solved exactly)
with ``a = A(eta)``, ``b = Gamma0 rho0`` and ``extra = dt Q:D / rho_mid + w_dev``, where
``w_dev`` is the deviatoric work of the step per unit mass (computed by the strength stage, 0
without strength). No energy floor is applied: the tension branch is part of the model.

For a body with strength the stress is ``sigma = -p I + S`` and the ``sound_speed`` array
holds the longitudinal speed ``sqrt(c^2 + 4 G / (3 rho))``, which is what the time step,
the viscosity and the contact impedance need.
"""

import warp as wp

from .eos_energy import centred_energy_step, step_viscous_heating
from .views import MaterialState

ETA_LIMIT = wp.constant(wp.float64(0.95))


@wp.struct
class SolidEos:
    """A solid body's Mie-Grueneisen constants as its kernels take them: ``rho0`` [g/cc], ``c0``
    [cm/us], ``slope`` (s), ``gamma0``, the shear modulus [Mbar] of the signal speed (0: the bulk
    speed), the sound-speed floor [cm/us], and ``has_deviator`` (1: a solid with strength, whose
    deviatoric stress and work the kernels read; 0: they are not read)."""

    rho0: wp.float64
    c0: wp.float64
    slope: wp.float64
    gamma0: wp.float64
    shear_modulus: wp.float64
    sound_speed_floor: wp.float64
    has_deviator: int


def solid_eos(eos, shear_modulus: float, sound_speed_floor: float, has_deviator: bool) -> SolidEos:
    """:class:`SolidEos` of a :class:`wsph.materials.MieGruneisen` ``eos`` (``rho0, c0, s, gamma0``)."""
    out = SolidEos()
    out.rho0, out.c0, out.slope, out.gamma0 = float(eos.rho0), float(eos.c0), float(eos.s), float(eos.gamma0)
    out.shear_modulus = float(shear_modulus)
    out.sound_speed_floor = float(sound_speed_floor)
    out.has_deviator = int(has_deviator)
    return out


@wp.func
def mg_eta(rho: wp.float64, rho0: wp.float64, s: wp.float64) -> wp.float64:
    """Compression ``1 - rho0/rho``, clamped short of the pole at 1/s."""
    eta = wp.float64(1.0) - rho0 / rho
    if s > wp.float64(0.0):
        eta = wp.min(eta, ETA_LIMIT / s)
    return eta


@wp.func
def mg_reference(eta: wp.float64, rho0: wp.float64, c0: wp.float64, s: wp.float64, gamma0: wp.float64) -> wp.vec2d:
    """(A, dA/deta) [Mbar]: the energy-independent part of p and its eta derivative."""
    k = rho0 * c0 * c0
    ph = k * eta
    dph = k
    if eta > wp.float64(0.0):
        x = wp.float64(1.0) - s * eta
        ph = k * eta / (x * x)
        dph = k * (wp.float64(1.0) + s * eta) / (x * x * x)
    half_g = wp.float64(0.5) * gamma0
    return wp.vec2d(ph * (wp.float64(1.0) - half_g * eta), dph * (wp.float64(1.0) - half_g * eta) - half_g * ph)


@wp.func
def mg_sound_speed_squared(rho: wp.float64, p: wp.float64, da: wp.float64, rho0: wp.float64,
                           gamma0: wp.float64) -> wp.float64:
    """``c^2`` [cm^2/us^2] from ``dA/deta`` and the pressure (not floored)."""
    return (rho0 / (rho * rho)) * (da + p * gamma0)


@wp.func
def signal_speed(c2: wp.float64, shear_modulus: wp.float64, rho: wp.float64, floor: wp.float64) -> wp.float64:
    """Longitudinal speed ``sqrt(max(c^2, floor^2) + 4G/(3 rho))`` [cm/us] (bulk speed when G = 0)."""
    return wp.sqrt(wp.max(c2, floor * floor) + wp.float64(4.0) * shear_modulus / (wp.float64(3.0) * rho))


@wp.func
def mg_store(body: MaterialState, s: int, rho: wp.float64, e: wp.float64, ref: wp.vec2d, m: SolidEos) -> wp.float64:
    """Stores the pressure ``A + Gamma0 rho0 e`` [Mbar] and the signal speed [cm/us] of particle ``s``
    at density ``rho`` [g/cc] and energy ``e`` [Mbar cc/g], ``ref`` = (A, dA/deta) of ``rho``; returns p."""
    p = ref[0] + m.gamma0 * m.rho0 * e
    body.pressure[s] = p
    c2 = mg_sound_speed_squared(rho, p, ref[1], m.rho0, m.gamma0)
    body.sound_speed[s] = signal_speed(c2, m.shear_modulus, rho, m.sound_speed_floor)
    return p


@wp.func
def mg_reference_of(rho: wp.float64, m: SolidEos) -> wp.vec2d:
    """:func:`mg_reference` at density ``rho`` [g/cc] (``eta`` clamped, :func:`mg_eta`)."""
    return mg_reference(mg_eta(rho, m.rho0, m.slope), m.rho0, m.c0, m.slope, m.gamma0)


@wp.kernel
def mie_gruneisen_update(clock: wp.array(dtype=wp.float64), body: MaterialState, m: SolidEos, staggered: int):
    """Energy [Mbar cc/g], pressure [Mbar], signal speed [cm/us] and stress [Mbar] of a solid.

    ``m.has_deviator`` 1 (a solid with strength): the deviatoric work [Mbar cc/g] of the step is
    added to the energy, ``sigma = -p I + S`` and ``sound_speed`` is the longitudinal speed with
    ``m.shear_modulus`` [Mbar]; 0 (strengthless): the deviatoric stress and work are not read,
    ``sigma = -p I`` and the speed is the bulk one (``shear_modulus`` 0)."""
    s = wp.tid()
    rho1 = body.density[s]
    extra = step_viscous_heating(clock[1], body, s)
    if m.has_deviator == 1:
        extra = extra + body.deviatoric_work[s]
    ref = mg_reference_of(rho1, m)
    e1 = centred_energy_step(body.energy[s], body.pressure[s], body.density_old[s], rho1, ref[0], m.gamma0 * m.rho0,
                             extra, staggered)
    if staggered == 0:
        body.energy[s] = e1
    p1 = mg_store(body, s, rho1, e1, ref, m)
    if m.has_deviator == 1:
        body.stress[s] = body.deviatoric_stress[s] - wp.mat33d(p1, 0.0, 0.0, 0.0, p1, 0.0, 0.0, 0.0, p1)
    else:
        body.stress[s] = wp.mat33d(-p1, 0.0, 0.0, 0.0, -p1, 0.0, 0.0, 0.0, -p1)


@wp.kernel
def mie_gruneisen_state(body: MaterialState, m: SolidEos):
    """Pressure [Mbar], signal speed [cm/us] and stress [Mbar] of ``body`` from its density and
    energy (initialisation, and the reference the tests compare with). The deviatoric stress is
    read only when ``m.has_deviator`` is 1."""
    s = wp.tid()
    rho = body.density[s]
    p = mg_store(body, s, rho, body.energy[s], mg_reference_of(rho, m), m)
    sigma = wp.mat33d(-p, 0.0, 0.0, 0.0, -p, 0.0, 0.0, 0.0, -p)
    if m.has_deviator == 1:
        sigma = sigma + body.deviatoric_stress[s]
    body.stress[s] = sigma


@wp.kernel
def mie_gruneisen_plane_stress_surface(
    normal: wp.array(dtype=wp.vec3d),
    free_surface: wp.array(dtype=wp.int32),
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_tangent: wp.array(dtype=wp.vec3d),
    deviatoric_stress: wp.array(dtype=wp.mat33d),
    energy: wp.array(dtype=wp.float64),
    rho0: wp.float64,
    c0: wp.float64,
    slope: wp.float64,
    gamma0: wp.float64,
    shear_modulus: wp.float64,
    sound_speed_floor: wp.float64,
    density: wp.array(dtype=wp.float64),
    pressure: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=wp.mat33d),
):
    """Free-surface particles of a solid in plane stress: the pressure is the one that zeroes
    the normal stress, ``p = n.S.n`` [Mbar], and the density [g/cc] the one the EOS gives for it
    at the particle's energy (Newton on the monotone ``A(eta)``); ``stress = S - p I``.

    A particle in contact (``contact_normal`` nonzero) has its normal stress set by the contact
    condition; only at a corner of the contact (``contact_tangent`` nonzero: the free side's
    in-plane direction) is it in plane stress, along that free direction. Other contact
    particles and particles without a normal are left alone.
    """
    s = wp.tid()
    if free_surface[s] == 0:
        return
    n = normal[s]
    if wp.length(contact_normal[s]) > wp.float64(0.5):
        n = contact_tangent[s]
    if wp.length(n) < wp.float64(0.5):
        return
    dev = deviatoric_stress[s]
    target = wp.dot(n, dev * n)
    rhs = target - gamma0 * rho0 * energy[s]
    eta = mg_eta(density[s], rho0, slope)
    eta_max = wp.float64(0.5)
    if slope > wp.float64(0.0):
        eta_max = wp.float64(0.5) * ETA_LIMIT / slope
    for _it in range(12):
        ref = mg_reference(eta, rho0, c0, slope, gamma0)
        eta = wp.clamp(eta - (ref[0] - rhs) / ref[1], wp.float64(-0.5), eta_max)
    rho = rho0 / (wp.float64(1.0) - eta)
    ref = mg_reference(eta, rho0, c0, slope, gamma0)
    density[s] = rho
    pressure[s] = target
    c2 = mg_sound_speed_squared(rho, target, ref[1], rho0, gamma0)
    sound_speed[s] = signal_speed(c2, shear_modulus, rho, sound_speed_floor)
    stress[s] = dev - wp.mat33d(target, 0.0, 0.0, 0.0, target, 0.0, 0.0, 0.0, target)

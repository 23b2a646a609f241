"""The energy update shared by every equation of state linear in the energy, ``p = a(rho) + b(rho) e``.

Energy equation at stress particles, time-centred on the pressure and tied to the continuity
update through the change of specific volume ``dV = 1/rho^{n+1} - 1/rho^n``::

    e^{n+1} = e^n - (p^n + p^{n+1})/2 dV + extra,      p^{n+1} = a(rho^{n+1}) + b(rho^{n+1}) e^{n+1}

with ``extra`` the viscous work ``dt Q:D / rho_mid`` (plus the deviatoric work of a solid). As
``p^{n+1}`` is linear in ``e^{n+1}`` this is solved exactly, with no iteration. The ideal gas
has ``a = 0``, ``b = (gamma - 1) rho``; Mie-Grueneisen ``a = A(eta)``, ``b = Gamma0 rho0``.
"""

import warp as wp

from .views import MaterialState


@wp.struct
class EnergyControls:
    """The scene's controls of an energy update: the floor of the specific energy [Mbar cc/g]
    (gases; a solid's tension branch has none), the floor of the sound speed [cm/us], and
    ``staggered`` (1: the compatible energy scheme, ``energy`` is the conserved half-step one and
    only the pressure's whole-step energy is predicted)."""

    energy_floor: wp.float64
    sound_speed_floor: wp.float64
    staggered: int


def energy_controls(scene, staggered: int) -> EnergyControls:
    """:class:`EnergyControls` of a scene's floors and the energy scheme flag ``staggered``."""
    out = EnergyControls()
    out.energy_floor = float(scene.energy_floor)
    out.sound_speed_floor = float(scene.sound_speed_floor)
    out.staggered = int(staggered)
    return out


@wp.func
def store_hydrostatic(body: MaterialState, s: int, p: wp.float64, c: wp.float64):
    """Pressure ``p`` [Mbar], sound speed ``c`` [cm/us] and the stress ``-p I`` [Mbar] of particle ``s``."""
    body.pressure[s] = p
    body.sound_speed[s] = c
    body.stress[s] = wp.mat33d(-p, 0.0, 0.0, 0.0, -p, 0.0, 0.0, 0.0, -p)


@wp.func
def step_viscous_heating(dt: wp.float64, body: MaterialState, s: int) -> wp.float64:
    """:func:`viscous_heating` of particle ``s`` of ``body`` over a step ``dt`` [us]."""
    return viscous_heating(dt, body.velocity_gradient[s], body.viscous_stress[s], body.density_old[s],
                           body.density[s])


@wp.func
def viscous_power(velocity_gradient: wp.mat33d, viscous_stress: wp.mat33d) -> wp.float64:
    """``Q:D`` [Mbar/us], ``D = (L + L^T)/2`` the strain rate of the velocity gradient ``L`` [1/us]."""
    dsym = wp.float64(0.5) * (velocity_gradient + wp.transpose(velocity_gradient))
    return wp.ddot(viscous_stress, dsym)


@wp.func
def viscous_heating(dt: wp.float64, velocity_gradient: wp.mat33d, viscous_stress: wp.mat33d,
                    rho_old: wp.float64, rho_new: wp.float64) -> wp.float64:
    """Viscous work of the step per unit mass, ``dt Q:D / rho_mid`` [Mbar cc/g], with
    ``D = (L + L^T)/2`` [1/us], ``Q`` [Mbar], ``rho_mid = (rho^n + rho^{n+1})/2`` [g/cc]."""
    rho_mid = wp.float64(0.5) * (rho_old + rho_new)
    return dt * viscous_power(velocity_gradient, viscous_stress) / rho_mid


@wp.func
def centred_energy_step(e0: wp.float64, p0: wp.float64, rho_old: wp.float64, rho_new: wp.float64,
                        a_new: wp.float64, b_new: wp.float64, extra: wp.float64, staggered: int) -> wp.float64:
    """Solve ``e1 = e0 - (p0 + a_new + b_new e1) dV/2 + extra`` for e1 [Mbar cc/g] (``p0``,
    ``a_new`` [Mbar], ``b_new`` [g/cc], densities [g/cc]).

    With ``staggered`` 1 (``e0`` the conserved half-step energy of the compatible energy
    scheme, docs/exactness.md) only half of that increment is added: the predicted whole-step
    energy the pressure needs."""
    dvol = wp.float64(1.0) / rho_new - wp.float64(1.0) / rho_old
    half = wp.float64(1.0)
    if staggered != 0:
        half = wp.float64(0.5)
    return (e0 - half * wp.float64(0.5) * (p0 + a_new) * dvol + half * extra) / (
        wp.float64(1.0) + half * wp.float64(0.5) * b_new * dvol)

"""Ideal-gas energy update and equation of state, ``p = (gamma - 1) rho e``.

The energy equation is the one of :mod:`.eos_energy` (time-centred on the pressure, solved
exactly since ``p^{n+1}`` is linear in ``e^{n+1}``) with ``a = 0``, ``b = (gamma - 1) rho``.

With the compatible energy scheme (``staggered = 1``, docs/exactness.md) ``energy`` already holds
the exactly conserved ``e^{n+1/2}`` (the stress work of the kick, :func:`wsph.kernels.deformation.
stress_power_heating`), and these kernels only predict the whole-step energy the pressure needs,
``e^{n+1} = e^{n+1/2} + (e^{n+1} - e^n)_centred / 2`` with the increment of the formula above
(still solved exactly), leaving ``energy`` unchanged.
"""

import warp as wp

from .eos_energy import EnergyControls, centred_energy_step, step_viscous_heating, store_hydrostatic, viscous_power
from .views import MaterialState


@wp.func
def store_state(body: MaterialState, s: int, e: wp.float64, rho: wp.float64, gamma: wp.float64,
                sound_speed_floor: wp.float64, write_energy: int):
    """Energy ``e`` [Mbar cc/g] at density ``rho`` [g/cc]: p = (gamma - 1) rho e [Mbar], sound
    speed [cm/us] (floored), stress -p I [Mbar]; ``e`` is stored when ``write_energy`` is 1."""
    p = (gamma - wp.float64(1.0)) * rho * e
    if write_energy != 0:
        body.energy[s] = e
    store_hydrostatic(body, s, p, wp.max(wp.sqrt(gamma * p / rho), sound_speed_floor))


@wp.kernel
def ideal_gas_update(clock: wp.array(dtype=wp.float64), body: MaterialState, gamma: wp.float64,
                     controls: EnergyControls, gradient_volume: int):
    """Updates specific energy [Mbar cc/g], pressure [Mbar], sound speed [cm/us], stress [Mbar]
    of ``body`` (``controls.staggered`` 1: the energy is the conserved one and only the
    pressure's is predicted).

    ``gradient_volume`` 0: the volume change of the step is the density ratio's
    (:func:`.eos_energy.centred_energy_step`). 1: it is taken from the velocity gradient,
    ``J = det(I + dt L)`` (the two are the same when the density follows the same ``L``); the
    energy then does not depend on how the density is updated: with ``p = (gamma - 1) rho e``
    the work ``p dV`` is ``(gamma - 1) e (J - 1)`` per unit mass and the viscous work
    ``Q : D / rho_mid`` scales out of ``rho``; ``viscous_stress`` is rescaled (below)."""
    s = wp.tid()
    dt = clock[1]
    rho1 = body.density[s]
    rho0 = body.density_old[s]
    staggered = controls.staggered
    if gradient_volume == 0:
        extra = step_viscous_heating(dt, body, s)
        e1 = centred_energy_step(body.energy[s], body.pressure[s], rho0, rho1, wp.float64(0.0),
                                 (gamma - wp.float64(1.0)) * rho1, extra, staggered)
        store_state(body, s, wp.max(e1, controls.energy_floor), rho1, gamma, controls.sound_speed_floor,
                    1 - staggered)
    else:
        lg = body.velocity_gradient[s]
        jac = wp.determinant(wp.identity(n=3, dtype=wp.float64) + dt * lg)
        q = body.viscous_stress[s]
        viscous_work = viscous_power(lg, q)
        gm1 = gamma - wp.float64(1.0)
        # per unit mass, in units of 1/rho0: dV = (J - 1)/rho0, rho1 dV = (J - 1)/J, rho_mid = rho0 (1 + 1/J)/2;
        # p^n dV with the pressure the force used (stored before this step's hourglass heating)
        half = wp.float64(1.0)
        if staggered != 0:
            half = wp.float64(0.5)
        e1 = (body.energy[s] - half * wp.float64(0.5) * body.pressure[s] / rho0 * (jac - wp.float64(1.0))
              + half * dt * viscous_work / (rho0 * wp.float64(0.5) * (wp.float64(1.0) + wp.float64(1.0) / jac))) / (
            wp.float64(1.0) + half * wp.float64(0.5) * gm1 * (jac - wp.float64(1.0)) / jac
        )
        store_state(body, s, wp.max(e1, controls.energy_floor), rho1, gamma, controls.sound_speed_floor,
                    1 - staggered)
        # Q was computed with rho^n; the next force multiplies it by V^{n+1} = m / rho^{n+1}. Scale it
        # by this step's gradient volume ratio over its density ratio, so that V Q = m h eps (...)
        # J, exactly as when the density follows L: the motion then does not depend on the density
        # field at all (p V = (gamma - 1) m e), only the reported density and pressure do.
        body.viscous_stress[s] = q * (jac * rho1 / rho0)


@wp.kernel
def ideal_gas_state(body: MaterialState, gamma: wp.float64, sound_speed_floor: wp.float64):
    """Pressure, sound speed and stress of ``body`` from its density and energy (initialisation)."""
    s = wp.tid()
    store_state(body, s, body.energy[s], body.density[s], gamma, sound_speed_floor, 1)

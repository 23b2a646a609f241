"""Ideal-gas energy update and equation of state, ``p = (gamma - 1) rho e``.

Energy equation at stress particles, time-centred on the pressure and tied to the
continuity update through the change of specific volume ``dV = 1/rho^{n+1} - 1/rho^n``::

    e^{n+1} = e^n - (p^n + p^{n+1})/2 dV + dt (S:D + Q:D) / rho_mid

Because ``p^{n+1}`` is linear in ``e^{n+1}`` this is solved exactly, with no iteration.

With the compatible energy scheme (``staggered = 1``, docs/exactness.md) ``energy`` already holds
the exactly conserved ``e^{n+1/2}`` (the stress work of the kick, :func:`wsph.kernels.deformation.
stress_power_heating`), and these kernels only predict the whole-step energy the pressure needs,
``e^{n+1} = e^{n+1/2} + (e^{n+1} - e^n)_centred / 2`` with the increment of the formula above
(still solved exactly), leaving ``energy`` unchanged.
"""

import warp as wp


@wp.func
def store_state(
    s: int,
    e: wp.float64,
    rho: wp.float64,
    gamma: wp.float64,
    sound_speed_floor: wp.float64,
    energy: wp.array(dtype=wp.float64),
    pressure: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=wp.mat33d),
    write_energy: int,
):
    """Energy ``e`` [Mbar cc/g] at density ``rho`` [g/cc]: p = (gamma - 1) rho e [Mbar], sound
    speed [cm/us] (floored), stress -p I [Mbar]; ``e`` is stored when ``write_energy`` is 1."""
    p = (gamma - wp.float64(1.0)) * rho * e
    if write_energy != 0:
        energy[s] = e
    pressure[s] = p
    sound_speed[s] = wp.max(wp.sqrt(gamma * p / rho), sound_speed_floor)
    stress[s] = wp.mat33d(-p, 0.0, 0.0, 0.0, -p, 0.0, 0.0, 0.0, -p)


@wp.kernel
def ideal_gas_update(
    clock: wp.array(dtype=wp.float64),
    velocity_gradient: wp.array(dtype=wp.mat33d),
    viscous_stress: wp.array(dtype=wp.mat33d),
    density: wp.array(dtype=wp.float64),
    density_old: wp.array(dtype=wp.float64),
    gamma: wp.float64,
    energy_floor: wp.float64,
    sound_speed_floor: wp.float64,
    staggered: int,
    energy: wp.array(dtype=wp.float64),
    pressure: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=wp.mat33d),
):
    """Updates specific energy [Mbar cc/g], pressure [Mbar], sound speed [cm/us], stress [Mbar]
    (``staggered`` 1: the energy is the conserved one and only the pressure's is predicted)."""
    s = wp.tid()
    dt = clock[1]
    rho1 = density[s]
    rho0 = density_old[s]
    lg = velocity_gradient[s]
    dsym = wp.float64(0.5) * (lg + wp.transpose(lg))
    q = viscous_stress[s]
    viscous_work = wp.ddot(q, dsym)
    dvol = wp.float64(1.0) / rho1 - wp.float64(1.0) / rho0
    rho_mid = wp.float64(0.5) * (rho0 + rho1)
    gm1 = gamma - wp.float64(1.0)
    if staggered != 0:
        # half of the centred increment on top of the conserved e^{n+1/2}
        e1 = (energy[s] - wp.float64(0.25) * pressure[s] * dvol + wp.float64(0.5) * dt * viscous_work / rho_mid) / (
            wp.float64(1.0) + wp.float64(0.25) * gm1 * rho1 * dvol
        )
    else:
        e1 = (energy[s] - wp.float64(0.5) * pressure[s] * dvol + dt * viscous_work / rho_mid) / (
            wp.float64(1.0) + wp.float64(0.5) * gm1 * rho1 * dvol
        )
    store_state(s, wp.max(e1, energy_floor), rho1, gamma, sound_speed_floor, energy, pressure, sound_speed, stress,
                1 - staggered)


@wp.kernel
def ideal_gas_update_gradient_volume(
    clock: wp.array(dtype=wp.float64),
    velocity_gradient: wp.array(dtype=wp.mat33d),
    viscous_stress: wp.array(dtype=wp.mat33d),
    density: wp.array(dtype=wp.float64),
    density_old: wp.array(dtype=wp.float64),
    gamma: wp.float64,
    energy_floor: wp.float64,
    sound_speed_floor: wp.float64,
    staggered: int,
    energy: wp.array(dtype=wp.float64),
    pressure: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=wp.mat33d),
):
    """As :func:`ideal_gas_update` (``staggered`` likewise), with the volume ratio of the step taken from the velocity
    gradient, ``J = det(I + dt L)``, instead of the density ratio (the two are the same when the
    density follows the same ``L``). The energy then does not depend on how the density is
    updated: with ``p = (gamma - 1) rho e`` the work ``p dV`` is ``(gamma - 1) e (J - 1)`` per
    unit mass and the viscous work ``Q : D / rho_mid`` scales out of ``rho``."""
    s = wp.tid()
    dt = clock[1]
    jac = wp.determinant(wp.identity(n=3, dtype=wp.float64) + dt * velocity_gradient[s])
    rho1 = density[s]
    rho0 = density_old[s]
    lg = velocity_gradient[s]
    dsym = wp.float64(0.5) * (lg + wp.transpose(lg))
    q = viscous_stress[s]
    viscous_work = wp.ddot(q, dsym)
    gm1 = gamma - wp.float64(1.0)
    # per unit mass, in units of 1/rho0: dV = (J - 1)/rho0, rho1 dV = (J - 1)/J, rho_mid = rho0 (1 + 1/J)/2;
    # p^n dV with the pressure the force used (stored before this step's hourglass heating)
    half = wp.float64(1.0)
    if staggered != 0:
        half = wp.float64(0.5)
    e1 = (energy[s] - half * wp.float64(0.5) * pressure[s] / rho0 * (jac - wp.float64(1.0))
          + half * dt * viscous_work / (rho0 * wp.float64(0.5) * (wp.float64(1.0) + wp.float64(1.0) / jac))) / (
        wp.float64(1.0) + half * wp.float64(0.5) * gm1 * (jac - wp.float64(1.0)) / jac
    )
    store_state(s, wp.max(e1, energy_floor), rho1, gamma, sound_speed_floor, energy, pressure, sound_speed, stress,
                1 - staggered)
    # Q was computed with rho^n; the next force multiplies it by V^{n+1} = m / rho^{n+1}. Scale it
    # by this step's gradient volume ratio over its density ratio, so that V Q = m h eps (...)
    # J, exactly as when the density follows L: the motion then does not depend on the density
    # field at all (p V = (gamma - 1) m e), only the reported density and pressure do.
    viscous_stress[s] = q * (jac * rho1 / rho0)


@wp.kernel
def ideal_gas_state(
    density: wp.array(dtype=wp.float64),
    energy: wp.array(dtype=wp.float64),
    gamma: wp.float64,
    sound_speed_floor: wp.float64,
    pressure: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=wp.mat33d),
):
    """Pressure, sound speed and stress from density and energy (initialisation)."""
    s = wp.tid()
    store_state(s, energy[s], density[s], gamma, sound_speed_floor, energy, pressure, sound_speed, stress, 1)

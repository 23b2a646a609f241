"""Continuity, spacing and position update of stress particles over one step.

The velocity gradient ``L`` of a step is evaluated on the positions at the start of the
step (``x^n``) with the half-step velocities, and the drift moves every particle by
``dt v^{n+1/2}``. Over the step the local deformation gradient is therefore exactly
``F = I + dt L`` (hoop directions included: ``r^{n+1}/r^n = 1 + dt v_r/r``), and the density
follows the exact volume ratio of that map::

    rho^{n+1} = rho^n / J,   J = det(I + dt L)

In 1D planar geometry this is the exact ratio of the new to the old distance between the
two motion particles that straddle a stress particle whenever ``L`` is their difference
quotient. The time-centred form ``(1 - dt tr/2)/(1 + dt tr/2)`` used before would be right
only for ``L`` evaluated at mid-step positions; with start-of-step positions it
under-compresses a shock by about 3% at CFL 0.5 (planar Noh, 400 particles).

With the compatible energy scheme (``Scene.energy_scheme = "compatible"``) the specific volume
is carried at half steps instead, with the two gradients the energy's stress work takes
(:func:`carried_volume_increment`), and the whole-step density is predicted from it
(:func:`continuity_carried_and_drift`): the density at ``x^n`` alone pairs ``v^{n+1/2}`` with the
start-of-step geometry, while the energy's work is time-centred, so the two drifted apart by
O(dt) at shocks (planar Noh: post-shock density 1.06% low at CFL 0.5; docs/exactness.md).

The particle spacing ``h`` follows the in-plane part of the deformation,
``h^{n+1} = h^n J_dim^(1/dim)`` with ``J_dim`` the determinant of the ``dim x dim`` block
(hoop rates excluded: they do not change the distance to neighbours); it sizes the
neighbour search and the viscosity length.
"""

import warp as wp

from .mirror import MirrorPlanes, entry_code, entry_index, image_position, reflect_vector
from .mls import complete_velocity_gradient, mls_weight, moment_inverse
from .views import Rows, StressSet


@wp.kernel
def stress_lattice_gradient(stress: StressSet, rows: Rows, planes: MirrorPlanes, dim: int, n_hoop: int,
                            gradient: wp.array(dtype=wp.mat33d)):
    """Velocity gradient [1/us] of the stress particles' own motion, fitted over their stress
    neighbours: ``L = sum_j w_j (v_j - v_s) (B d_j)^T``, ``B = (sum_j w_j d_j d_j^T)^-1``,
    hoop rates ``v_r / r`` as in :mod:`.deformation`."""
    s = wp.tid()
    n = wp.min(rows.count[s], rows.neighbors.shape[1])
    ys = stress.positions[s]
    hs = stress.spacing[s]
    vs = stress.velocity[s]
    b = wp.mat33d(0.0)
    for k in range(n):
        entry = rows.neighbors[s, k]
        if entry_index(entry) != s or entry_code(entry) != 0:
            d = image_position(entry, stress.positions, planes) - ys
            b += mls_weight(d, hs) * wp.outer(d, d)
    binv = moment_inverse(b, dim)
    lg = wp.mat33d(0.0)
    for k in range(n):
        entry = rows.neighbors[s, k]
        if entry_index(entry) != s or entry_code(entry) != 0:
            d = image_position(entry, stress.positions, planes) - ys
            vj = reflect_vector(stress.velocity[entry_index(entry)], entry_code(entry))
            lg += mls_weight(d, hs) * wp.outer(vj - vs, binv * d)
    lg = complete_velocity_gradient(lg, vs, ys[0], hs, dim, n_hoop)
    gradient[s] = lg


@wp.func
def spacing_and_drift(s: int, dt: wp.float64, f: wp.mat33d, dim: int, stress: StressSet):
    """Spacing from the in-plane block of ``f`` = I + dt L, drift by dt v."""
    # the in-plane block: unused directions become identity rows and columns
    f_in_plane = wp.identity(n=3, dtype=wp.float64)
    for k in range(3):
        if k < dim:
            for l in range(3):
                if l < dim:
                    f_in_plane[k, l] = f[k, l]
    jac_in_plane = wp.determinant(f_in_plane)
    if jac_in_plane > wp.float64(0.0):
        stress.spacing[s] = stress.spacing[s] * wp.pow(jac_in_plane, wp.float64(1.0) / wp.float64(dim))
    stress.positions[s] = stress.positions[s] + dt * stress.velocity[s]


@wp.func
def advance_stress_particle(s: int, dt: wp.float64, f: wp.mat33d, jac: wp.float64, dim: int, stress: StressSet):
    """rho^{n+1} = rho^n / ``jac`` (a non-positive ``jac`` leaves -rho^n, a fault for the
    guards), spacing from the in-plane block of ``f`` = I + dt L, drift by dt v."""
    rho = stress.density[s]
    stress.density_old[s] = rho
    if jac > wp.float64(0.0):
        stress.density[s] = rho / jac
    else:
        stress.density[s] = -rho
    spacing_and_drift(s, dt, f, dim, stress)


@wp.kernel
def continuity_and_drift(clock: wp.array(dtype=wp.float64), stress: StressSet, dim: int):
    """Updates density [g/cc], spacing [cm] and position [cm]; keeps rho^n in density_old.

    A step that inverts the material (``J <= 0``) leaves a non-positive density behind,
    which the guards report as a fault.
    """
    s = wp.tid()
    dt = clock[1]
    f = wp.identity(n=3, dtype=wp.float64) + dt * stress.velocity_gradient[s]
    advance_stress_particle(s, dt, f, wp.determinant(f), dim, stress)


@wp.kernel
def continuity_lattice_and_drift(clock: wp.array(dtype=wp.float64), stress: StressSet,
                                 lattice_gradient: wp.array(dtype=wp.mat33d), dim: int):
    """As :func:`continuity_and_drift`, with the density following the stress particles' own
    motion, ``rho^{n+1} = rho^n / det(I + dt L_lattice)`` (``Scene.density_update =
    "stress_lattice"``); spacing and position as there."""
    s = wp.tid()
    dt = clock[1]
    f = wp.identity(n=3, dtype=wp.float64) + dt * stress.velocity_gradient[s]
    jac = wp.determinant(wp.identity(n=3, dtype=wp.float64) + dt * lattice_gradient[s])
    advance_stress_particle(s, dt, f, jac, dim, stress)


@wp.kernel
def carried_volume_increment(clock: wp.array(dtype=wp.float64), velocity_gradient: wp.array(dtype=wp.mat33d),
                             stress: StressSet):
    """Half of the step's change of the carried specific volume [cc/g] (compatible energy
    scheme), the companion of :func:`wsph.kernels.deformation.stress_power_heating` with the same
    gradient: ``nu += (dt_kick / 2) tr(L) / rho^n``, once with ``L(v^{n-1/2})`` and once with
    ``L(v^{n+1/2})``, both at ``x^n``, ``dt_kick = (dt + dt_prev)/2``. For an isotropic stress
    ``-p I`` the heating is ``-(dt_kick / 2) p tr(L) / rho^n``, so ``de = -p d(nu)`` holds exactly
    along the carried path (``nu`` and ``e`` both at half steps)."""
    s = wp.tid()
    dt_kick = wp.float64(0.5) * (clock[1] + clock[2])
    rate = wp.trace(velocity_gradient[s])
    stress.carried_volume[s] = stress.carried_volume[s] + wp.float64(0.5) * dt_kick * rate / stress.density[s]


@wp.kernel
def continuity_carried_and_drift(clock: wp.array(dtype=wp.float64), stress: StressSet, dim: int):
    """Compatible energy scheme: the whole-step density the next force and EOS use, predicted
    from the carried half-step volume ``nu^{n+1/2}`` with half of this step's map,
    ``rho^{n+1} = 1 / (nu^{n+1/2} det(I + dt L / 2))`` (``L = L(v^{n+1/2})`` at ``x^n``); the
    carried volume itself is left unchanged, as the EOS leaves the carried energy. Keeps rho^n
    in ``density_old``; spacing and position as :func:`continuity_and_drift`. A non-positive
    predicted volume leaves ``-rho^n`` behind, a fault for the guards."""
    s = wp.tid()
    dt = clock[1]
    lg = stress.velocity_gradient[s]
    half_map = wp.determinant(wp.identity(n=3, dtype=wp.float64) + wp.float64(0.5) * dt * lg)
    nu = stress.carried_volume[s] * half_map
    rho = stress.density[s]
    stress.density_old[s] = rho
    if nu > wp.float64(0.0) and half_map > wp.float64(0.0):
        stress.density[s] = wp.float64(1.0) / nu
    else:
        stress.density[s] = -rho
    spacing_and_drift(s, dt, wp.identity(n=3, dtype=wp.float64) + dt * lg, dim, stress)

"""Hourglass control: a pairwise viscous force between neighbouring motion particles.

Staggered MLS has no zeroth-order free mode, but higher-order patterns of the motion
particles' velocity can still be invisible to the stress particles' linear fits (an
"hourglass" mode: the fit sees no strain, so no stress resists it). The force acts only on
the part of the relative velocity of a pair that the local linear field does not explain::

    delta_ab = (v_b - v_a) - (L_a + L_b)/2 (x_b - x_a)

with ``L_a`` the velocity gradient at motion particle ``a`` (the 1/r^3-weighted mean of the
gradients of the stress particles that use ``a``; exact for any linear field). For a linear
velocity field, rigid rotation and uniform strain included, ``delta_ab = 0`` and the force
vanishes. The pair force is

    F_ab = C mu_ab u_ab / h_ab * delta_ab / n_ab,    F_ba = -F_ab

(``mu_ab = 2 m_a m_b / (m_a + m_b)`` [g], ``h_ab`` mean spacing, ``n_ab`` mean number of pair
neighbours), so momentum is conserved pair by pair and, with time step ``~ h / c``, about a
fraction ``C`` of the hourglass velocity is damped per step. The velocity scale is
``u_ab = c_ab + |delta_perp| + max(delta_par, 0)`` with ``c_ab`` the mean sound speed and
``delta`` split along the pair's line (``par > 0``: opening) and across it: across a shock
``delta`` is the velocity jump, which closes the pair, and counting it (the earlier form
``u_ab = c_ab + |delta_ab|``, ``HourglassControl.quadratic``) adds a second shock viscosity;
counting nothing beyond ``c`` leaves cold gas (``c = 0``) without control and lets a planar
shock disorder the lattice.

The kinetic energy the force removes is put back as heat, so total energy is kept: motion
particle ``a`` dissipates ``P_a = -F_a . v_a`` (the pair sum of ``P_a`` is the exact power
of all pair forces), and ``P_a`` is shared among the stress particles that use ``a`` in
proportion to their weights ``w_sa / sum_s' w_s'a`` (a partition of unity over ``a``'s
owners, so nothing is lost or created in the hand-over).
"""

import warp as wp

from .mirror import MirrorPlanes, entry_code, entry_index, reflect_point, reflect_tensor, reflect_vector
from .mls import mls_weight
from .views import Csr, HourglassState, MotionSet, Rows, StressSet


@wp.kernel
def motion_velocity_gradient(motion: MotionSet, owners: Csr, stress: StressSet, planes: MirrorPlanes,
                             hourglass: HourglassState):
    """L [1/us], sound speed [cm/us] and spacing [cm] at motion particles, averaged (1/r^3
    weights) over the stress particles whose lists contain the motion particle."""
    a = wp.tid()
    xa = motion.positions[a]
    wsum = wp.float64(0.0)
    lg = wp.mat33d(0.0)
    c = wp.float64(0.0)
    h = wp.float64(0.0)
    for idx in range(owners.offsets[a], owners.offsets[a + 1]):
        s = entry_index(owners.values[idx])
        code = entry_code(owners.values[idx])
        w = mls_weight(reflect_point(xa, code, planes) - stress.positions[s], stress.spacing[s])
        wsum += w
        lg += w * reflect_tensor(stress.velocity_gradient[s], code)
        c += w * stress.sound_speed[s]
        h += w * stress.spacing[s]
    hourglass.owner_weight[a] = wsum
    if wsum > wp.float64(0.0):
        hourglass.velocity_gradient[a] = lg / wsum
        hourglass.sound_speed[a] = c / wsum
        motion.spacing[a] = h / wsum


@wp.func
def velocity_scale(c: wp.float64, delta: wp.vec3d, d: wp.vec3d, quadratic: wp.float64):
    """Velocity scale [cm/us] of the pair force: ``c + |delta|`` (``quadratic`` = 1), or ``c``
    plus the part of ``delta`` that is not the pair closing along its own line (``quadratic`` =
    0): across a shock the unexplained velocity is the jump, which closes the pair."""
    if quadratic > wp.float64(0.0):
        return c + wp.length(delta)
    dist = wp.length(d)
    if dist <= wp.float64(0.0):
        return c + wp.length(delta)
    along = wp.dot(delta, d) / dist
    transverse = wp.length(delta - (along / dist) * d)
    return c + transverse + wp.max(along, wp.float64(0.0))


@wp.kernel
def hourglass_acceleration(motion: MotionSet, hourglass: HourglassState, pairs: Rows, planes: MirrorPlanes,
                           coefficient: wp.float64, quadratic: wp.float64, dim: int):
    """Adds the hourglass acceleration [cm/us^2] of each motion particle (gather over its pairs)
    and stores its dissipated power ``-F_a . v_a`` [Mbar cc/us]."""
    a = wp.tid()
    n = wp.min(pairs.count[a], pairs.neighbors.shape[1])
    xa = motion.positions[a]
    va = motion.velocity[a]
    la = hourglass.velocity_gradient[a]
    ma = motion.mass[a]
    na = wp.float64(wp.max(n - 1, 1))
    force = wp.vec3d(0.0, 0.0, 0.0)
    for k in range(n):
        b = entry_index(pairs.neighbors[a, k])
        code = entry_code(pairs.neighbors[a, k])
        if b != a or code != 0:
            # the partner may be a mirror image (of another particle or of a itself)
            d = reflect_point(motion.positions[b], code, planes) - xa
            vb = reflect_vector(motion.velocity[b], code)
            lb = reflect_tensor(hourglass.velocity_gradient[b], code)
            delta = vb - va - wp.float64(0.5) * ((la + lb) * d)
            for i in range(3):
                if i >= dim:
                    delta[i] = wp.float64(0.0)
            mb = motion.mass[b]
            mu = wp.float64(2.0) * ma * mb / (ma + mb)
            c = wp.float64(0.5) * (hourglass.sound_speed[a] + hourglass.sound_speed[b])
            h = wp.float64(0.5) * (motion.spacing[a] + motion.spacing[b])
            nb = wp.float64(wp.max(wp.min(pairs.count[b], pairs.neighbors.shape[1]) - 1, 1))
            n_ab = wp.float64(0.5) * (na + nb)
            force += coefficient * mu * velocity_scale(c, delta, d, quadratic) / (h * n_ab) * delta
    motion.acceleration[a] = motion.acceleration[a] + force / ma
    hourglass.dissipation[a] = -wp.dot(force, va)


@wp.kernel
def hourglass_heating(clock: wp.array(dtype=wp.float64), stress: StressSet, rows: Rows, motion: MotionSet,
                      planes: MirrorPlanes, hourglass: HourglassState):
    """Specific internal energy [Mbar cc/g] += the stress particle's share of the hourglass
    dissipation of its motion neighbours over the kick interval ``(dt + dt_prev)/2``."""
    s = wp.tid()
    n = wp.min(rows.count[s], rows.neighbors.shape[1])
    ys = stress.positions[s]
    hs = stress.spacing[s]
    power = wp.float64(0.0)
    for k in range(n):
        entry = rows.neighbors[s, k]
        a = entry_index(entry)
        w = mls_weight(reflect_point(motion.positions[a], entry_code(entry), planes) - ys, hs)
        wa = hourglass.owner_weight[a]
        if wa > wp.float64(0.0):
            power += hourglass.dissipation[a] * w / wa
    dt_kick = wp.float64(0.5) * (clock[1] + clock[2])
    stress.energy[s] = stress.energy[s] + dt_kick * power / stress.mass[s]

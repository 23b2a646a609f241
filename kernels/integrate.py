"""Leapfrog for motion particles: velocities live at half steps, positions at whole steps.

With a variable step the kick spans the two half steps around ``t^n``::

    v^{n+1/2} = v^{n-1/2} + (dt^{n-1/2} + dt^{n+1/2})/2 a^n,   x^{n+1} = x^n + dt^{n+1/2} v^{n+1/2}

On the first step ``dt^{n-1/2} = 0``, so the kick is the half step that starts leapfrog.
"""

import warp as wp

from .constraints import impose_prescribed
from .mirror import MirrorPlanes
from .views import HourglassState, MotionSet


@wp.kernel
def kick(clock: wp.array(dtype=wp.float64), motion: MotionSet, dim: int, force_work: wp.array(dtype=wp.float64),
         constraint_work: wp.array(dtype=wp.float64)):
    """v += dt_avg a [cm/us]; prescribed components (``fixed_mask`` bit k) are imposed.

    Energy budget [Mbar cc], cumulative per particle: ``force_work += dt_avg F . (v_old + v_new)/2``
    (the work of the forces with the time-centred velocity) and ``constraint_work`` += the rest
    of the kinetic-energy change, the work of the prescribed velocity (0 for a free particle)."""
    a = wp.tid()
    dt_avg = wp.float64(0.5) * (clock[1] + clock[2])
    v_old = motion.velocity[a]
    v = impose_prescribed(v_old + dt_avg * motion.acceleration[a], motion.fixed_mask[a], motion.fixed_velocity[a], dim)
    m = motion.mass[a]
    work = dt_avg * m * wp.dot(motion.acceleration[a], wp.float64(0.5) * (v_old + v))
    force_work[a] = force_work[a] + work
    constraint_work[a] = constraint_work[a] + (wp.float64(0.5) * m * (wp.dot(v, v) - wp.dot(v_old, v_old)) - work)
    motion.velocity[a] = v


@wp.kernel
def drift(clock: wp.array(dtype=wp.float64), planes: MirrorPlanes, motion: MotionSet):
    """x += dt v [cm]; a motion particle that would cross a reflecting plane is reflected
    specularly (position mirrored back, normal velocity reversed: a rigid frictionless wall
    keeps its kinetic energy). The mirror-image stencil normally stops particles well before
    the plane; this only catches the violent first steps of a cold gas hitting a wall."""
    a = wp.tid()
    x = motion.positions[a] + clock[1] * motion.velocity[a]
    v = motion.velocity[a]
    for k in range(3):
        if (planes.flags >> (2 * k)) & 1 == 1 and x[k] < planes.lo[k]:
            x[k] = wp.float64(2.0) * planes.lo[k] - x[k]
            v[k] = -v[k]
        if (planes.flags >> (2 * k + 1)) & 1 == 1 and x[k] > planes.hi[k]:
            x[k] = wp.float64(2.0) * planes.hi[k] - x[k]
            v[k] = -v[k]
    motion.positions[a] = x
    motion.velocity[a] = v


@wp.kernel
def centred_dissipation(hourglass: HourglassState, motion: MotionSet):
    """Hourglass power [Mbar cc/us] with the kick's time-centred velocity (compatible energy
    scheme): ``dissipation`` holds ``-F . v^{n-1/2}`` from the hourglass sweep; after the kick it
    becomes ``-F . (v^{n-1/2} + v^{n+1/2})/2``, with ``F = m (a - a_before)`` the hourglass part of
    the acceleration, so the heat equals the kinetic energy the force removed."""
    a = wp.tid()
    force = motion.mass[a] * (motion.acceleration[a] - hourglass.acceleration_before[a])
    hourglass.dissipation[a] = wp.float64(0.5) * hourglass.dissipation[a] \
        - wp.float64(0.5) * wp.dot(force, motion.velocity[a])

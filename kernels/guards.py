"""Per-step health checks, recorded on the device and read by the host at its cadence.

Fault record (``fault``, int32): 0 any fault, 1 first faulty stress particle, 2 first faulty
motion particle, 3 step at which a fault was first seen, 4 non-finite value,
5 non-positive density, 6 time-step collapse (set by the time-step kernel),
7 particle outside the neighbour-search domain. ``fault_time[0]`` is the time of step 3.

Once ``fault[0]`` is set, the steps a captured graph still replays before the host looks
must do nothing that could index out of bounds: every kernel that turns positions into cell
keys or list slots (cell grid, neighbour list builds and refreshes, contact search) returns at
once when :func:`halted` (the clock is frozen to dt = 0 as well, so nothing else moves).
Only faulty particles touch the record, so the atomics are off the hot path; a minimum is
order-independent, so the record is deterministic.
"""

import warp as wp

from .views import MotionSet, RunState, StressSet

NO_INDEX = 2147483647


@wp.func
def halted(fault: wp.array(dtype=wp.int32)) -> bool:
    """True once any guard has tripped (``fault[0]``): later kernels of the replayed steps skip."""
    return fault[0] != 0


@wp.func
def finite3(v: wp.vec3d) -> bool:
    return wp.isfinite(v[0]) and wp.isfinite(v[1]) and wp.isfinite(v[2])


@wp.func
def inside(p: wp.vec3d, lo: wp.vec3d, hi: wp.vec3d) -> bool:
    return p[0] >= lo[0] and p[1] >= lo[1] and p[2] >= lo[2] and p[0] <= hi[0] and p[1] <= hi[1] and p[2] <= hi[2]


@wp.func
def record(fault: wp.array(dtype=wp.int32), fault_time: wp.array(dtype=wp.float64), slot: int,
           index: int, reason: int, step: int, t: wp.float64):
    fault[0] = 1
    wp.atomic_min(fault, slot, index)
    fault[reason] = 1
    old = wp.atomic_min(fault, 3, step)
    if old > step:
        fault_time[0] = t


@wp.kernel
def check_stress_particles(run: RunState, stress: StressSet, domain_lo: wp.vec3d, domain_hi: wp.vec3d):
    s = wp.tid()
    step = run.steps[0]
    if run.fault[3] < step:
        return  # the record names the first faulty step's particles (later steps only spread it)
    p = stress.positions[s]
    rho = stress.density[s]
    t = run.clock[0]
    if not (finite3(p) and wp.isfinite(rho) and wp.isfinite(stress.energy[s]) and wp.isfinite(stress.pressure[s])):
        record(run.fault, run.fault_time, 1, s, 4, step, t)
    elif rho <= wp.float64(0.0):
        record(run.fault, run.fault_time, 1, s, 5, step, t)
    elif not inside(p, domain_lo, domain_hi):
        record(run.fault, run.fault_time, 1, s, 7, step, t)


@wp.kernel
def check_motion_particles(run: RunState, motion: MotionSet, domain_lo: wp.vec3d, domain_hi: wp.vec3d):
    a = wp.tid()
    step = run.steps[0]
    if run.fault[3] < step:
        return
    p = motion.positions[a]
    t = run.clock[0]
    if not (finite3(p) and finite3(motion.velocity[a])):
        record(run.fault, run.fault_time, 2, a, 4, step, t)
    elif not inside(p, domain_lo, domain_hi):
        record(run.fault, run.fault_time, 2, a, 7, step, t)

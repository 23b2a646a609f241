"""Time step chosen on the device, so a whole step can be captured and replayed.

``dt = C_cfl * min_s h_s / (c_s + |v_s| + viscous term)`` over stress particles, with the
viscous term ``2 (C1 c + C2 h |rate|)`` where the particle is being compressed (the explicit
stability limit of the von Neumann-Richtmyer terms, which act like a diffusion of strength
``(C1 c + C2 du) h``), and ``dt <= max_volume_change / |tr D|`` (a bounded relative volume
change per step). Over motion particles, ``dt <= C_a sqrt(h_a / |a_a|)`` (free components of
the acceleration ``a_a`` of the last force evaluation; on the first step the force of the
initial state): a particle's displacement by its acceleration within a step stays below
``C_a^2 / 2`` of its spacing. The signal-speed limit does not see a force that has not moved
anything yet: at a density jump of 1000 (the LeBlanc tube) the light particle next to the
jump is pushed by the full pressure of the heavy side, and the CFL step of the initial state
would move it 75 spacings in its first step. The minimum is a two-pass reduction (strided
partial minima over at most ``TimeStep.max_partials`` threads, then one thread), which needs
no atomics and is deterministic.

Clock layout (``clock``, float64, on the device):
    0 time t [us], 1 dt of the current step [us], 2 dt of the previous step [us],
    3 end time [us], 4 first dt of the run [us] (reference for the collapse guard)
"""

import warp as wp

from .views import MlsFit, MotionSet, RunState, StressSet

TIME = 0
DT = 1
DT_PREVIOUS = 2
T_END = 3
DT_REFERENCE = 4
CLOCK_SIZE = 5


@wp.kernel
def stable_step_partial(fit: MlsFit, stress: StressSet, dim: int, cfl: wp.float64, c_linear: wp.float64,
                        c_quadratic: wp.float64, max_volume_change: wp.float64, partial: wp.array(dtype=wp.float64)):
    """partial[k] = smallest stable dt [us] over particles k, k + P, k + 2P, ... (P =
    ``partial.shape[0]`` threads): neighbouring threads read neighbouring particles, so the
    loads of a GPU warp are coalesced; the minimum does not depend on the order."""
    k = wp.tid()
    n = fit.min_spacing.shape[0]
    stride = partial.shape[0]
    best = wp.float64(1.0e300)
    for s in range(k, n, stride):
        h = fit.min_spacing[s]
        c = stress.sound_speed[s]
        lg = stress.velocity_gradient[s]
        rate = wp.float64(0.0)
        for i in range(3):
            if i < dim:
                rate = wp.min(rate, lg[i, i])
        signal = c + wp.length(stress.velocity[s])
        if rate < wp.float64(0.0):
            signal += wp.float64(2.0) * (c_linear * c + c_quadratic * h * (-rate))
        signal = wp.max(signal, wp.float64(1.0e-30))
        best = wp.min(best, cfl * h / signal)
        # a step may change a particle's volume by at most this fraction (keeps the
        # time-centred continuity update far from its dt |tr D| < 2 limit)
        tr = wp.abs(lg[0, 0] + lg[1, 1] + lg[2, 2])
        if tr > wp.float64(0.0):
            best = wp.min(best, max_volume_change / tr)
    partial[k] = best


@wp.kernel
def acceleration_step_partial(motion: MotionSet, dim: int, coefficient: wp.float64,
                              partial: wp.array(dtype=wp.float64)):
    """partial[k] = smallest ``coefficient * sqrt(h / |a|)`` [us] over motion particles k, k + P,
    ... (``spacing`` h [cm], ``acceleration`` a [cm/us^2]; prescribed components (bit k of
    ``fixed_mask``) and unused axes do not count). 1e300 where no particle accelerates."""
    k = wp.tid()
    n = motion.spacing.shape[0]
    stride = partial.shape[0]
    best = wp.float64(1.0e300)
    for a in range(k, n, stride):
        acc = motion.acceleration[a]
        mask = motion.fixed_mask[a]
        square = wp.float64(0.0)
        for i in range(3):
            if i < dim and (mask >> i) & 1 == 0:
                square += acc[i] * acc[i]
        if square > wp.float64(0.0):
            best = wp.min(best, coefficient * wp.sqrt(motion.spacing[a] / wp.sqrt(square)))
    partial[k] = best


@wp.kernel
def choose_step(partial: wp.array(dtype=wp.float64), partial_motion: wp.array(dtype=wp.float64), fixed_dt: wp.float64,
                growth: wp.float64, dt_max: wp.float64, collapse_fraction: wp.float64, run: RunState):
    """One thread: reduce the partial minima (``partial`` of the stress particles' signal
    speeds, ``partial_motion`` of the motion particles' accelerations) and advance the clock's
    dt slots.

    dt is limited to ``growth`` times the previous step and clamped so the run lands exactly
    on the end time; after the end, or once a fault is flagged, dt is 0 and every further
    replayed step is a no-op; the same while a neighbour list has overflowed (the host then
    grows it and redoes the steps since the last good state). A dt below ``collapse_fraction`` of the first step flags a
    time-step collapse (fault slot 6), with the step count and time in slot 3 and
    ``fault_time`` as the guards record theirs.

    ``fixed_dt > 0`` replaces the adaptive choice (partial minima, ``dt_max`` and the growth
    limit) by that constant [us]; the end-time clamp and the freezes still apply.
    """
    previous = run.clock[DT]
    dt = dt_max
    if fixed_dt > wp.float64(0.0):
        dt = fixed_dt
    else:
        for k in range(partial.shape[0]):
            dt = wp.min(dt, partial[k])
        for k in range(partial_motion.shape[0]):
            dt = wp.min(dt, partial_motion[k])
        if previous > wp.float64(0.0):
            dt = wp.min(dt, growth * previous)
    if run.clock[DT_REFERENCE] <= wp.float64(0.0):
        run.clock[DT_REFERENCE] = dt
    remaining = run.clock[T_END] - run.clock[TIME]
    if dt < collapse_fraction * run.clock[DT_REFERENCE] and dt < remaining:
        run.fault[0] = 1
        run.fault[6] = 1
        if run.fault[3] > run.steps[0]:
            run.fault[3] = run.steps[0]
            run.fault_time[0] = run.clock[TIME]
    if dt >= remaining:
        dt = wp.max(remaining, wp.float64(0.0))
    if run.fault[0] != 0:
        dt = wp.float64(0.0)
    for k in range(run.overflow.shape[0]):
        if run.overflow[k] != 0:
            dt = wp.float64(0.0)
    run.clock[DT_PREVIOUS] = previous
    run.clock[DT] = dt


@wp.kernel
def advance_clock(clock: wp.array(dtype=wp.float64), steps: wp.array(dtype=wp.int32)):
    """t += dt; the step counter counts only steps that moved time."""
    dt = clock[DT]
    if dt > wp.float64(0.0):
        clock[TIME] = clock[TIME] + dt
        steps[0] = steps[0] + 1

"""Launcher of :mod:`wsph.kernels.guards`: the fault checks at the end of a step, then the clock."""

from __future__ import annotations

import warp as wp

from ..kernels.views import MotionSet, StressSet, run_view, view
from .base import Stage


class Guards(Stage):
    """Non-finite values, non-positive density, particles leaving the domain; then t += dt."""

    name = "guards"
    reads = ("run.clock", "run.steps", "run.fault", "stress.positions", "stress.density", "stress.energy",
             "stress.pressure", "motion.positions", "motion.velocity")
    writes = ("run.fault", "run.fault_time", "run.clock", "run.steps")

    def __init__(self, ctx):
        from ..kernels import guards as k
        from ..kernels import timestep as t

        self.k = k
        self.t = t
        self.kernels = (k.check_stress_particles, k.check_motion_particles, t.advance_clock)
        self.ctx = ctx
        lo, hi = ctx.domain
        self.lo = wp.vec3d(*lo)
        self.hi = wp.vec3d(*hi)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        run = run_view(self, ctx)
        wp.launch(self.k.check_stress_particles, dim=s.count, device=ctx.device,
                  inputs=[run, view(s, StressSet), self.lo, self.hi])
        wp.launch(self.k.check_motion_particles, dim=m.count, device=ctx.device,
                  inputs=[run, view(m, MotionSet), self.lo, self.hi])
        wp.launch(self.t.advance_clock, dim=1, device=ctx.device, inputs=[ctx.clock, ctx.steps])

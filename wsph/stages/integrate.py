"""Launchers of :mod:`wsph.kernels.integrate`: kick, drift and the compatible hourglass heat."""

from __future__ import annotations

import warp as wp

from ..kernels.views import HourglassState, MotionSet, StressSet, rows_view, view
from .base import Stage


class Kick(Stage):
    """Half-step velocities of motion particles, with prescribed components imposed."""

    name = "kick"
    reads = ("run.clock", "motion.acceleration", "motion.fixed_mask", "motion.fixed_velocity", "motion.mass",
             "motion.velocity", "budget.force_work", "budget.constraint_work")
    writes = ("motion.velocity", "budget.force_work", "budget.constraint_work")

    def __init__(self, ctx):
        from ..kernels import integrate as k

        self.k = k
        self.kernels = (k.kick,)
        self.ctx = ctx

    def launch(self):
        ctx, m = self.ctx, self.ctx.motion
        wp.launch(self.k.kick, dim=m.count, device=ctx.device,
                  inputs=[ctx.clock, view(m, MotionSet), ctx.scene.dim, ctx.budget.force_work,
                          ctx.budget.constraint_work])


class HourglassHeating(Stage):
    """Compatible energy scheme: the hourglass heat with the kick's time-centred velocity, after
    the kick (:func:`wsph.kernels.integrate.centred_dissipation`, then the hourglass module's
    hand-over to the stress particles), so it equals the kinetic energy the force removed."""

    name = "hourglass heat"

    def __init__(self, ctx, hourglass):
        from ..kernels import integrate as k

        self.k = k
        self.kernels = (k.centred_dissipation, hourglass.k.hourglass_heating)
        self.ctx, self.hourglass = ctx, hourglass
        self.reads = ("hourglass.acceleration_before", "hourglass.dissipation", "hourglass.owner_weight",
                      hourglass.stress_lists.relation, "motion.acceleration", "motion.mass", "motion.velocity",
                      "motion.positions", "stress.positions", "stress.spacing", "stress.mass", "stress.energy",
                      "run.clock", "run.planes")
        self.writes = ("hourglass.dissipation", "stress.energy")

    def launch(self):
        ctx, m, s, hg = self.ctx, self.ctx.motion, self.ctx.stress, self.hourglass
        motion, state = view(m, MotionSet), view(hg, HourglassState)
        wp.launch(self.k.centred_dissipation, dim=m.count, device=ctx.device, inputs=[state, motion])
        wp.launch(hg.k.hourglass_heating, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, view(s, StressSet), rows_view(hg.stress_lists), motion, ctx.planes, state])


class Drift(Stage):
    """Positions of the motion particles at the next whole step (reflected at the mirror planes)."""

    name = "drift"
    reads = ("run.clock", "run.planes", "motion.velocity", "motion.positions")
    writes = ("motion.positions", "motion.velocity")

    def __init__(self, ctx):
        from ..kernels import integrate as k

        self.k = k
        self.kernels = (k.drift,)
        self.ctx = ctx

    def launch(self):
        ctx, m = self.ctx, self.ctx.motion
        wp.launch(self.k.drift, dim=m.count, device=ctx.device, inputs=[ctx.clock, ctx.planes, view(m, MotionSet)])

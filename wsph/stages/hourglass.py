"""Launcher of :mod:`wsph.kernels.hourglass`: the pairwise hourglass force."""

from __future__ import annotations

from typing import TYPE_CHECKING

import warp as wp

from ..kernels.views import HourglassState, MotionSet, StressSet, csr_view, rows_view, view
from .base import Stage

if TYPE_CHECKING:  # annotations only (a runtime import would be circular)
    from .neighbors import NeighborSearch, TransposeLists


class PairQuery:
    """The motion particles seen as queries of the hourglass pair search (own radius scale)."""

    #: the radius scale is this object's own constant, not the motion set's field
    own_radius_scale = True

    def __init__(self, motion, radius_scale: float, device):
        self.motion = motion
        self.count = motion.count
        self.radius_scale = wp.full(motion.count, radius_scale, dtype=wp.float64, device=device)

    def __getattr__(self, name):
        return getattr(self.motion, name)


class Hourglass(Stage):
    """Velocity gradient at motion particles and the pairwise hourglass force (adds to a)."""

    name = "hourglass"

    def __init__(self, ctx, transpose: TransposeLists, pairs: NeighborSearch, stress_lists: NeighborSearch):
        from ..kernels import hourglass as k

        self.k = k
        self.kernels = (k.motion_velocity_gradient, k.hourglass_acceleration, k.hourglass_heating)
        self.ctx = ctx
        self.transpose = transpose
        self.pairs = pairs
        self.stress_lists = stress_lists
        n = ctx.motion.count
        self.velocity_gradient = wp.zeros(n, dtype=wp.mat33d, device=ctx.device)
        self.sound_speed = wp.zeros(n, dtype=wp.float64, device=ctx.device)
        self.owner_weight = wp.zeros(n, dtype=wp.float64, device=ctx.device)
        self.dissipation = wp.zeros(n, dtype=wp.float64, device=ctx.device)
        # compatible energy scheme: the heat is taken after the kick (HourglassHeating)
        self.acceleration_before = wp.zeros(n, dtype=wp.vec3d, device=ctx.device) if ctx.staggered_energy else None
        self.reads = ("lists.transpose", pairs.relation, "stress.positions", "stress.spacing",
                      "stress.velocity_gradient", "stress.sound_speed", "motion.positions", "motion.velocity",
                      "motion.mass", "motion.acceleration", "run.planes")
        self.writes = ("hourglass.velocity_gradient", "hourglass.sound_speed", "hourglass.owner_weight",
                       "hourglass.dissipation", "motion.spacing", "motion.acceleration")
        if self.acceleration_before is not None:
            self.writes += ("hourglass.acceleration_before",)
        else:  # the heat goes to the stress particles here
            self.reads += (stress_lists.relation, "run.clock", "stress.mass", "stress.energy")
            self.writes += ("stress.energy",)

    def fields(self) -> dict:
        out = {f"hourglass.{f}": getattr(self, f) for f in ("velocity_gradient", "sound_speed", "owner_weight",
                                                           "dissipation")}
        if self.acceleration_before is not None:
            out["hourglass.acceleration_before"] = self.acceleration_before
        return out

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        motion, stress, state = view(m, MotionSet), view(s, StressSet), view(self, HourglassState)
        wp.launch(self.k.motion_velocity_gradient, dim=m.count, device=ctx.device,
                  inputs=[motion, csr_view(self.transpose), stress, ctx.planes, state])
        if self.acceleration_before is not None:
            wp.copy(self.acceleration_before, m.acceleration)
        wp.launch(self.k.hourglass_acceleration, dim=m.count, device=ctx.device,
                  inputs=[motion, state, rows_view(self.pairs), ctx.planes, float(ctx.scene.hourglass.coefficient),
                          1.0 if ctx.scene.hourglass.quadratic else 0.0, ctx.scene.dim])
        if self.acceleration_before is not None:
            return
        # the removed kinetic energy becomes heat of the stress particles (before their EOS update)
        wp.launch(self.k.hourglass_heating, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, stress, rows_view(self.stress_lists), motion, ctx.planes, state])

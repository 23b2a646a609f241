"""Launcher of :mod:`wsph.kernels.viscosity`: the 1D scalar artificial viscosity."""

from __future__ import annotations

import warp as wp

from ..kernels.views import StressSet, view
from .base import Stage


class ScalarViscosityStage(Stage):
    """1D scalar von Neumann-Richtmyer viscous stress from the velocity gradient."""

    name = "viscosity"
    reads = ("stress.velocity_gradient", "stress.density", "stress.sound_speed", "stress.spacing")
    writes = ("stress.viscous_stress",)

    def __init__(self, ctx):
        from ..kernels import viscosity as k

        self.k = k
        self.kernels = (k.scalar_viscosity,)
        self.ctx = ctx

    def launch(self):
        ctx, s, v = self.ctx, self.ctx.stress, self.ctx.scene.viscosity
        wp.launch(self.k.scalar_viscosity, dim=s.count, device=ctx.device,
                  inputs=[view(s, StressSet), float(v.c_linear), float(v.c_quadratic), float(v.hoop_factor)])

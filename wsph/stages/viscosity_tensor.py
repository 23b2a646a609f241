"""Launcher of :mod:`wsph.kernels.viscosity_tensor`: the tensor artificial viscosity."""

from __future__ import annotations

import warp as wp

from ..kernels.views import StressSet, view
from .base import Stage


class TensorViscosityStage(Stage):
    """Tensor von Neumann-Richtmyer viscosity (principal directions of D)."""

    name = "viscosity (tensor)"
    reads = ("stress.velocity_gradient", "stress.density", "stress.sound_speed", "stress.spacing")
    writes = ("stress.viscous_stress",)

    def __init__(self, ctx):
        from ..kernels import viscosity_tensor as k

        self.k = k
        self.ctx = ctx
        self.shock_normal = ctx.scene.viscosity.transverse_factor is not None
        self.kernels = (k.shock_normal_viscosity,) if self.shock_normal else (k.tensor_viscosity,)

    def launch(self):
        ctx, s, v = self.ctx, self.ctx.stress, self.ctx.scene.viscosity
        if self.shock_normal:
            wp.launch(self.k.shock_normal_viscosity, dim=s.count, device=ctx.device,
                      inputs=[view(s, StressSet), float(v.c_linear), float(v.c_quadratic), float(v.transverse_factor),
                              ctx.scene.dim + ctx.scene.n_hoop])
        else:
            wp.launch(self.k.tensor_viscosity, dim=s.count, device=ctx.device,
                      inputs=[view(s, StressSet), float(v.c_linear), float(v.c_quadratic)])

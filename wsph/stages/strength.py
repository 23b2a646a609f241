"""Launcher of :mod:`wsph.kernels.strength`: the deviatoric stress of a body with strength."""

from __future__ import annotations

import warp as wp

from .base import Stage


def bind_material_stage(stage, ctx, body: int, label: str):
    """Sets what every material stage of one body has: ``ctx``, ``body``, ``name``
    (``label[body name]``), ``material`` (the body's :class:`wsph.kernels.views.MaterialState`: each
    body may have its own material) and ``n``, its number of stress particles."""
    from ..kernels.views import material_view

    stage.ctx = ctx
    stage.body = body
    stage.name = f"{label}[{ctx.scene.bodies[body].name}]"
    stage.material = material_view(ctx.stress, body)
    a, b = ctx.stress.ranges[body]
    stage.n = b - a


class StrengthStage(Stage):
    """Deviatoric stress of one body: Jaumann-rate elasticity, radial return, flow stress.

    Runs after continuity (it needs rho^{n+1}) and before the body's EOS stage, which adds
    the deviatoric work it leaves in ``deviatoric_work`` and assembles ``-p I + S``.
    """

    def __init__(self, ctx, body: int):
        from ..kernels import strength as k

        self.k = k
        self.kernels = (k.strength_update,)
        bind_material_stage(self, ctx, body, "strength")
        model = ctx.scene.bodies[body].material.strength
        # the kernel's A, B, n, C, m, T_room, T_melt, rate0, beta/c_v, H of the model (wsph.materials)
        self.params = list(model.kernel_parameters())
        self.params = [float(model.shear_modulus)] + [float(p) for p in self.params]
        self.model = k.flow_model(self.params[0], self.params[1:])
        self.reads = ("run.clock", "stress.velocity_gradient", "stress.density", "stress.density_old",
                      "stress.deviatoric_stress", "stress.plastic_strain", "stress.plastic_work")
        self.writes = ("stress.deviatoric_stress", "stress.plastic_strain", "stress.plastic_work",
                       "stress.deviatoric_work")

    def initialise(self):
        pass  # S, eps_p and W_p start at zero (allocated so)

    def launch(self):
        wp.launch(self.k.strength_update, dim=self.n, device=self.ctx.device,
                  inputs=[self.ctx.clock, self.material, self.model])

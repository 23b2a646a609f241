"""Launcher of :mod:`wsph.kernels.viscosity_solid`: the switched tensor viscosity."""

from __future__ import annotations

import warp as wp

from ..kernels.views import StressSet, view
from .base import Stage


class SwitchedTensorViscosityStage(Stage):
    """Tensor viscosity with a compression switch (:class:`wsph.scene.SwitchedTensorViscosity`)."""

    name = "viscosity (switched tensor)"

    def __init__(self, ctx, contact=None):
        from ..kernels import viscosity_solid as k

        self.k = k
        self.kernels = (k.switched_tensor_viscosity,)
        self.ctx = ctx
        n, d = ctx.stress.count, ctx.device
        # this step's contact state (the contact stage runs before): zero without contact
        self.contact_normal = contact.normal if contact is not None else wp.zeros(n, dtype=wp.vec3d, device=d)
        self.contact_tangent = contact.tangent if contact is not None else wp.zeros(n, dtype=wp.vec3d, device=d)
        self.reads = ("stress.velocity_gradient", "stress.density", "stress.sound_speed", "stress.spacing",
                      "stress.free_surface") + (("contact.normal", "contact.tangent") if contact is not None else ())
        self.writes = ("stress.viscous_stress",)

    def launch(self):
        ctx, s, v = self.ctx, self.ctx.stress, self.ctx.scene.viscosity
        wp.launch(self.k.switched_tensor_viscosity, dim=s.count, device=ctx.device,
                  inputs=[view(s, StressSet), float(v.c_linear), float(v.c_quadratic), int(bool(v.switch_linear)),
                          int(bool(v.switch_quadratic)), float(v.floor), self.contact_normal, self.contact_tangent,
                          float(v.floor if v.surface_floor is None else v.surface_floor)])

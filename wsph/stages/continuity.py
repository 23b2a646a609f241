"""Launcher of :mod:`wsph.kernels.continuity`: density, spacing and position of the stress particles."""

from __future__ import annotations

import warp as wp

from ..kernels.views import StressSet, rows_view, view
from .base import Stage


class Continuity(Stage):
    """Density, spacing and position of stress particles."""

    name = "continuity"

    def __init__(self, ctx, lattice=None):
        from ..kernels import continuity as k

        self.k = k
        self.kernels = (k.continuity_and_drift,)
        self.ctx = ctx
        #: stress->stress lists when the density follows the stress particles' own motion
        self.lattice = lattice
        if self.lattice is not None:
            self.kernels = (k.stress_lattice_gradient, k.continuity_lattice_and_drift)
            self.lattice_gradient = wp.zeros(ctx.stress.count, dtype=wp.mat33d, device=ctx.device)
        from ..state import carries_volume

        #: compatible energy scheme: the density is predicted from the carried half-step volume
        self.carried = carries_volume(ctx.scene)
        if self.carried:
            self.kernels = (k.continuity_carried_and_drift,)
        self.reads = ("run.clock", "stress.velocity", "stress.velocity_gradient", "stress.density", "stress.spacing",
                      "stress.positions")
        if self.lattice is not None:
            self.reads += (self.lattice.relation, "run.planes")
        elif self.carried:
            self.reads += ("stress.carried_volume",)
        self.writes = ("stress.density", "stress.density_old", "stress.spacing", "stress.positions")

    def launch(self):
        ctx, s = self.ctx, self.ctx.stress
        stress = view(s, StressSet)
        if self.lattice is not None:
            wp.launch(self.k.stress_lattice_gradient, dim=s.count, device=ctx.device,
                      inputs=[stress, rows_view(self.lattice), ctx.planes, ctx.scene.dim, ctx.scene.n_hoop,
                              self.lattice_gradient])
            wp.launch(self.k.continuity_lattice_and_drift, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, stress, self.lattice_gradient, ctx.scene.dim])
            return
        kernel = self.k.continuity_carried_and_drift if self.carried else self.k.continuity_and_drift
        wp.launch(kernel, dim=s.count, device=ctx.device, inputs=[ctx.clock, stress, ctx.scene.dim])

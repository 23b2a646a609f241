"""Launchers of :mod:`wsph.kernels.deformation`: the MLS fit geometry, the velocity gradient at stress
particles and the compatible scheme's stress work."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import warp as wp

from ..kernels.views import MlsFit, MotionSet, StressSet, rows_view, view
from .base import Stage
from .quadrature import CORRECTION_FIELDS, correction_arrays, fit_arrays

if TYPE_CHECKING:  # annotations only (a runtime import would be circular)
    from .neighbors import NeighborSearch


class FitGeometry(Stage):
    """Position-only MLS coefficients of every stress particle (shared by two sweeps)."""

    name = "fit geometry"

    def __init__(self, ctx, lists: NeighborSearch):
        from ..kernels import deformation as k

        self.k = k
        self.kernels = (k.stress_fit_geometry,)
        self.ctx = ctx
        self.lists = lists
        n, d = ctx.stress.count, ctx.device
        self.b = wp.zeros(n, dtype=wp.mat33d, device=d)
        self.minv = wp.zeros(n, dtype=wp.mat33d, device=d)
        self.dbar = wp.zeros(n, dtype=wp.vec3d, device=d)
        self.wsum = wp.zeros(n, dtype=wp.float64, device=d)
        self.e = wp.zeros(n, dtype=wp.vec3d, device=d)
        #: smallest principal spacing of the neighbourhood [cm] (the time step's length)
        self.min_spacing = wp.array(ctx.stress.spacing.numpy(), dtype=wp.float64, device=d)
        #: per stress particle, the map applied to an offset before its MLS weight: the lists'
        #: own (the support that follows the stretch, wsph/stages/support.py) or the identity
        self.weight_map = getattr(lists, "weight_map", None)
        #: the field the weight map is: the support's, or this stage's own identity (a constant)
        self.weight_map_field = "support.weight_map" if self.weight_map is not None else "fit.weight_map"
        if self.weight_map is None:
            self.weight_map = wp.array(np.tile(np.eye(3), (n, 1, 1)), dtype=wp.mat33d, device=d)
        self.reads = ("stress.positions", "stress.spacing", self.weight_map_field, lists.relation, "motion.positions",
                      "run.planes")
        self.writes = ("fit.b", "fit.minv", "fit.dbar", "fit.wsum", "fit.e", "fit.min_spacing")

    def arrays(self):
        return [self.b, self.minv, self.dbar, self.wsum, self.e]

    def fields(self) -> dict:
        out = {"fit.b": self.b, "fit.minv": self.minv, "fit.dbar": self.dbar, "fit.wsum": self.wsum, "fit.e": self.e,
               "fit.min_spacing": self.min_spacing}
        if self.weight_map_field == "fit.weight_map":  # the identity, not the support's
            out["fit.weight_map"] = self.weight_map
        return out

    def launch(self):
        ctx, s, m = self.ctx, self.ctx.stress, self.ctx.motion
        wp.launch(self.k.stress_fit_geometry, dim=s.count, device=ctx.device,
                  inputs=[view(s, StressSet), view(self, MlsFit), rows_view(self.lists), view(m, MotionSet),
                          ctx.planes, ctx.scene.dim])


class Deformation(Stage):
    """Interpolated velocity and velocity gradient at stress particles."""

    name = "deformation"

    def __init__(self, ctx, lists: NeighborSearch, fit: FitGeometry, correction=None):
        from ..kernels import deformation as k

        self.k = k
        self.kernels = (k.stress_velocity_gradient,)
        self.ctx = ctx
        self.lists = lists
        self.fit = fit
        self.correction = correction_arrays(ctx, correction)
        self.reads = (lists.relation,) + fit_arrays(fit) + (CORRECTION_FIELDS if correction is not None else ()) \
            + ("motion.positions", "motion.velocity", "stress.positions", "stress.spacing", "stress.fixed_mask",
               "stress.fixed_velocity", "run.planes")
        self.writes = ("stress.velocity", "stress.velocity_gradient")

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.stress_velocity_gradient, dim=s.count, device=ctx.device,
                  inputs=[view(s, StressSet), view(self.fit, MlsFit), rows_view(self.lists), view(m, MotionSet),
                          ctx.planes, self.correction, ctx.scene.dim, ctx.scene.n_hoop, s.velocity,
                          s.velocity_gradient])


class StressPowerHeating(Stage):
    """Half of the kick's stress work into the internal energy (compatible energy scheme,
    :func:`wsph.kernels.deformation.stress_power_heating`). ``old=True``: before the kick, with
    the gradient of ``v^{n-1/2}`` at the current positions (computed here into scratch arrays);
    otherwise after the deformation (and contact) stage, with the gradient of ``v^{n+1/2}``."""

    def __init__(self, ctx, lists: NeighborSearch, fit: FitGeometry, correction=None, old: bool = False):
        from ..kernels import deformation as k

        self.k = k
        self.old = old
        self.name = "stress work (v^{n-1/2})" if old else "stress work (v^{n+1/2})"
        self.kernels = (k.stress_power_heating,) + ((k.stress_velocity_gradient,) if old else ())
        self.ctx, self.lists, self.fit = ctx, lists, fit
        from ..kernels import continuity
        from ..state import carries_volume

        #: the carried half-step volume takes the same two halves as the energy (gradient density)
        self.continuity = continuity if carries_volume(ctx.scene) else None
        if self.continuity is not None:
            self.kernels += (continuity.carried_volume_increment,)
        self.correction = correction_arrays(ctx, correction)
        if old:
            self.velocity = wp.zeros(ctx.stress.count, dtype=wp.vec3d, device=ctx.device)
            self.velocity_gradient = wp.zeros(ctx.stress.count, dtype=wp.mat33d, device=ctx.device)
        if old:  # the gradient of v^{n-1/2}, computed here
            self.reads = (lists.relation,) + fit_arrays(fit) + (CORRECTION_FIELDS if correction is not None else ()) \
                + ("motion.positions", "motion.velocity", "stress.positions", "stress.spacing", "stress.fixed_mask",
                   "stress.fixed_velocity", "run.planes")
        else:
            self.reads = ("stress.velocity_gradient",)
        self.reads += ("run.clock", "stress.stress", "stress.viscous_stress", "stress.density", "stress.mass",
                       "stress.energy", "budget.stress_heat")
        self.writes = ("stress.energy", "budget.stress_heat")
        if self.continuity is not None:
            self.reads += ("stress.carried_volume",)
            self.writes += ("stress.carried_volume",)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        lg = s.velocity_gradient
        if self.old:
            lg = self.velocity_gradient
            wp.launch(self.k.stress_velocity_gradient, dim=s.count, device=ctx.device,
                      inputs=[view(s, StressSet), view(self.fit, MlsFit), rows_view(self.lists), view(m, MotionSet),
                              ctx.planes, self.correction, ctx.scene.dim, ctx.scene.n_hoop, self.velocity, lg])
        wp.launch(self.k.stress_power_heating, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, lg, view(s, StressSet), ctx.budget.stress_heat])
        if self.continuity is not None:
            wp.launch(self.continuity.carried_volume_increment, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, lg, view(s, StressSet)])

"""The stress particles' support that follows the deformation (``Scene(support="stretch")``,
and ``"metric"``, which also takes the MLS weights in the deformed metric).

Two stages share three per-stress-particle arrays (:mod:`wsph.kernels.support` explains the
method): :class:`StretchedNeighborSearch` builds the stress->motion lists with the circle
``|d| <= radius_scale h`` united with the deformed reference circle ``d^T Bhat^-1 d <= R^2``,
and :class:`StretchTracking` (after the continuity stage, which applies the same map to the
density and the spacing) advances ``B <- (I + dt L) B (I + dt L)^T`` and the search metric.
The arrays are checkpointed with the tracking stage, so a restart continues exactly.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from ..kernels.views import Points, rows_view, view
from .base import Stage
from .neighbors import NeighborSearch


class StretchedNeighborSearch(NeighborSearch):
    """Stress->motion lists with the deformation-following support (hash-grid candidates)."""

    def __init__(self, ctx, name: str, query, source, capacity: int, overflow_slot: int):
        from ..kernels import support as ks

        self.ks = ks
        n, d = query.count, ctx.device
        eye = np.tile(np.eye(3), (n, 1, 1))
        #: in-plane left Cauchy-Green tensor ``B = F F^T`` of each stress particle (1 at start)
        self.left_stretch = wp.array(eye, dtype=wp.mat33d, device=d)
        #: ``Bhat^-1``, the unit-determinant search metric (capped, see follow_stretch)
        self.unit_metric = wp.array(eye, dtype=wp.mat33d, device=d)
        #: the ellipse's long semi-axis in units of ``radius_scale h`` (>= 1)
        self.reach = wp.ones(n, dtype=wp.float64, device=d)
        #: ``support="metric"``: the map the MLS weight applies to an offset, ``Bhat^-1/2``
        #: (identity at the start, and always with ``support="stretch"``); read by the fit, the
        #: deformation and the compatible force alike, so the force stays the exact adjoint
        self.weights_follow = ctx.scene.support == "metric"
        self.weight_map = wp.array(eye, dtype=wp.mat33d, device=d)
        super().__init__(ctx, name, query, source, capacity, overflow_slot)
        self.kernels = (ks.build_neighbor_lists_stretched,) + self.grid.kernels
        #: 1 where the support follows the stretch: with "stretch" interior particles only (the
        #: boundary particles have the wider one-sided support, and on the axis of the copper
        #: bar's face the ellipse made the axis column fold and gain energy: docs/taylor_copper.md)
        #: bits above bit 0: the normal axes of the reflecting planes the particle lies on
        #: (follow_stretch keeps B symmetric about them)
        follows = (query.boundary.numpy() == 0).astype(np.int32)
        if self.weights_follow:
            # "metric": every particle, the surface too (the foot's face is stretched 5 times
            # radially at 16 cells by 22 us, and with the circle a face particle kept one motion
            # neighbour), and the particles on a symmetry plane or the axis (with the circle
            # the mirror-wall bar at 16 cells lost the corner particle at 19.85 us):
            # docs/taylor_copper.md
            follows = np.int32(1) | (query.shear_free_mask.numpy().astype(np.int32) << 1)
        self.follows = wp.array(follows, dtype=wp.int32, device=d)
        self.tracker = StretchTracking(ctx, self)

    @property
    def reads(self) -> tuple:
        return super().reads + ("support.unit_metric", "support.reach")

    def build_exact(self):
        self.grid.build(self.source.positions, self.source.body)
        wp.launch(self.ks.build_neighbor_lists_stretched, dim=self.query.count, device=self.ctx.device,
                  inputs=[self.grid.grid, view(self.query, Points), self.unit_metric, self.reach,
                          view(self.source, Points), self.ctx.planes, rows_view(self), self.ctx.overflow,
                          self.overflow_slot])


class StretchTracking(Stage):
    """``B`` of every stress particle over the step, and the search metric of the next step."""

    name = "support[stretch]"

    def __init__(self, ctx, search: StretchedNeighborSearch):
        self.ctx = ctx
        self.search = search
        self.ks = search.ks
        self.kernels = (self.ks.follow_stretch,)
        self.reads = ("run.clock", "stress.velocity_gradient", "support.follows", "support.left_stretch")
        # the weight map too (left the identity unless the weights follow: support="metric")
        self.writes = ("support.left_stretch", "support.unit_metric", "support.reach", "support.weight_map")

    def fields(self) -> dict:
        s = self.search
        return {"support.left_stretch": s.left_stretch, "support.unit_metric": s.unit_metric,
                "support.reach": s.reach, "support.weight_map": s.weight_map, "support.follows": s.follows}

    def launch(self):
        ctx, s = self.ctx, self.search
        wp.launch(self.ks.follow_stretch, dim=ctx.stress.count, device=ctx.device,
                  inputs=[ctx.clock, ctx.stress.velocity_gradient, ctx.scene.dim,
                          float(ctx.scene.support_stretch_limit), s.follows, int(s.weights_follow),
                          s.left_stretch, s.unit_metric, s.reach, s.weight_map])

"""Launchers of :mod:`wsph.kernels.momentum`: the acceleration of the motion particles."""

from __future__ import annotations

from typing import TYPE_CHECKING

import warp as wp

from ..kernels.views import ContactState, MlsFit, MotionSet, StressSet, csr_view, group, view
from .base import Stage
from .quadrature import CORRECTION_FIELDS, correction_arrays, fit_arrays

if TYPE_CHECKING:  # annotations only (a runtime import would be circular)
    from .deformation import FitGeometry
    from .neighbors import TransposeLists


class CompatibleMomentum(Stage):
    """Acceleration of motion particles as the adjoint of the stress-particle velocity gradient."""

    name = "momentum (compatible)"

    def __init__(self, ctx, transpose: TransposeLists, fit: FitGeometry, constraint_normal=None, constraint_e=None,
                 correction=None):
        from ..kernels import momentum as k

        self.k = k
        self.kernels = (k.compatible_acceleration,)
        self.ctx = ctx
        self.transpose = transpose
        self.fit = fit
        # velocities prescribed along a normal (contact); zero when the scene has no contact
        self.constraint_normal = constraint_normal if constraint_normal is not None else \
            wp.zeros(ctx.stress.count, dtype=wp.vec3d, device=ctx.device)
        self.correction = correction_arrays(ctx, correction)
        # and the face vector that replaces the fit's e there (kernels.contact.face_gradient_vector)
        self.constraint_e = constraint_e if constraint_e is not None else \
            wp.zeros(ctx.stress.count, dtype=wp.vec3d, device=ctx.device)
        self.reads = ("motion.positions", "motion.mass", "lists.transpose", "stress.positions", "stress.spacing",
                      "stress.stress", "stress.viscous_stress", "stress.density", "stress.mass", "stress.fixed_mask") \
            + fit_arrays(fit) + (CORRECTION_FIELDS if correction is not None else ()) + ("run.planes",)
        # the contact stage's normal and face vector (of the previous step: it runs later)
        if constraint_normal is not None:
            self.reads += ("contact.normal",)
        if constraint_e is not None:
            self.reads += ("contact.face_e",)
        self.writes = ("motion.acceleration",)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.compatible_acceleration, dim=m.count, device=ctx.device,
                  inputs=[view(m, MotionSet), csr_view(self.transpose), view(s, StressSet), view(self.fit, MlsFit),
                          group(self, ContactState, normal=self.constraint_normal, face_e=self.constraint_e),
                          self.correction, 1.0, ctx.planes, ctx.scene.dim, ctx.scene.n_hoop])


class DirectMomentum(Stage):
    """The seed paper's eq. (1): MLS stress divergence at motion particles, plus hoop terms.

    Motion particle ``a`` fits over the stress particles that list it (the exact transpose of
    the stress->motion lists), so both MLS fits of the method use one symmetric neighbour
    relation (:func:`wsph.kernels.momentum.direct_acceleration`; docs/seed_method.md says why).
    """

    name = "momentum (direct MLS divergence)"

    def __init__(self, ctx, transpose: "TransposeLists"):
        from ..kernels import momentum as k

        self.k = k
        self.kernels = (k.direct_acceleration,)
        self.ctx = ctx
        self.transpose = transpose
        # the motion spacing is read, then replaced by the weighted mean of the neighbours'
        self.reads = ("motion.positions", "motion.spacing", "lists.transpose", "stress.positions", "stress.stress",
                      "stress.viscous_stress", "stress.density", "stress.spacing", "run.planes")
        self.writes = ("motion.acceleration", "motion.density", "motion.spacing")

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.direct_acceleration, dim=m.count, device=ctx.device,
                  inputs=[view(m, MotionSet), csr_view(self.transpose), view(s, StressSet), ctx.planes, ctx.scene.dim,
                          ctx.scene.n_hoop])

"""Launcher of :mod:`wsph.kernels.quadrature`: the integration correction of the compatible gradient."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import warp as wp

from ..kernels.views import (CgState, ContactState, Correction, MlsFit, MotionSet, StressSet, csr_view, group,
                             rows_view, view, view_of_arrays)
from .base import Stage

if TYPE_CHECKING:  # annotations only (a runtime import would be circular)
    from .deformation import FitGeometry
    from .neighbors import NeighborSearch, TransposeLists


class IntegrationCorrection(Stage):
    """Correction ``(xi, Xi)`` of the compatible gradient that makes the discrete divergence
    theorem hold (:mod:`wsph.kernels.quadrature`): ``iterations`` preconditioned CG
    iterations per step from the previous step's solution, then ``sweeps`` damped Jacobi
    sweeps on ``xi``; :meth:`solve` converges it fully (at the start)."""

    name = "integration correction"
    #: > 0: the first moments (effective volumes of the motion particles) are held too, and may
    #: change at this cost relative to the Jacobi diagonal; 0: only the integration constraint
    #: (measured in docs/exactness.md: holding the first moments did not help the Sod rarefaction
    #: and slowed the solve)
    moment_penalty = 0.0
    #: damped Jacobi sweeps on ``xi`` after the CG iterations of each step, and their weight
    #: (below 2 / the largest eigenvalue of D^-1 K, about 2.7 in 1D: 0.5 leaves room): the CG
    #: takes out the smooth error, the sweeps each particle's own residual
    sweeps = 4
    relaxation = 0.5
    chunk = 256
    max_partials = 1024

    def __init__(self, ctx, lists: NeighborSearch, transpose: TransposeLists, fit: FitGeometry, iterations: int,
                 contact=None):
        from ..kernels import deformation as kd
        from ..kernels import quadrature as k

        self.k, self.kd = k, kd
        self.kernels = (k.interior_set, k.jacobi_diagonal, k.correction_moments, k.start_residual, k.partial_dot,
                        k.finish_dot, k.step_solution, k.step_direction, k.shift_scalars, kd.correction_fit)
        self.ctx, self.lists, self.transpose, self.fit = ctx, lists, transpose, fit
        self.iterations = int(iterations)
        #: the :class:`~wsph.stages.contact.ContactStage` whose faces close the constraint (or None)
        self.contact = contact
        d, nm, ns = ctx.device, ctx.motion.count, ctx.stress.count

        def pair(n):
            return wp.zeros(n, dtype=wp.vec3d, device=d), wp.zeros(n, dtype=wp.mat33d, device=d)

        self.xi, self.xi_m = pair(nm)
        self.residual, self.residual_m = pair(nm)
        self.preconditioned, self.preconditioned_m = pair(nm)
        self.direction, self.direction_m = pair(nm)
        self.applied, self.applied_m = pair(nm)
        self.mean, self.slope = pair(ns)
        self.direction_mean, self.direction_slope = pair(ns)
        self.inverse_diagonal = wp.zeros(nm, dtype=wp.vec3d, device=d)
        self.inverse_diagonal_m = wp.zeros(nm, dtype=wp.vec3d, device=d)
        self.interior = wp.zeros(nm, dtype=wp.int32, device=d)
        self.cg = wp.zeros(k.CG_SIZE, dtype=wp.float64, device=d)
        self.partial = wp.zeros(max(1, min(self.max_partials, (nm + self.chunk - 1) // self.chunk)),
                                dtype=wp.float64, device=d)
        self.stress_open = wp.array(open_stress_particles(ctx.scene, ctx.stress.fixed_mask.numpy()),
                                    dtype=wp.int32, device=d)
        # contact faces (the contact stage's normal and corner tangent; zero without contact)
        self.no_contact = wp.zeros(ns, dtype=wp.vec3d, device=d)
        # xi and Xi start from the previous step's solution
        self.reads = ("correction.xi", "correction.xi_moment", lists.relation, "lists.transpose") \
            + fit_arrays(fit)[:-1] + ("motion.positions", "motion.fixed_mask", "stress.positions", "stress.spacing",
                                      "stress.density", "stress.mass", "stress.fixed_mask", "run.planes")
        if contact is not None:
            self.reads += ("contact.normal", "contact.tangent", "contact.face_e")
        self.writes = CORRECTION_FIELDS

    def _contact_faces(self):
        """The contact faces' normal, tangent and face vector, read by the constraint (zero
        without contact)."""
        if self.contact is None:
            return group(self, ContactState, normal=self.no_contact, tangent=self.no_contact, face_e=self.no_contact)
        return view(self.contact, ContactState)

    def arrays(self):
        """What the momentum and deformation sweeps take: xi, Xi, their fit (mean, slope), on."""
        return group(self, Correction, xi=self.xi, xi_m=self.xi_m, mean=self.mean, slope=self.slope, on=1)

    def fields(self) -> dict:
        return {"correction.xi": self.xi, "correction.xi_moment": self.xi_m, "correction.mean": self.mean,
                "correction.slope": self.slope}

    def _dot(self, x, xm, y, ym, slot):
        wp.launch(self.k.partial_dot, dim=self.partial.shape[0], device=self.ctx.device,
                  inputs=[x, xm, y, ym, self.partial])
        wp.launch(self.k.finish_dot, dim=1, device=self.ctx.device, inputs=[self.partial, slot, self.cg])

    def _fit(self, field, field_m, mean, slope):
        ctx, s, m = self.ctx, self.ctx.stress, self.ctx.motion
        wp.launch(self.kd.correction_fit, dim=s.count, device=ctx.device,
                  inputs=[view(s, StressSet), rows_view(self.lists), view(m, MotionSet),
                          group(self, Correction, xi=field, xi_m=field_m, mean=mean, slope=slope, on=1), ctx.planes,
                          view(self.fit, MlsFit)])

    def _moments(self, field, field_m, mean, slope, base):
        """The conditions (base 1) or their linear part (base 0) into applied/applied_m."""
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        correction = group(self, Correction, xi=field, xi_m=field_m, mean=mean, slope=slope, on=1)
        wp.launch(self.k.correction_moments, dim=m.count, device=ctx.device,
                  inputs=[view(m, MotionSet), csr_view(self.transpose), view(s, StressSet), view(self.fit, MlsFit),
                          self._contact_faces(), correction, float(base), view(self, CgState),
                          float(self.moment_penalty), ctx.planes, ctx.scene.dim, ctx.scene.n_hoop])

    def _start(self):
        ctx, m, s, k = self.ctx, self.ctx.motion, self.ctx.stress, self.k
        motion, owners, solve = view(m, MotionSet), csr_view(self.transpose), view(self, CgState)
        wp.launch(k.interior_set, dim=m.count, device=ctx.device,
                  inputs=[owners, self.stress_open, self._contact_faces(), motion, self.interior])
        wp.launch(k.jacobi_diagonal, dim=m.count, device=ctx.device,
                  inputs=[motion, owners, view(s, StressSet), view(self.fit, MlsFit), solve,
                          int(self.moment_penalty > 0.0), ctx.planes, ctx.scene.n_hoop])
        self._fit(self.xi, self.xi_m, self.mean, self.slope)
        self._moments(self.xi, self.xi_m, self.mean, self.slope, 1.0)
        wp.launch(k.start_residual, dim=m.count, device=ctx.device, inputs=[solve])
        self._dot(self.residual, self.residual_m, self.preconditioned, self.preconditioned_m, k.RZ)

    def _iterate(self):
        ctx, m, k = self.ctx, self.ctx.motion, self.k
        self._fit(self.direction, self.direction_m, self.direction_mean, self.direction_slope)
        self._moments(self.direction, self.direction_m, self.direction_mean, self.direction_slope, 0.0)
        self._dot(self.direction, self.direction_m, self.applied, self.applied_m, k.PKP)
        wp.launch(k.step_solution, dim=m.count, device=ctx.device, inputs=[view(self, CgState)])
        self._dot(self.residual, self.residual_m, self.preconditioned, self.preconditioned_m, k.RZ_NEW)
        wp.launch(k.step_direction, dim=m.count, device=ctx.device, inputs=[view(self, CgState)])
        wp.launch(k.shift_scalars, dim=1, device=ctx.device, inputs=[self.cg])

    def launch(self):
        self._start()
        for _ in range(self.iterations):
            self._iterate()
        for _ in range(self.sweeps):
            self._start()
            wp.launch(self.k.relax_solution, dim=self.ctx.motion.count, device=self.ctx.device,
                      inputs=[self.xi, self.preconditioned, float(self.relaxation)])
        self._fit(self.xi, self.xi_m, self.mean, self.slope)

    def residual_norm(self) -> float:
        """Largest |r_a| of the integration constraint on the interior set (host read)."""
        return float(np.abs(self.residual.numpy()).max()) if self.ctx.motion.count else 0.0

    def solve(self, tolerance: float = 1.0e-14, max_iterations: int = 50000, check: int = 50) -> dict:
        """Converge the correction at the current positions (host loop; outside the captured step).

        Runs CG until the largest interior residual of the integration constraint is below
        ``tolerance`` times the area scale ``max_s V_s / h_s`` (or ``max_iterations``),
        restarting twice from the solution so the residual it reports is computed afresh.
        Returns {"iterations", "residual", "scale"}."""
        s = self.ctx.stress
        scale = float(np.max(s.mass.numpy() / s.density.numpy() / s.spacing.numpy())) if s.count else 1.0
        done = 0
        for _ in range(3):
            self._start()
            now = self.residual_norm()
            while done < max_iterations and now > tolerance * scale:
                for _ in range(check):
                    self._iterate()
                done += check
                now = self.residual_norm()
            self._start()
            if self.residual_norm() <= tolerance * scale:
                break
        self._fit(self.xi, self.xi_m, self.mean, self.slope)
        return {"iterations": done, "residual": self.residual_norm(), "scale": scale}


def open_stress_particles(scene, fixed_mask: np.ndarray) -> np.ndarray:
    """1 for stress particles whose neighbourhood is open: surface particles that stay one-sided
    once the mirror images in reflecting planes are counted, and particles with a velocity
    prescribed by a :class:`~wsph.scene.FixedVelocity` (not by a reflecting plane)."""
    from ..context import conditions_of
    from ..state import _needs_extra_layer

    boundary = np.concatenate([b.lattice.stress_boundary for b in scene.bodies]).astype(np.int32)
    out = _needs_extra_layer(scene, boundary).astype(np.int32)
    starts = np.concatenate([[0], np.cumsum([b.lattice.n_stress for b in scene.bodies])]).astype(int)
    for bc in conditions_of(scene, "fixed_velocity"):
        if bc.particles == "stress":
            local = np.arange(scene.bodies[bc.body].lattice.n_stress)[np.asarray(bc.indices, dtype=np.int64).ravel()]
            out[starts[bc.body] + local] = 1
    return out


#: the fields of the correction the corrected sweeps read
CORRECTION_FIELDS = ("correction.xi", "correction.xi_moment", "correction.mean", "correction.slope")


def fit_arrays(fit) -> tuple:
    """The field names of ``fit.arrays()`` and of the weight map the fit's users read."""
    return ("fit.b", "fit.minv", "fit.dbar", "fit.wsum", "fit.e", fit.weight_map_field)


def correction_arrays(ctx, correction):
    """The :class:`~wsph.kernels.views.Correction` (xi, Xi, mean, slope, on) the corrected sweeps
    take; placeholders and ``on`` 0 when off."""
    if correction is not None:
        return correction.arrays()
    d = ctx.device
    vector, matrix = wp.zeros(1, dtype=wp.vec3d, device=d), wp.zeros(1, dtype=wp.mat33d, device=d)
    return view_of_arrays(Correction, xi=vector, xi_m=matrix, mean=vector, slope=matrix, on=0)

"""Prescribed traction ("stress" boundary condition of the seed paper): ``sigma n = t(time)`` on
chosen surface stress particles of a body, ``n`` their outward normal.

The seed paper's stress condition rotates the stress of a boundary particle into the frame of
its outward normal and sets the normal and normal-shear components to the prescribed values.
Here, at the step's boundary-stress point (after the free-surface projection has made
``sigma n = 0`` on the particle, :class:`wsph.conditions.FreeSurface` being required):

    sigma <- P sigma P + t n^T + n t^T - (t . n) n n^T,      P = I - n n^T,

which leaves the in-plane components and gives ``sigma n = t`` exactly (the form is symmetric).

A stress alone cannot load the body: the compatible force is the adjoint of the velocity
gradient, ``sum_a F_a = 0`` whatever the stresses (momentum is conserved), while a traction
changes the momentum at the rate ``t A``. So the traction also does its external work on the
body: the stress particle's velocity is the MLS intercept ``v_s = sum_a phi_sa v_a``
(:func:`wsph.kernels.deformation.intercept_weight`), its power ``A t . v_s`` gives the force
``F_a = phi_sa A t`` on each motion neighbour, applied as the impulse ``dt F_a / m_a`` to the
half-step velocities after the kick (the step's own gradient was taken before it; the next
one sees it), with the kinetic energy it adds booked as boundary work
(``work_prescribed_motion`` of :meth:`wsph.simulation.Simulation.energy_budget`). ``A`` is the
particle's share of the surface, in the weights of :mod:`wsph.lattice`'s volumes: in 1D, 1
(planar, per unit area), ``2 pi r`` (cylindrical), ``4 pi r^2`` (spherical); in 2D, half of
each surface segment to a listed neighbour along the polyline (``surface_prev/next``), its
length (planar, per unit depth) or its length times its mean radius (RZ, per radian), so a
segment to a particle that is not listed (the edge of the loaded part) adds nothing. 3D
surfaces are refused for now.

Units: traction [Mbar], time [us], area [cm^2 per the geometry's weight].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import warp as wp

from ..kernels.deformation import intercept_weight
from ..kernels.mirror import MirrorPlanes, entry_code, entry_index, image_position, reflect_vector
from ..kernels.mls import mls_weight
from ..kernels.views import MlsFit, MotionSet, Rows, StressSet, rows_view, view
from ..stages import Stage
from .base import Condition, SceneError, _positive, register

#: the surface weight ``A(r)`` of each 1D geometry: (constant, power of r); 2D: (unused, 1 in RZ)
_AREA = {"planar": (1.0, 0), "cylindrical": (2.0 * math.pi, 1), "spherical": (4.0 * math.pi, 2), "rz": (1.0, 1)}


# ---------------------------------------------------------------------------------------- condition
@register
@dataclass
class Traction(Condition):
    """A prescribed traction ``sigma n = t(time)`` [Mbar] on surface stress particles of one body.

    Attributes:
        body: index of the body (1D or 2D; it needs a :class:`~wsph.conditions.FreeSurface`).
        indices: the body's stress particles that carry it (surface particles).
        traction: ``t`` (3 numbers) [Mbar] in the global frame, tension positive along the outward
            normal: ``(T, 0, 0)`` pulls the right end of a bar with ``T > 0``; ``-p n`` is a pressure.
        rise_time: [us] ``t(time) = traction * min(1, time / rise_time)``; 0: applied at once.
    """

    kind = "traction"

    body: int = 0
    indices: Sequence[int] = (-1,)
    traction: Sequence[float] = (0.0, 0.0, 0.0)
    rise_time: float = 0.0

    def vector(self) -> np.ndarray:
        return np.asarray(self.traction, dtype=np.float64).reshape(3)

    def validate(self, where: str, bodies: list, conditions=()):
        if isinstance(self.body, bool) or not isinstance(self.body, (int, np.integer)) \
                or not 0 <= int(self.body) < len(bodies):
            raise SceneError(f"{where}.body", f"no body {self.body!r} (scene has {len(bodies)})")
        lat = bodies[self.body].lattice
        if lat.dim == 3:
            raise SceneError(f"{where}.body", f"a traction is implemented on 1D and 2D bodies only (body "
                                              f"{self.body} is 3D)")
        idx = np.asarray(self.indices, dtype=np.int64).ravel()
        n = lat.n_stress
        if idx.size == 0 or idx.min() < -n or idx.max() >= n:
            raise SceneError(f"{where}.indices", f"must index the body's {n} stress particles")
        if not (lat.stress_boundary[idx] == 1).all():
            raise SceneError(f"{where}.indices", "must be surface stress particles (Lattice.stress_boundary 1)")
        try:
            t = self.vector()
        except ValueError:
            raise SceneError(f"{where}.traction", f"must be 3 numbers (got {self.traction!r})") from None
        if not np.isfinite(t).all():
            raise SceneError(f"{where}.traction", "must be finite")
        _positive(self.rise_time, f"{where}.rise_time", allow_zero=True)
        if not any(getattr(c, "kind", None) == "free_surface" and int(c.body) == int(self.body) for c in conditions):
            raise SceneError(f"{where}.body", f"body {self.body} needs a FreeSurface condition too (its outward "
                                              "normals, and sigma n = 0 before the traction is set)")

    def particles(self, ranges) -> np.ndarray:
        """Global stress-particle indices of the condition (int32)."""
        start, end = ranges[self.body]
        return (start + np.arange(end - start)[np.asarray(self.indices, dtype=np.int64).ravel()]).astype(np.int32)

    #: the stages this condition's stage needs, passed to :meth:`stages` by the step builder
    stage_links = ("fit",)

    def stages(self, ctx, fit=None) -> list:
        """The traction stage; ``fit``: the step's :class:`wsph.stages.FitGeometry` (its MLS
        coefficients and stress->motion lists give the surface particles' interpolation weights)."""
        if fit is None:
            raise ValueError("traction: the step's FitGeometry stage must be passed as fit=")
        return [TractionStage(ctx, self, fit)]


# ---------------------------------------------------------------------------------------- kernels
@wp.func
def ramp(time: wp.float64, rise_time: wp.float64) -> wp.float64:
    """``min(1, time / rise_time)`` (1 when ``rise_time`` is 0)."""
    if rise_time <= wp.float64(0.0):
        return wp.float64(1.0)
    return wp.min(wp.float64(1.0), time / rise_time)


@wp.func
def set_traction(sig: wp.mat33d, n: wp.vec3d, t: wp.vec3d) -> wp.mat33d:
    """``P sigma P + t n^T + n t^T - (t.n) n n^T`` with ``P = I - n n^T``: ``sigma n = t`` for unit ``n``."""
    p = wp.identity(n=3, dtype=wp.float64) - wp.outer(n, n)
    return p * sig * p + wp.outer(t, n) + wp.outer(n, t) - wp.dot(t, n) * wp.outer(n, n)


@wp.func
def half_segment(s: int, other: int, positions: wp.array(dtype=wp.vec3d), listed: wp.array(dtype=wp.int32),
                 rz: int) -> wp.float64:
    """Half the area [cm per unit depth, or cm^2 per radian in RZ] of the surface segment from ``s``
    to ``other`` when both carry the traction (0 otherwise)."""
    if other < 0:
        return wp.float64(0.0)
    if listed[other] == 0:
        return wp.float64(0.0)
    a = positions[s]
    b = positions[other]
    half = wp.float64(0.5) * wp.length(b - a)
    if rz != 0:
        half = half * wp.float64(0.5) * (wp.abs(a[0]) + wp.abs(b[0]))
    return half


@wp.kernel
def traction_stress(clock: wp.array(dtype=wp.float64), particles: wp.array(dtype=wp.int32), stress: StressSet,
                    traction: wp.vec3d, rise_time: wp.float64):
    """``sigma n = t(t^{n+1})`` [Mbar] on each listed stress particle with a normal (a gather over the list)."""
    i = wp.tid()
    s = particles[i]
    n = stress.normal[s]
    if wp.length(n) < wp.float64(0.5):
        return
    t = ramp(clock[0] + clock[1], rise_time) * traction
    stress.stress[s] = set_traction(stress.stress[s], n, t)


@wp.kernel
def traction_impulse(clock: wp.array(dtype=wp.float64), particles: wp.array(dtype=wp.int32),
                     listed: wp.array(dtype=wp.int32), stress: StressSet, fit: MlsFit, rows: Rows, motion: MotionSet,
                     planes: MirrorPlanes, dim: int, traction: wp.vec3d, rise_time: wp.float64,
                     area_constant: wp.float64, area_power: int, boundary_work: wp.array(dtype=wp.float64)):
    """The traction's impulse ``dt_avg phi_sa A t / m_a`` [cm/us] on the motion neighbours (``rows``,
    the stress->motion lists; ``fit`` their MLS fit) of every listed stress particle (prescribed
    velocity components untouched) and the kinetic energy it adds [Mbar cc] to ``boundary_work``.
    One thread walks the short list in order: motion particles shared by two listed particles get
    both impulses with no atomics, deterministically."""
    dt_avg = wp.float64(0.5) * (clock[1] + clock[2])
    t = ramp(clock[0], rise_time) * traction
    for i in range(particles.shape[0]):
        s = particles[i]
        ys = stress.positions[s]
        hs = stress.spacing[s]
        area = wp.float64(0.0)
        if dim == 1:
            area = area_constant
            for _k in range(area_power):
                area = area * wp.abs(ys[0])
        else:
            area = half_segment(s, stress.surface_prev[s], stress.positions, listed, area_power) + half_segment(
                s, stress.surface_next[s], stress.positions, listed, area_power)
        impulse = dt_avg * area * t
        n = wp.min(rows.count[s], rows.neighbors.shape[1])
        for k in range(n):
            entry = rows.neighbors[s, k]
            d = image_position(entry, motion.positions, planes) - ys
            w = mls_weight(fit.weight_map[s] * d, hs)
            phi = intercept_weight(d, w, fit.wsum[s], fit.dbar[s], fit.minv[s])
            a = entry_index(entry)
            m = motion.mass[a]
            dv = reflect_vector(phi * impulse, entry_code(entry)) / m
            mask = motion.fixed_mask[a]
            for c in range(3):
                if (mask >> c) & 1 != 0:
                    dv[c] = wp.float64(0.0)
            v_old = motion.velocity[a]
            v_new = v_old + dv
            motion.velocity[a] = v_new
            boundary_work[a] = boundary_work[a] + wp.float64(0.5) * m * (wp.dot(v_new, v_new) - wp.dot(v_old, v_old))


# ---------------------------------------------------------------------------------------- stage
class TractionStage(Stage):
    """The traction of one :class:`Traction` condition: its surface stress, and its external work
    as an impulse on the motion neighbours (module docstring). Runs at the boundary-stress point."""

    kernels = (traction_stress, traction_impulse)

    def __init__(self, ctx, condition: Traction, fit):
        self.ctx = ctx
        self.name = f"traction[{ctx.scene.bodies[condition.body].name}]"
        # the step's fit and its stress->motion lists (the stages that own them)
        self.fit = fit
        self.lists = fit.lists
        self.reads = ("run.clock", "stress.normal", "stress.stress", "stress.positions", "stress.spacing",
                      getattr(fit, "weight_map_field", "fit.weight_map"), getattr(self.lists, "relation",
                                                                               "lists.stress_motion"),
                      "fit.minv", "fit.dbar", "fit.wsum", "motion.positions", "run.planes", "stress.surface_prev",
                      "stress.surface_next", "motion.mass",
                      "motion.fixed_mask", "motion.velocity", "budget.constraint_work")
        self.writes = ("stress.stress", "motion.velocity", "budget.constraint_work")
        particles = condition.particles(ctx.stress.ranges)
        self.particles = wp.array(particles, dtype=wp.int32, device=ctx.device)
        listed = np.zeros(ctx.stress.count, dtype=np.int32)
        listed[particles] = 1
        #: 1 on the stress particles that carry this traction (the 2D surface shares)
        self.listed = wp.array(listed, dtype=wp.int32, device=ctx.device)
        self.traction = wp.vec3d(*condition.vector())
        self.rise_time = float(condition.rise_time)
        self.area_constant, self.area_power = _AREA[ctx.scene.geometry]

    def launch(self):
        ctx = self.ctx
        stress = view(ctx.stress, StressSet)
        wp.launch(traction_stress, dim=self.particles.shape[0], device=ctx.device,
                  inputs=[ctx.clock, self.particles, stress, self.traction, self.rise_time])
        wp.launch(traction_impulse, dim=1, device=ctx.device,
                  inputs=[ctx.clock, self.particles, self.listed, stress, view(self.fit, MlsFit), rows_view(self.lists),
                          view(ctx.motion, MotionSet), ctx.planes, ctx.scene.dim, self.traction, self.rise_time,
                          float(self.area_constant), int(self.area_power), ctx.budget.constraint_work])

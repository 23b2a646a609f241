"""Traction-free surfaces: the stress on a body's surface particles is projected to ``sigma n = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Condition, SceneError, register


@register
@dataclass
class FreeSurface(Condition):
    """Traction-free surface of one body: the stress on its surface particles is projected so
    that ``sigma n = 0`` (normal and normal-shear components zero) with ``n`` the outward
    normal, recomputed every step. Surface segments lying in a :class:`ReflectingPlane` are
    not free (a corner on a symmetry plane keeps the plane's constraint).

    Attributes:
        body: index of the body.
        plane_stress: bodies with strength only: the surface particles are in plane stress.
            Their pressure is the one that makes the normal stress zero, ``p = n.S.n`` (``S``
            the deviatoric stress), and their density the one the equation of state gives for
            that pressure at their energy, so ``sigma = S - p I`` keeps the deviator that the
            radial return put on the yield surface. With ``False`` the projection alone removes
            the normal stress and the pressure comes from the continuity density; at the free
            edge of a Taylor impact face that density runs 2% low at every resolution (a
            one-sided divergence), and the projected stress then sits at three times the flow
            stress in hoop and axial tension (docs/taylor.md, "Free surfaces of solids").
    """

    kind = "free_surface"

    body: int = 0
    plane_stress: bool = True

    def validate(self, where: str, bodies: list, conditions=()):
        if not (0 <= int(self.body) < len(bodies)):
            raise SceneError(f"{where}.body", f"no body {self.body} (scene has {len(bodies)})")
        lat = bodies[self.body].lattice
        if lat.dim == 2 and not lat.boundary_loops:
            raise SceneError(f"{where}.body", "a 2D free surface needs the lattice's boundary_loops "
                                              "(build it with wsph.lattice.grid_lattice)")

    def mark_surface(self, scene, ranges, on_planes: list, free: np.ndarray, prev: np.ndarray,
                     nxt: np.ndarray) -> None:
        start, _ = ranges[self.body]
        lat = scene.bodies[self.body].lattice
        if lat.dim != 2:
            surface = lat.stress_boundary == 1
            if lat.stress_cell_share is not None and on_planes:
                # 3D: a node on a reflecting plane whose cells, with their mirror images, surround it
                # (the plane's interior) is not on the free surface: its -dbar would be round-off
                on = sum(op[start:start + lat.n_stress] for op in on_planes)
                surface &= lat.stress_cell_share * 2**on < 2**lat.dim
            free[start + np.flatnonzero(surface)] = 1
            return
        for loop in lat.boundary_loops:
            ring = start + np.asarray(loop)
            following = np.roll(ring, -1)
            for a, b in zip(ring, following):
                # a segment lying in a reflecting plane is constrained by the plane, not free
                if any(op[a] and op[b] for op in on_planes):
                    continue
                nxt[a] = b
                prev[b] = a
                free[a] = free[b] = 1

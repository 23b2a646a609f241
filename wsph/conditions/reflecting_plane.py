"""Reflecting (symmetry) planes, and the symmetry axis of RZ problems.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Condition, SceneError, _positive, register


@register
@dataclass
class ReflectingPlane(Condition):
    """A plane ``x[axis] = position`` [cm] that no particle crosses: symmetry or a rigid wall.

    Every stress particle lying on the plane (within ``tolerance`` spacings) gets zero
    normal velocity and zero normal-shear stress (``sigma[axis, t] = 0`` for ``t != axis``).
    In RZ, ``ReflectingPlane(axis=0)`` is the symmetry axis r = 0 (v_r = 0, s_rz = 0).
    """

    kind = "reflecting_plane"

    axis: int = 0
    position: float = 0.0
    tolerance: float = 1.0e-6

    def on_plane(self, body) -> np.ndarray:
        """Indices of ``body``'s stress particles on the plane."""
        y = body.lattice.stress_positions[:, self.axis]
        return np.flatnonzero(np.abs(y - self.position) <= self.tolerance * body.lattice.spacing)

    def validate(self, where: str, bodies: list, conditions=()):
        if self.axis not in (0, 1, 2) or self.axis >= bodies[0].lattice.dim:
            raise SceneError(f"{where}.axis", f"must be a used axis 0..{bodies[0].lattice.dim - 1} (got {self.axis})")
        try:
            float(self.position)
        except (TypeError, ValueError):
            raise SceneError(f"{where}.position", f"must be a number (got {self.position!r})") from None
        _positive(self.tolerance, f"{where}.tolerance")
        if not any(self.on_plane(b).size for b in bodies):
            raise SceneError(f"{where}.position", f"no stress particle lies on the plane x[{self.axis}] = "
                                                  f"{self.position} cm")

    def prescribe_velocity(self, scene, particles: str, ranges, mask: np.ndarray, value: np.ndarray) -> None:
        """v_normal = 0 on the stress particles on the plane."""
        if particles != "stress":
            return
        for b, body in enumerate(scene.bodies):
            idx = ranges[b][0] + self.on_plane(body)
            mask[idx] |= 1 << self.axis
            value[idx, self.axis] = 0.0

    def mark_planes(self, scene, ranges, shear: np.ndarray):
        """sigma[axis, t] = 0 (t != axis) on the stress particles on the plane."""
        on = np.zeros(shear.shape[0], dtype=np.int32)
        for b, body in enumerate(scene.bodies):
            idx = ranges[b][0] + self.on_plane(body)
            shear[idx] |= 1 << self.axis
            on[idx] = 1
        return on

    def mirrored_particles(self, body) -> np.ndarray:
        return self.on_plane(body)


def SymmetryAxis() -> ReflectingPlane:
    """The axis r = 0 of an RZ problem: v_r = 0 and s_rz = 0 on the stress particles there."""
    return ReflectingPlane(axis=0, position=0.0)


def mirror_planes(scene) -> tuple[np.ndarray, np.ndarray, int]:
    """The scene's reflecting planes as ``(lo, hi, flags)``: bit 2k of ``flags`` marks a plane
    ``x_k = lo[k]`` below all particles, bit 2k+1 a plane ``x_k = hi[k]`` above them."""
    lo, hi, flags = np.zeros(3), np.zeros(3), 0
    for i, bc in enumerate(scene.boundary_conditions):
        if bc.kind != "reflecting_plane":
            continue
        where = f"boundary_conditions[{i}]"
        k, c = bc.axis, float(bc.position)
        coords = np.concatenate([np.concatenate([b.lattice.stress_positions[:, k], b.lattice.motion_positions[:, k]])
                                 for b in scene.bodies])
        tol = bc.tolerance * min(b.lattice.spacing for b in scene.bodies)
        if coords.min() >= c - tol:
            bit, store = 2 * k, lo
        elif coords.max() <= c + tol:
            bit, store = 2 * k + 1, hi
        else:
            raise SceneError(f"{where}.position", f"the plane x[{k}] = {c} cm cuts through the bodies; a "
                                                  "reflecting plane must bound them on one side")
        if flags >> bit & 1 and store[k] != c:
            raise SceneError(f"{where}.position", f"a second reflecting plane on the same side of axis {k}")
        store[k] = c
        flags |= 1 << bit
    return lo, hi, flags

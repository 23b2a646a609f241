"""Prescribed velocity components on chosen particles (pistons, walls, inflow, the centre).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .base import Condition, SceneError, register


@register
@dataclass
class FixedVelocity(Condition):
    """Prescribed velocity components [cm/us] on chosen particles of one body.

    ``particles`` is ``"stress"`` or ``"motion"``; ``indices`` index that body's particles;
    ``components`` is a string of axes among ``"xyz"`` (x is the radial axis in 1D and RZ).
    ``velocity`` is one 3-vector for all chosen particles, an ``(len(indices), 3)`` array, or
    a callable mapping their initial positions ``(K, 3)`` [cm] to ``(K, 3)`` velocities.
    On stress particles it prescribes the interpolated velocity that moves them (a wall,
    a piston, the centre of a spherical problem, an inflow boundary).
    """

    kind = "fixed_velocity"

    body: int
    particles: str
    indices: Sequence[int]
    velocity: Sequence[float] | np.ndarray | Callable = (0.0, 0.0, 0.0)
    components: str = "x"

    def mask(self) -> int:
        return sum(1 << "xyz".index(c) for c in self.components)

    def values(self, positions: np.ndarray) -> np.ndarray:
        """(K, 3) prescribed velocities for the chosen particles at ``positions`` (K, 3) [cm]."""
        v = self.velocity(positions) if callable(self.velocity) else self.velocity
        return np.broadcast_to(np.asarray(v, dtype=np.float64), positions.shape).copy()

    def validate(self, where: str, bodies: list, conditions=()):
        if not (0 <= int(self.body) < len(bodies)):
            raise SceneError(f"{where}.body", f"no body {self.body} (scene has {len(bodies)})")
        if self.particles not in ("stress", "motion"):
            raise SceneError(f"{where}.particles", f"must be 'stress' or 'motion' (got {self.particles!r})")
        if not self.components or any(c not in "xyz" for c in self.components):
            raise SceneError(f"{where}.components", f"must be letters among 'xyz' (got {self.components!r})")
        lat = bodies[self.body].lattice
        n = lat.n_stress if self.particles == "stress" else lat.n_motion
        idx = np.asarray(self.indices, dtype=np.int64).ravel()
        if idx.size == 0 or idx.min() < -n or idx.max() >= n:
            raise SceneError(f"{where}.indices", f"must index the body's {n} {self.particles} particles")
        pos = (lat.stress_positions if self.particles == "stress" else lat.motion_positions)[idx]
        try:
            v = self.values(pos)
        except ValueError:
            raise SceneError(f"{where}.velocity", f"must be 3 numbers or one 3-vector per index "
                                                  f"({idx.size}) (got shape {np.shape(self.velocity)})") from None
        if not np.isfinite(v).all():
            raise SceneError(f"{where}.velocity", "must be finite")

    def prescribe_velocity(self, scene, particles: str, ranges, mask: np.ndarray, value: np.ndarray) -> None:
        if self.particles != particles:
            return
        start, end = ranges[self.body]
        local = np.arange(end - start)[np.asarray(self.indices, dtype=np.int64).ravel()]
        lat = scene.bodies[self.body].lattice
        pos = (lat.stress_positions if particles == "stress" else lat.motion_positions)[local]
        idx = start + local
        bits = self.mask()
        mask[idx] |= bits
        v = self.values(pos)
        for k in range(3):
            if bits >> k & 1:
                value[idx, k] = v[:, k]

    def prescribed_stress_particles(self, scene, ranges) -> np.ndarray:
        if self.particles != "stress":
            return np.zeros(0, dtype=np.int64)
        n = scene.bodies[self.body].lattice.n_stress
        return ranges[self.body][0] + np.arange(n)[np.asarray(self.indices, dtype=np.int64).ravel()]

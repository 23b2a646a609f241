"""A rigid frictionless wall that bodies may touch and leave (:mod:`wsph.kernels.contact`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .base import Condition, SceneError, _positive, register
from .contact import _contact_bodies, _face_bound


@register
@dataclass
class RigidWall(Condition):
    """Rigid frictionless wall ``x[axis] = position`` that the surfaces of the listed bodies may
    touch and leave again (2D: planar or RZ; 3D planar), such as the anvil of a Taylor test.

    A particle carries one contact condition per step: at the corner of two walls (or of a wall
    and another body) the first found holds, and the particle may pass the other until the
    first lets go.

    Unlike a :class:`ReflectingPlane`, which is a symmetry condition (its particles never leave
    the plane, and it holds whatever normal stress the body puts on it, tension included), the
    wall only pushes: it is :class:`Contact` against a body at rest with infinite impedance.
    Where a surface particle touches the wall (or would reach it within the step) and the
    normal stress ``s* = s_A - z_A u_A`` (``u_A`` the particle's velocity towards the wall,
    ``z_A = rho c``) is compressive, the particle's velocity towards the wall is set to zero
    (plus the gap correction) and its normal traction to ``s*`` with zero shear traction;
    elsewhere the free surface holds. Each listed body must start on one side of the wall and
    needs a :class:`FreeSurface`.

    Attributes:
        axis: the coordinate the wall is normal to (0 or 1 in 2D, 0, 1 or 2 in 3D).
        position: the wall's coordinate [cm].
        bodies: indices of the bodies that may touch it.
        tolerance: gap [spacings] below which a surface counts as touching, measured as for
            :class:`Contact` to the body's mirror image in the wall (twice the distance to the
            wall), so that a body on the wall moves as each of two mirrored bodies meeting
            head-on.
        face_bound: ``"cell"`` (default) or ``"lattice"``, as for :class:`Contact`.
    """

    kind = "rigid_wall"

    axis: int = 1
    position: float = 0.0
    bodies: Sequence[int] = (0,)
    tolerance: float = 0.05
    face_bound: str = "cell"

    def side(self, body) -> int:
        """+1 when ``body`` lies on the side ``x[axis] > position``, -1 on the other."""
        y = body.lattice.stress_positions[:, self.axis]
        return 1 if float(np.mean(y)) > float(self.position) else -1

    def validate(self, where: str, bodies: list, conditions=()):
        dim = bodies[0].lattice.dim
        if isinstance(self.axis, bool) or not isinstance(self.axis, (int, np.integer)) or not 0 <= self.axis < dim:
            raise SceneError(f"{where}.axis", f"must be an integer axis 0..{dim - 1} of the {dim}D bodies "
                                              f"(got {self.axis!r})")
        try:
            position = float(self.position)
        except (TypeError, ValueError):
            raise SceneError(f"{where}.position", f"must be a number (got {self.position!r})") from None
        if not math.isfinite(position):
            raise SceneError(f"{where}.position", f"must be finite (got {self.position!r})")
        if not 0 < _positive(self.tolerance, f"{where}.tolerance") < 1:
            raise SceneError(f"{where}.tolerance", f"must be in (0, 1) spacings (got {self.tolerance})")
        ids = _contact_bodies(self.bodies, f"{where}.bodies", bodies, conditions, "a rigid wall", allow_3d=True)
        if not ids or len(set(ids)) != len(ids):
            raise SceneError(f"{where}.bodies", f"must list each body once, at least one (got {list(self.bodies)})")
        _face_bound(self, where, bodies, conditions)
        for b in ids:
            lat = bodies[b].lattice
            side = self.side(bodies[b])
            y = np.concatenate([lat.stress_positions[:, self.axis], lat.motion_positions[:, self.axis]])
            past = side * (y - position) < -self.tolerance * lat.spacing
            if past.any():
                raise SceneError(f"{where}.position", f"body {b} lies on both sides of the wall x[{self.axis}] = "
                                                      f"{position} cm ({int(past.sum())} particles behind it)")

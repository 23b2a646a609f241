"""Frictionless contact between the surfaces of bodies (:mod:`wsph.kernels.contact`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .base import Condition, SceneError, _positive, register


def _contact_bodies(listed, name: str, bodies: list, conditions, what: str, allow_3d: bool = False) -> list[int]:
    """The body indices of a contact condition (``Contact``, ``RigidWall``), checked: integers
    naming existing 2D bodies with surface loops (or, with ``allow_3d``, 3D bodies), each with a
    :class:`FreeSurface`."""
    try:
        listed = list(listed)
    except TypeError:
        raise SceneError(name, f"must be a sequence of body indices (got {listed!r})") from None
    if any(isinstance(b, bool) or not isinstance(b, (int, np.integer)) for b in listed):
        raise SceneError(name, f"must be integer body indices (got {listed!r})")
    ids = [int(b) for b in listed]
    free = {int(c.body) for c in conditions if getattr(c, "kind", None) == "free_surface"}
    for b in ids:
        if not 0 <= b < len(bodies):
            raise SceneError(name, f"no body {b} (scene has {len(bodies)})")
        lat = bodies[b].lattice
        if allow_3d and lat.dim == 3:
            pass
        elif lat.dim != 2 or not lat.boundary_loops:
            raise SceneError(name, f"body {b}: {what} needs a 2D lattice with boundary_loops "
                                   "(build it with wsph.lattice.grid_lattice)")
        if b not in free:
            raise SceneError(name, f"body {b} needs a FreeSurface condition too "
                                   f"({what} replaces it only where the surfaces touch)")
    return ids


#: the bounds a stretched contact face may be held to (:func:`wsph.kernels.contact_face.face_gradient_vector`)
FACE_BOUNDS = ("cell", "lattice")


def _face_bound(condition, where: str, bodies: list, conditions) -> None:
    """``condition.face_bound`` checked: one of :data:`FACE_BOUNDS`, ``"lattice"`` only for 2D
    bodies (3D faces have no polylines), and the same for every ``Contact`` / ``RigidWall``
    that lists one of its bodies (a face particle has one bound)."""
    if not isinstance(condition.face_bound, str) or condition.face_bound not in FACE_BOUNDS:
        raise SceneError(f"{where}.face_bound", f"must be one of {FACE_BOUNDS} (got {condition.face_bound!r})")
    mine = {int(b) for b in condition.bodies}
    if condition.face_bound == "lattice" and any(bodies[b].lattice.dim != 2 for b in mine):
        raise SceneError(f"{where}.face_bound", "'lattice' needs 2D bodies (a 3D face vector is fixed at 2 / h)")
    for k, other in enumerate(conditions):
        if other is condition or getattr(other, "kind", None) not in ("contact", "rigid_wall"):
            continue
        shared = mine & {int(b) for b in other.bodies}
        if shared and getattr(other, "face_bound", "cell") != condition.face_bound:
            raise SceneError(f"{where}.face_bound", f"{condition.face_bound!r} differs from "
                                                    f"boundary_conditions[{k}].face_bound = {other.face_bound!r}, "
                                                    f"which lists body {min(shared)} too (one bound per body)")


@register
@dataclass
class Contact(Condition):
    """Frictionless contact between the surfaces of two or more bodies (2D: planar or RZ; 3D
    planar with meshless normals, :func:`wsph.kernels.contact.contact_detect_3d`).

    Surface stress particles of each listed body are matched every step with the nearest
    surface segment of another listed body (:mod:`wsph.kernels.contact`); where the gap is
    closed (or closes within the step) and the acoustic Riemann normal stress
    ``s* = (z_B s_A + z_A s_B + z_A z_B (u_B - u_A)) / (z_A + z_B)`` (``z = rho c``) is
    compressive, the particle's normal velocity is set to
    ``u* = (z_A u_A + z_B u_B + beta (s_B - s_A)) / (z_A + z_B)`` (the stress term relaxed,
    ``beta <= 1``; plus the gap correction that closes a remaining gap at the end of the step)
    and its normal traction to ``s*``, with zero shear traction. Elsewhere, and as soon as
    ``s*`` would be tensile, the free surface holds. After each step's drift a keep-out puts
    every particle (motion or stress) found inside another listed body back onto its surface,
    with an inelastic, momentum-conserving normal impulse between a pushed motion particle and
    the other body's nearest one; the kinetic energy it takes is the energy budget's
    ``contact_absorbed``. Every listed body needs a :class:`FreeSurface`.

    Attributes:
        bodies: indices of the bodies that may touch (at least two).
        tolerance: gap [spacings] below which a surface counts as closed.
        search_scale: partner search radius [spacings].
        face_bound: how far a stretched face counts (2D, the face vector ``e' = -(A / V) n`` of
            :func:`wsph.kernels.contact_face.face_gradient_vector`): ``"cell"`` (default)
            ``|e'| <= 2 / h``, the undeformed half cell's value, at which a body at rest sits (its
            round-off grows there by 1.12-1.14 per step); ``"lattice"`` each face segment counts
            its length up to its length ``l0`` in the body's lattice and ``l0 (2 - l0 / l)``
            beyond (smooth at ``l0``; compression is not bounded): bodies at rest stay at rest,
            and the dynamic checks move (docs/contact.md). The same for every condition that
            lists a body.
    """

    kind = "contact"

    bodies: Sequence[int] = (0, 1)
    tolerance: float = 0.05
    search_scale: float = 2.0
    face_bound: str = "cell"

    def validate(self, where: str, bodies: list, conditions=()):
        ids = _contact_bodies(self.bodies, f"{where}.bodies", bodies, conditions, "contact", allow_3d=True)
        if len(set(ids)) < 2:
            raise SceneError(f"{where}.bodies", f"needs at least two different bodies (got {list(self.bodies)})")
        if not 0 < _positive(self.tolerance, f"{where}.tolerance") < 1:
            raise SceneError(f"{where}.tolerance", f"must be in (0, 1) spacings (got {self.tolerance})")
        if _positive(self.search_scale, f"{where}.search_scale") < 1.0:
            raise SceneError(f"{where}.search_scale", f"must be >= 1 spacing (got {self.search_scale})")
        _face_bound(self, where, bodies, conditions)

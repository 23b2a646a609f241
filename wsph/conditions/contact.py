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
    """

    kind = "contact"

    bodies: Sequence[int] = (0, 1)
    tolerance: float = 0.05
    search_scale: float = 2.0

    def validate(self, where: str, bodies: list, conditions=()):
        ids = _contact_bodies(self.bodies, f"{where}.bodies", bodies, conditions, "contact", allow_3d=True)
        if len(set(ids)) < 2:
            raise SceneError(f"{where}.bodies", f"needs at least two different bodies (got {list(self.bodies)})")
        if not 0 < _positive(self.tolerance, f"{where}.tolerance") < 1:
            raise SceneError(f"{where}.tolerance", f"must be in (0, 1) spacings (got {self.tolerance})")
        if _positive(self.search_scale, f"{where}.search_scale") < 1.0:
            raise SceneError(f"{where}.search_scale", f"must be >= 1 spacing (got {self.search_scale})")

"""Boundary conditions as data: one module per condition, each registering its class by ``kind``
(:func:`wsph.conditions.base.register`); importing a module here is its registration.

* :class:`ReflectingPlane` / :func:`SymmetryAxis` (``reflecting_plane.py``): symmetry planes, the RZ axis.
* :class:`FreeSurface` (``free_surface.py``): ``sigma n = 0`` on a body's surface.
* :class:`FixedVelocity` (``fixed_velocity.py``): prescribed velocity components.
* :class:`Contact` (``contact.py``): frictionless contact between bodies.
* :class:`RigidWall` (``rigid_wall.py``): a rigid frictionless wall bodies may touch and leave.
* :class:`Traction` (``traction.py``): a prescribed traction ``sigma n = t`` on surface particles.

What a condition provides (``kind``, ``validate``, ``stages``, ``describe`` and the hooks the
particle sets are built from): :mod:`wsph.conditions.base`.
"""

from .base import REGISTRY, Condition, register
from .reflecting_plane import ReflectingPlane, SymmetryAxis
from .free_surface import FreeSurface
from .fixed_velocity import FixedVelocity
from .contact import Contact
from .rigid_wall import RigidWall
from .traction import Traction

__all__ = ["REGISTRY", "Condition", "register", "ReflectingPlane", "SymmetryAxis", "FreeSurface", "FixedVelocity",
           "Contact", "RigidWall", "Traction"]

"""What every boundary condition provides, and the condition registry.

A condition (an entry of :attr:`wsph.scene.Scene.boundary_conditions`) is a dataclass deriving
from :class:`Condition`, registered by its ``kind`` with :func:`register` in its own module
(``wsph/conditions/__init__.py`` imports the modules, which is the registration). It has:

* ``kind``: its name (``"reflecting_plane"``, ``"free_surface"``, ``"fixed_velocity"``,
  ``"contact"``, ``"rigid_wall"``, ``"traction"``); :meth:`wsph.scene.Scene.conditions` selects
  a scene's conditions by it, so no code outside a condition's module tests its type;
* ``validate(where, bodies, conditions)``: checks its fields (``conditions``: the scene's whole
  list, for conditions that need another, as contact needs a free surface);
* ``stages(ctx) -> list[Stage]``: its stages at the step's "boundary stress" point (after the
  surface-stress projection, before the drift; default none); a condition whose stage needs
  another stage's arrays names it in ``stage_links`` and takes it as a keyword argument
  (``stages(ctx, fit=...)``), as stage constructors take their links;
* ``describe() -> dict``: its kind and parameters, written with a run's state so that a
  restart can tell whether the conditions changed;
* the hooks the particle sets are built from (:mod:`wsph.state`), each a no-op by default:
  :meth:`prescribe_velocity` (prescribed-velocity bits and values), :meth:`mark_planes` /
  :meth:`mark_surface` (the stress constraints of symmetry planes and free surfaces),
  :meth:`mirrored_particles` (particles whose neighbourhood a mirror image completes, so they
  need no extra support layer) and :meth:`prescribed_stress_particles`.

Units: cm, g, us (velocity cm/us, stress Mbar).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..validation import SceneError, _positive  # noqa: F401  (re-exported for the condition modules)

#: registered condition classes by kind
REGISTRY: dict[str, type] = {}


def register(cls):
    """Class decorator: record ``cls`` under its ``kind``."""
    kind = cls.kind
    if kind in REGISTRY and REGISTRY[kind] is not cls:
        raise ValueError(f"kind: a condition of kind {kind!r} is registered already ({REGISTRY[kind].__name__})")
    REGISTRY[kind] = cls
    return cls


def _plain(value):
    """A JSON-friendly form of a condition parameter (callables by name: their values cannot be compared)."""
    if callable(value):
        return f"callable {getattr(value, '__qualname__', type(value).__name__)}"
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


class Condition:
    """Base of the boundary conditions (module docstring)."""

    kind = "condition"

    #: names of the step's stages that :meth:`stages` takes as keyword arguments (``"fit"``: the
    #: :class:`wsph.stages.FitGeometry`); the step builder passes them. Empty: ``stages(ctx)``.
    stage_links: tuple = ()

    def validate(self, where: str, bodies: list, conditions=()):  # pragma: no cover - interface
        raise NotImplementedError

    def stages(self, ctx) -> list:
        """Stages run at the step's boundary-stress point (none by default)."""
        return []

    def describe(self) -> dict:
        """``{"kind": ..., <field>: <value>, ...}`` with plain (JSON) values."""
        out = {"kind": self.kind}
        for f in dataclasses.fields(self):
            out[f.name] = _plain(getattr(self, f.name))
        return out

    # ------------------------------------------------------------ hooks of the particle-set construction
    def prescribe_velocity(self, scene, particles: str, ranges, mask: np.ndarray, value: np.ndarray) -> None:
        """Set prescribed-velocity bits (``mask``, bit k: component k) and values (``value`` (n, 3)
        [cm/us]) of the ``particles`` set (``"stress"`` or ``"motion"``; ``ranges[b]`` is body b's
        slice)."""

    def prescribed_stress_particles(self, scene, ranges) -> np.ndarray:
        """Global indices of the stress particles whose velocity this condition prescribes as given
        values (not a symmetry's zero normal velocity): their neighbourhoods count as open."""
        return np.zeros(0, dtype=np.int64)

    def mark_planes(self, scene, ranges, shear: np.ndarray):
        """Set the shear-free bits of the stress particles on a symmetry plane; return the (n,) int32
        flags of the particles on it, or ``None`` for a condition that is no plane."""
        return None

    def mark_surface(self, scene, ranges, on_planes: list, free: np.ndarray, prev: np.ndarray,
                     nxt: np.ndarray) -> None:
        """Flag free-surface stress particles (``free``) and, in 2D, their neighbours along the surface
        (``prev``/``nxt``), given the particles on each plane (``on_planes``, from :meth:`mark_planes`)."""

    def mirrored_particles(self, body) -> np.ndarray:
        """Indices of ``body``'s stress particles whose neighbourhood the mirror image in this condition
        completes (empty by default)."""
        return np.zeros(0, dtype=np.int64)

"""The material registry and what every material class provides.

A *material* (what :attr:`wsph.scene.Body.material` holds) is a dataclass with

* ``validate(where)``: checks its fields, raising :class:`wsph.validation.SceneError` on the
  dotted field name (``bodies[0].material.gamma``);
* ``stages(ctx, body) -> list[Stage]``: the stages that update its stress particles' energy,
  pressure, sound speed and stress (EOS, strength) for body ``body``, in step order; the step
  calls it, in body order, where the EOS stages run (after continuity).

Equations of state inside a :class:`~wsph.materials.solid.Solid` (``MieGruneisen``,
``LinearEOS``) and strength models have ``validate`` and ``stages`` too. Every class is
registered by name with :func:`register` in its own module; ``wsph/materials/__init__.py``
imports the modules, which is the registration.

Units (as everywhere in wsph): cm, g, us, so stress and moduli are in Mbar (1 Mbar = 100 GPa
= 1e5 MPa), density g/cc, speed cm/us (1 cm/us = 10 km/s), specific energy Mbar cc/g
(1 Mbar cc/g = 1e8 J/kg), specific heat Mbar cc/(g K) (1 J/(kg K) = 1e-8 Mbar cc/(g K)),
strain rate 1/us (1/s = 1e-6 /us).
"""

from __future__ import annotations

from ..validation import SceneError, _positive  # noqa: F401  (re-exported for the model modules)

#: Fraction of plastic work that becomes heat (Taylor & Quinney, Proc. R. Soc. A 143, 1934).
TAYLOR_QUINNEY = 0.9

MPA = 1.0e-5  #: 1 MPa in Mbar
GPA = 1.0e-2  #: 1 GPa in Mbar
J_PER_KG_K = 1.0e-8  #: 1 J/(kg K) in Mbar cc/(g K)
PER_SECOND = 1.0e-6  #: 1/s in 1/us

#: registered classes by role ("material", "eos", "strength"), then by name
REGISTRY: dict[str, dict[str, type]] = {"material": {}, "eos": {}, "strength": {}}


def register(role: str, name: str):
    """Class decorator: record ``cls`` as the ``role`` model called ``name``."""
    if role not in REGISTRY:
        raise ValueError(f"role: must be one of {sorted(REGISTRY)} (got {role!r})")

    def add(cls):
        if name in REGISTRY[role] and REGISTRY[role][name] is not cls:
            raise ValueError(f"name: a {role} called {name!r} is registered already")
        REGISTRY[role][name] = cls
        cls.registry_name = name
        return cls

    return add


def registered(role: str) -> tuple:
    """The classes registered for ``role``, in registration order."""
    return tuple(REGISTRY[role].values())


def _check_elastic_yield(model, where: str):
    """Checks what every hardening model with a filled-in shear modulus needs: ``shear_modulus``
    set (:func:`wsph.materials.elastic_solid` fills it in) and > 0, ``yield_stress`` > 0 [Mbar]."""
    if model.shear_modulus is None:
        raise SceneError(f"{where}.shear_modulus", "must be set (or build the solid with elastic_solid(E=, nu=))")
    _positive(model.shear_modulus, f"{where}.shear_modulus")
    _positive(model.yield_stress, f"{where}.yield_stress")

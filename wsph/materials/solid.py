"""A solid material: an equation of state plus an optional strength model.

* :class:`Solid`: ``eos`` (a registered EOS: :class:`~wsph.materials.mie_gruneisen.MieGruneisen`,
  :class:`~wsph.materials.linear_eos.LinearEOS`) + ``strength`` (a registered strength model, or
  ``None``: a strengthless, fluid-like solid).
* :func:`elastic_moduli`: ``(K, G)`` from ``E`` and ``nu`` (``K = E / (3 (1 - 2 nu))``,
  ``G = E / (2 (1 + nu))``) or from ``K`` and ``G``; :func:`elastic_solid` builds a
  :class:`Solid` from those constants (linear bulk EOS plus a strength model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .base import SceneError, _positive, register, registered
from .linear_eos import LinearEOS
from .mie_gruneisen import MieGruneisen
from .perfect_plasticity import ElasticPerfectlyPlastic
from .johnson_cook import JohnsonCook
from .linear_hardening import LinearHardening
from .power_law_hardening import PowerLawHardening


@register("material", "solid")
@dataclass
class Solid:
    """A solid material: an equation of state and a strength model (or ``None``).

    Attributes:
        eos: :class:`MieGruneisen` or :class:`LinearEOS`.
        strength: :class:`ElasticPerfectlyPlastic`, :class:`JohnsonCook`, :class:`LinearHardening`,
            :class:`PowerLawHardening` or ``None``.
        name: label.
        source: where the numbers come from (free text, for tables and reports).
    """

    eos: MieGruneisen | LinearEOS
    strength: ElasticPerfectlyPlastic | JohnsonCook | LinearHardening | PowerLawHardening | None = None
    name: str = "solid"
    source: str = ""

    def validate(self, where: str):
        if not isinstance(self.eos, registered("eos")):
            raise SceneError(f"{where}.eos", f"must be a {_names('eos', ' or ')} (got {type(self.eos).__name__})")
        self.eos.validate(f"{where}.eos")
        if self.strength is not None:
            if not isinstance(self.strength, registered("strength")):
                raise SceneError(f"{where}.strength", f"must be {_names('strength', ', ')} or None "
                                                      f"(got {type(self.strength).__name__})")
            self.strength.validate(f"{where}.strength")

    @property
    def shear_modulus(self) -> float:
        return 0.0 if self.strength is None else float(self.strength.shear_modulus)

    def longitudinal_speed(self, rho=None) -> float:
        """``c_L = sqrt((K + 4G/3)/rho)`` [cm/us] at the reference state (1D-strain wave speed)."""
        rho = self.eos.rho0 if rho is None else rho
        return math.sqrt((self.eos.bulk_modulus + 4.0 * self.shear_modulus / 3.0) / rho)

    def stages(self, ctx, body: int) -> list:
        """Strength (if any), then the EOS with the energy update: the deviatoric work the strength
        stage leaves is added to the energy by the EOS stage, which assembles ``-p I + S``."""
        out = self.strength.stages(ctx, body) if self.strength is not None else []
        return out + self.eos.stages(ctx, body)


def _names(role: str, sep: str) -> str:
    return sep.join(c.__name__ for c in registered(role))


def elastic_moduli(E=None, nu=None, K=None, G=None, where: str = "material") -> tuple[float, float]:
    """``(K, G)`` [Mbar] from Young's modulus ``E`` [Mbar] and Poisson's ratio ``nu``, or from ``K``, ``G``.

    Isotropic linear elasticity: ``K = E / (3 (1 - 2 nu))``, ``G = E / (2 (1 + nu))``; ``nu``
    must lie in (-1, 0.5) so both are positive. Give exactly one pair; errors name the field
    (``where.E``, ``where.nu``, ...).
    """
    young = E is not None or nu is not None
    bulk = K is not None or G is not None
    if young and bulk:
        raise SceneError(f"{where}.E", "give either E and nu or K and G, not both")
    if young:
        if E is None:
            raise SceneError(f"{where}.E", "must be given with nu")
        if nu is None:
            raise SceneError(f"{where}.nu", "must be given with E")
        e = _positive(E, f"{where}.E")
        try:
            poisson = float(nu)
        except (TypeError, ValueError):
            raise SceneError(f"{where}.nu", f"must be a number (got {nu!r})") from None
        if not (math.isfinite(poisson) and -1.0 < poisson < 0.5):
            raise SceneError(f"{where}.nu", f"must lie in (-1, 0.5) (got {nu!r})")
        return e / (3.0 * (1.0 - 2.0 * poisson)), e / (2.0 * (1.0 + poisson))
    if K is None:
        raise SceneError(f"{where}.K", "must be given (with G), or give E and nu")
    if G is None:
        raise SceneError(f"{where}.G", "must be given with K")
    return _positive(K, f"{where}.K"), _positive(G, f"{where}.G")


def elastic_solid(rho0, *, E=None, nu=None, K=None, G=None, strength=None, name: str = "solid",
                  source: str = "", where: str = "material") -> Solid:
    """A :class:`Solid` from engineering constants: density, elastic constants, a strength model.

    The bulk response is linear (:class:`LinearEOS`, ``p = K eta``). Give ``E`` [Mbar] and
    ``nu``, or ``K`` and ``G`` [Mbar] (:func:`elastic_moduli`). ``strength`` (optional) gets
    its ``shear_modulus`` (and for :class:`LinearHardening` its ``young_modulus``) filled in
    from these constants when unset; a value already set must agree (within 1e-12).

    Example, the copper of the Taylor benchmark (1 GPa = 0.01 Mbar)::

        elastic_solid(8.93, E=1.17, nu=0.35, strength=LinearHardening(0.004, tangent_modulus=0.001))
    """
    bulk, shear = elastic_moduli(E=E, nu=nu, K=K, G=G, where=where)
    young = 9.0 * bulk * shear / (3.0 * bulk + shear)
    if strength is not None:
        for field, value in (("shear_modulus", shear), ("young_modulus", young)):
            if not hasattr(strength, field):
                continue
            old = getattr(strength, field)
            if old is None:
                setattr(strength, field, value)
            elif not (isinstance(old, (int, float)) and abs(float(old) - value) <= 1e-12 * value):
                raise SceneError(f"{where}.strength.{field}", f"is {old!r} but the elastic constants give {value!r}")
    solid = Solid(LinearEOS(rho0=rho0, bulk_modulus=bulk, name=name), strength, name=name, source=source)
    solid.validate(where)
    return solid

"""von Mises plasticity with linear isotropic hardening, ``Y = Y0 + H eps_p`` (kernels:
:mod:`wsph.kernels.strength`, whose radial return is exact for it).

The plastic modulus ``H = E E_t / (E - E_t)`` follows from the tangent modulus ``E_t`` (slope of
the uniaxial stress-strain curve past yield) and Young's modulus ``E``, since past yield
``d(eps) = d(sigma)/E + d(eps_p)``, so ``1/E_t = 1/E + 1/H``. No rate or thermal terms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import SceneError, _check_elastic_yield, _positive, register


@register("strength", "linear_hardening")
@dataclass
class LinearHardening:
    """von Mises plasticity with linear isotropic hardening: ``Y = Y0 + H eps_p``.

    ``H`` is the plastic modulus (slope of the flow stress against the equivalent plastic
    strain). Engineers usually quote the tangent modulus ``E_t`` instead, the slope of the
    uniaxial stress-strain curve past yield; since the total strain is elastic plus plastic,
    ``1/E_t = 1/E + 1/H``, i.e. ``H = E E_t / (E - E_t)`` (needs Young's modulus E and
    ``0 <= E_t < E``). Give ``tangent_modulus`` (with ``young_modulus``) or ``plastic_modulus``.
    The uniaxial curve is then ``sigma = E eps`` up to ``Y0`` and ``Y0 + E_t (eps - Y0/E)``
    beyond. The kernel's radial return is the exact (consistent) one for this model:
    ``d eps_p = (q* - Y(eps_p)) / (3 G + H)``.

    Attributes:
        yield_stress: Y0 [Mbar].
        tangent_modulus: E_t [Mbar] (or None when ``plastic_modulus`` is given).
        plastic_modulus: H [Mbar] (or None when ``tangent_modulus`` is given).
        shear_modulus: G [Mbar] (:func:`elastic_solid` fills it in from E and nu).
        young_modulus: E [Mbar], needed with ``tangent_modulus`` (:func:`elastic_solid` fills it in).
    """

    yield_stress: float
    tangent_modulus: float | None = None
    plastic_modulus: float | None = None
    shear_modulus: float | None = None
    young_modulus: float | None = None
    name: str = "linear hardening"

    def validate(self, where: str):
        _check_elastic_yield(self, where)
        if (self.tangent_modulus is None) == (self.plastic_modulus is None):
            raise SceneError(f"{where}.tangent_modulus", "give exactly one of tangent_modulus and plastic_modulus")
        if self.plastic_modulus is not None:
            _positive(self.plastic_modulus, f"{where}.plastic_modulus", allow_zero=True)
            return
        et = _positive(self.tangent_modulus, f"{where}.tangent_modulus", allow_zero=True)
        if self.young_modulus is None:
            raise SceneError(f"{where}.young_modulus", "must be set to turn tangent_modulus into the plastic modulus "
                                                      "(or build the solid with elastic_solid(E=, nu=))")
        e = _positive(self.young_modulus, f"{where}.young_modulus")
        if et >= e:
            raise SceneError(f"{where}.tangent_modulus", f"must be < young_modulus = {e} Mbar (got {self.tangent_modulus})")

    @property
    def hardening_modulus(self) -> float:
        """The plastic modulus H [Mbar]: ``plastic_modulus``, or ``E E_t / (E - E_t)``."""
        if self.plastic_modulus is not None:
            return float(self.plastic_modulus)
        e, et = float(self.young_modulus), float(self.tangent_modulus)
        return e * et / (e - et)

    def flow_stress(self, plastic_strain=0.0, strain_rate=0.0, temperature=None):
        """``Y0 + H eps_p`` [Mbar]."""
        eps = np.maximum(np.asarray(plastic_strain, dtype=np.float64), 0.0)
        return self.yield_stress + self.hardening_modulus * eps + 0.0 * np.asarray(strain_rate, dtype=np.float64)

    def uniaxial_stress(self, strain, young_modulus=None):
        """The monotonic uniaxial-stress curve ``sigma(eps)`` [Mbar] of this model (tension positive)."""
        e = float(self.young_modulus if young_modulus is None else young_modulus)
        eps = np.asarray(strain, dtype=np.float64)
        eps_yield = self.yield_stress / e
        tangent = e * self.hardening_modulus / (e + self.hardening_modulus)
        mag = np.where(np.abs(eps) <= eps_yield, e * np.abs(eps), self.yield_stress + tangent * (np.abs(eps) - eps_yield))
        return np.sign(eps) * mag

    def kernel_parameters(self) -> list:
        """The strength kernel's ``A, B, n, C, m, T_room, T_melt, rate0, beta/c_v, H``: Johnson-Cook with
        ``n = 1`` and no rate or temperature terms, and the hardening modulus for the exact return."""
        h = self.hardening_modulus
        return [self.yield_stress, h, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, h]

    def stages(self, ctx, body: int) -> list:
        """The deviatoric update of body ``body`` (:class:`wsph.stages.StrengthStage`)."""
        from ..stages import StrengthStage

        return [StrengthStage(ctx, body)]

"""von Mises plasticity with power-law isotropic hardening, ``Y = Y0 + B eps_p^n``, no rate or
thermal terms (kernels: :mod:`wsph.kernels.strength`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import _check_elastic_yield, _positive, register


@register("strength", "power_law_hardening")
@dataclass
class PowerLawHardening:
    """von Mises plasticity with power-law isotropic hardening: ``Y = Y0 + B eps_p^n``.

    Johnson-Cook without its rate and thermal factors (and without their constants). The
    radial return is explicit in the hardening (flow stress at the start of the step).

    Attributes:
        yield_stress: Y0 [Mbar].
        B: hardening coefficient [Mbar].
        n: hardening exponent, > 0.
        shear_modulus: G [Mbar] (:func:`elastic_solid` fills it in from the elastic constants).
    """

    yield_stress: float
    B: float
    n: float
    shear_modulus: float | None = None
    name: str = "power-law hardening"

    def validate(self, where: str):
        _check_elastic_yield(self, where)
        _positive(self.B, f"{where}.B", allow_zero=True)
        _positive(self.n, f"{where}.n")

    def flow_stress(self, plastic_strain=0.0, strain_rate=0.0, temperature=None):
        """``Y0 + B eps_p^n`` [Mbar]."""
        eps = np.maximum(np.asarray(plastic_strain, dtype=np.float64), 0.0)
        return self.yield_stress + self.B * eps ** self.n + 0.0 * np.asarray(strain_rate, dtype=np.float64)

    def kernel_parameters(self) -> list:
        """The strength kernel's ``A, B, n, C, m, T_room, T_melt, rate0, beta/c_v, H`` (``H = 0``: explicit
        return in the hardening)."""
        return [self.yield_stress, self.B, self.n, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0]

    def stages(self, ctx, body: int) -> list:
        """The deviatoric update of body ``body`` (:class:`wsph.stages.StrengthStage`)."""
        from ..stages import StrengthStage

        return [StrengthStage(ctx, body)]

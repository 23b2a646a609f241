"""Elastic-perfectly plastic strength: constant shear modulus, von Mises yield stress ``Y``
(kernels: :mod:`wsph.kernels.strength`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import _positive, register


@register("strength", "perfect_plasticity")
@dataclass
class ElasticPerfectlyPlastic:
    """Hypoelastic deviatoric response (Jaumann rate) with von Mises perfect plasticity.

    Attributes:
        shear_modulus: G [Mbar].
        yield_stress: Y [Mbar], the von Mises limit ``sqrt(3/2 S:S) <= Y``.
    """

    shear_modulus: float
    yield_stress: float
    name: str = "elastic-perfectly plastic"

    def validate(self, where: str):
        _positive(self.shear_modulus, f"{where}.shear_modulus")
        _positive(self.yield_stress, f"{where}.yield_stress")

    def flow_stress(self, plastic_strain=0.0, strain_rate=0.0, temperature=None):
        """Y [Mbar], whatever the state."""
        return np.full(np.broadcast(np.asarray(plastic_strain), np.asarray(strain_rate)).shape, float(self.yield_stress))

    def kernel_parameters(self) -> list:
        """The strength kernel's ``A, B, n, C, m, T_room, T_melt, rate0, beta/c_v, H``: ``Y = A``, no
        hardening, no rate or temperature dependence."""
        return [self.yield_stress, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0]

    def stages(self, ctx, body: int) -> list:
        """The deviatoric update of body ``body`` (:class:`wsph.stages.StrengthStage`)."""
        from ..stages import StrengthStage

        return [StrengthStage(ctx, body)]

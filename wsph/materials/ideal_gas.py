"""Ideal gas, ``p = (gamma - 1) rho e`` (kernels: :mod:`wsph.kernels.eos_ideal_gas`)."""

from __future__ import annotations

from dataclasses import dataclass

from .base import SceneError, _positive, register


@register("material", "ideal_gas")
@dataclass
class IdealGas:
    """Ideal gas, ``p = (gamma - 1) rho e``."""

    gamma: float = 5.0 / 3.0
    name: str = "ideal gas"

    def validate(self, where: str):
        g = _positive(self.gamma, f"{where}.gamma")
        if g <= 1.0:
            raise SceneError(f"{where}.gamma", f"must be > 1 (got {self.gamma})")

    def stages(self, ctx, body: int) -> list:
        """The energy update and ideal-gas state of body ``body``'s stress particles."""
        from ..stages import IdealGasStage

        return [IdealGasStage(ctx, body)]

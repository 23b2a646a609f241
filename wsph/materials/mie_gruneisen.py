"""Mie-Grueneisen EOS on a linear ``Us = c0 + s up`` Hugoniot (kernels: :mod:`wsph.kernels.eos_mie_gruneisen`).

``eta = 1 - rho0/rho``, ``p_H = rho0 c0^2 eta / (1 - s eta)^2`` in compression and
``rho0 c0^2 eta`` in tension, ``p = p_H (1 - Gamma0 eta / 2) + Gamma0 rho0 e`` (so
``Gamma rho = Gamma0 rho0``), docs/method.md section 4. The numpy methods are the reference
formulas the kernels implement; tests compare the two.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import _positive, register


@register("eos", "mie_gruneisen")
@dataclass
class MieGruneisen:
    """Mie-Grueneisen EOS on a linear Us-up Hugoniot, with a linear tension branch.

    Attributes:
        rho0: reference density [g/cc].
        c0: bulk sound speed at the reference state [cm/us] (intercept of Us-up).
        s: slope of the Us-up line (dimensionless), 0 <= s.
        gamma0: Grueneisen coefficient at the reference state (dimensionless).
    """

    rho0: float
    c0: float
    s: float
    gamma0: float
    name: str = "Mie-Grueneisen"

    #: The compression term diverges at eta = 1/s; kernels and formulas clamp eta here (x 1/s).
    ETA_LIMIT = 0.95

    def validate(self, where: str):
        _positive(self.rho0, f"{where}.rho0")
        _positive(self.c0, f"{where}.c0")
        _positive(self.s, f"{where}.s", allow_zero=True)
        _positive(self.gamma0, f"{where}.gamma0", allow_zero=True)

    @property
    def bulk_modulus(self) -> float:
        """``K = rho0 c0^2`` [Mbar] at the reference state."""
        return self.rho0 * self.c0 ** 2

    def eta(self, rho):
        eta = 1.0 - self.rho0 / np.asarray(rho, dtype=np.float64)
        if self.s > 0:
            eta = np.minimum(eta, self.ETA_LIMIT / self.s)
        return eta

    def hugoniot_pressure(self, rho):
        """Reference-curve pressure ``p_H(rho)`` [Mbar] (tension branch linear in eta)."""
        eta = self.eta(rho)
        k = self.bulk_modulus
        return np.where(eta > 0, k * eta / (1.0 - self.s * eta) ** 2, k * eta)

    def hugoniot_energy(self, rho):
        """Specific energy on the Hugoniot from the reference state [Mbar cc/g]:
        ``e_H = p_H (1/rho0 - 1/rho) / 2 = p_H eta / (2 rho0)`` (Rankine-Hugoniot, p0 = e0 = 0)."""
        return self.hugoniot_pressure(rho) * self.eta(rho) / (2.0 * self.rho0)

    def pressure(self, rho, e):
        """``p(rho, e)`` [Mbar]."""
        eta = self.eta(rho)
        return self.hugoniot_pressure(rho) * (1.0 - 0.5 * self.gamma0 * eta) + self.gamma0 * self.rho0 * np.asarray(e)

    def sound_speed_squared(self, rho, e):
        """``c^2 = dp/drho|_e + p/rho^2 dp/de|_rho`` [cm^2/us^2] (not floored)."""
        rho = np.asarray(rho, dtype=np.float64)
        eta = self.eta(rho)
        k, s, g = self.bulk_modulus, self.s, self.gamma0
        ph = self.hugoniot_pressure(rho)
        dph = np.where(eta > 0, k * (1.0 + s * eta) / (1.0 - s * eta) ** 3, k)
        da = dph * (1.0 - 0.5 * g * eta) - 0.5 * g * ph
        p = self.pressure(rho, e)
        return (self.rho0 / rho ** 2) * da + p * g * self.rho0 / rho ** 2

    def stages(self, ctx, body: int) -> list:
        """The energy update and Mie-Grueneisen state of body ``body``'s stress particles."""
        from ..stages import MieGruneisenStage

        return [MieGruneisenStage(ctx, body)]

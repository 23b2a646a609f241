"""The linear bulk response ``p = K eta``, ``eta = 1 - rho0/rho`` (the Mie-Grueneisen form
with ``s = 0``, ``Gamma0 = 0``, which is how the kernels run it).
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from .base import _positive, register
from .mie_gruneisen import MieGruneisen


@register("eos", "linear")
@dataclass
class LinearEOS:
    """Linear bulk response ``p = K eta`` with ``eta = 1 - rho0/rho``, in compression and tension.

    The energy does not enter the pressure (``Gamma0 = 0``). It is the Mie-Grueneisen model
    with ``s = 0`` and ``Gamma0 = 0`` and runs on the Mie-Grueneisen kernels with those
    parameters (``c0 = sqrt(K/rho0)``); this class exists so that a solid given by its elastic
    constants needs no Hugoniot.

    Attributes:
        rho0: reference density [g/cc].
        bulk_modulus: K [Mbar].
    """

    rho0: float
    bulk_modulus: float
    name: str = "linear bulk"

    ETA_LIMIT = MieGruneisen.ETA_LIMIT

    def validate(self, where: str):
        _positive(self.rho0, f"{where}.rho0")
        _positive(self.bulk_modulus, f"{where}.bulk_modulus")

    # the Mie-Grueneisen parameters the kernels take
    @property
    def c0(self) -> float:
        """Bulk sound speed ``sqrt(K/rho0)`` [cm/us]."""
        return math.sqrt(self.bulk_modulus / self.rho0)

    s = 0.0
    gamma0 = 0.0

    def as_mie_gruneisen(self) -> MieGruneisen:
        """The same model as a :class:`MieGruneisen` (``s = 0``, ``Gamma0 = 0``)."""
        return MieGruneisen(rho0=self.rho0, c0=self.c0, s=0.0, gamma0=0.0, name=self.name)

    def eta(self, rho):
        return 1.0 - self.rho0 / np.asarray(rho, dtype=np.float64)

    def hugoniot_pressure(self, rho):
        return self.bulk_modulus * self.eta(rho)

    def hugoniot_energy(self, rho):
        return self.hugoniot_pressure(rho) * self.eta(rho) / (2.0 * self.rho0)

    def pressure(self, rho, e=0.0):
        """``p = K eta`` [Mbar] (independent of e)."""
        return self.hugoniot_pressure(rho) + 0.0 * np.asarray(e, dtype=np.float64)

    def sound_speed_squared(self, rho, e=0.0):
        """``c^2 = dp/drho = K rho0 / rho^2`` [cm^2/us^2]."""
        rho = np.asarray(rho, dtype=np.float64)
        return self.bulk_modulus * self.rho0 / rho ** 2 + 0.0 * np.asarray(e, dtype=np.float64)

    def stages(self, ctx, body: int) -> list:
        """The Mie-Grueneisen stage with ``s = 0``, ``Gamma0 = 0`` (the kernels' form of this model)."""
        from ..stages import MieGruneisenStage

        return [MieGruneisenStage(ctx, body)]

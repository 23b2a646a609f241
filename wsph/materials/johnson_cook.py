"""Johnson-Cook strength (kernels: :mod:`wsph.kernels.strength`).

``Y = (A + B eps_p^n)(1 + C ln(max(rate/rate0, 1)))(1 - T*^m)`` with ``T* = (T - T_room)/(T_melt
- T_room)`` clamped to [0, 1]; the temperature rises from plastic work only, ``T = T_room +
beta W_p / c_v`` with the Taylor-Quinney fraction ``beta = 0.9`` (Taylor & Quinney 1934: about
90% of plastic work becomes heat). The rate is the equivalent total deviatoric strain rate
``sqrt(2/3 D':D')`` (explicit: no iteration on the plastic rate), floored at ``rate0`` so the
rate factor is >= 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import PER_SECOND, TAYLOR_QUINNEY, SceneError, _positive, register


@register("strength", "johnson_cook")
@dataclass
class JohnsonCook:
    """Johnson-Cook flow stress with Jaumann-rate elasticity and radial return.

    Attributes:
        shear_modulus: G [Mbar].
        A: yield stress at zero plastic strain [Mbar].
        B: strain-hardening coefficient [Mbar].
        n: strain-hardening exponent.
        C: strain-rate coefficient.
        m: thermal-softening exponent.
        T_room: room (reference) temperature [K].
        T_melt: melting temperature [K], > T_room.
        specific_heat: c_v [Mbar cc/(g K)] (1 J/(kg K) = 1e-8 Mbar cc/(g K)).
        eps_dot_ref: reference strain rate [1/us] (1/s = 1e-6 /us).
        taylor_quinney: fraction of plastic work that heats (0.9).
    """

    shear_modulus: float
    A: float
    B: float
    n: float
    C: float
    m: float
    T_room: float
    T_melt: float
    specific_heat: float
    eps_dot_ref: float = PER_SECOND
    taylor_quinney: float = TAYLOR_QUINNEY
    name: str = "Johnson-Cook"

    def validate(self, where: str):
        _positive(self.shear_modulus, f"{where}.shear_modulus")
        _positive(self.A, f"{where}.A")
        _positive(self.B, f"{where}.B", allow_zero=True)
        _positive(self.n, f"{where}.n")
        _positive(self.C, f"{where}.C", allow_zero=True)
        _positive(self.m, f"{where}.m")
        _positive(self.T_room, f"{where}.T_room")
        if _positive(self.T_melt, f"{where}.T_melt") <= float(self.T_room):
            raise SceneError(f"{where}.T_melt", f"must be > T_room = {self.T_room} K (got {self.T_melt})")
        _positive(self.specific_heat, f"{where}.specific_heat")
        _positive(self.eps_dot_ref, f"{where}.eps_dot_ref")
        if not 0.0 <= _positive(self.taylor_quinney, f"{where}.taylor_quinney", allow_zero=True) <= 1.0:
            raise SceneError(f"{where}.taylor_quinney", f"must be in [0, 1] (got {self.taylor_quinney})")

    def temperature(self, plastic_work):
        """T [K] from the specific plastic work W_p [Mbar cc/g]."""
        return self.T_room + self.taylor_quinney * np.asarray(plastic_work) / self.specific_heat

    def flow_stress(self, plastic_strain, strain_rate, temperature):
        """Y [Mbar] at equivalent plastic strain, equivalent strain rate [1/us], T [K]."""
        eps = np.maximum(np.asarray(plastic_strain, dtype=np.float64), 0.0)
        rate = np.maximum(np.asarray(strain_rate, dtype=np.float64) / self.eps_dot_ref, 1.0)
        t_star = np.clip((np.asarray(temperature) - self.T_room) / (self.T_melt - self.T_room), 0.0, 1.0)
        return (self.A + self.B * eps ** self.n) * (1.0 + self.C * np.log(rate)) * (1.0 - t_star ** self.m)

    def kernel_parameters(self) -> list:
        """The strength kernel's ``A, B, n, C, m, T_room, T_melt, rate0, beta/c_v, H`` (``H = 0``: the
        return is explicit in the hardening)."""
        return [self.A, self.B, self.n, self.C, self.m, self.T_room, self.T_melt, self.eps_dot_ref,
                self.taylor_quinney / self.specific_heat, 0.0]

    def stages(self, ctx, body: int) -> list:
        """The deviatoric update of body ``body`` (:class:`wsph.stages.StrengthStage`)."""
        from ..stages import StrengthStage

        return [StrengthStage(ctx, body)]

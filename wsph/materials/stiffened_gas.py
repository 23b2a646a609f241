"""Stiffened gas, ``p = (gamma - 1) rho e - gamma p_inf``: a liquid such as water under shock.

Equation of state, sound speed and specific energy (Saurel & Abgrall, J. Comput. Phys. 150,
1999, section 5 and their water-water shock tube, ``gamma = 4.4``, ``p_inf = 6e8 Pa``)::

    p(rho, e) = (gamma - 1) rho e - gamma p_inf          [Mbar]
    c^2       = gamma (p + p_inf) / rho                   [cm^2/us^2]
    e(rho, p) = (p + gamma p_inf) / ((gamma - 1) rho)     [Mbar cc/g]

It is linear in the energy, ``p = a(rho) + b(rho) e`` with ``a = -gamma p_inf`` and
``b = (gamma - 1) rho``, so the energy update is the shared one of
:func:`wsph.kernels.eos_energy.centred_energy_step` (time-centred on the pressure, solved
exactly); with ``p_inf = 0`` this is the ideal gas. The exact Riemann solution is
:func:`wsph.analytic.riemann_solution` with ``p_inf`` (the ideal-gas one in ``p + p_inf``).

This one file is the whole model: the dataclass (registered as ``"stiffened_gas"``), its Warp
functions and kernels, and its stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..kernels.eos_energy import (EnergyControls, centred_energy_step, energy_controls, step_viscous_heating,
                                  store_hydrostatic)
from ..kernels.views import MaterialState
from ..stages import Stage
from ..stages.strength import bind_material_stage
from .base import SceneError, _positive, register


# ---------------------------------------------------------------------------------------- the model
@register("material", "stiffened_gas")
@dataclass
class StiffenedGas:
    """Stiffened gas ``p = (gamma - 1) rho e - gamma p_inf``.

    Attributes:
        gamma: the ratio ``c_p / c_v`` of the stiffened-gas law, > 1.
        p_inf: the stiffening pressure [Mbar], >= 0 (0: the ideal gas).
        name: label.
    """

    gamma: float = 4.4
    p_inf: float = 6.0e-3
    name: str = "stiffened gas"

    @classmethod
    def water(cls) -> "StiffenedGas":
        """Water as Saurel & Abgrall (1999) take it: ``gamma = 4.4``, ``p_inf = 6e8 Pa = 6e-3 Mbar``."""
        return cls(gamma=4.4, p_inf=6.0e-3, name="water (stiffened gas)")

    def validate(self, where: str):
        if _positive(self.gamma, f"{where}.gamma") <= 1.0:
            raise SceneError(f"{where}.gamma", f"must be > 1 (got {self.gamma})")
        _positive(self.p_inf, f"{where}.p_inf", allow_zero=True)

    def pressure(self, rho, e):
        """``p(rho, e)`` [Mbar]."""
        return (self.gamma - 1.0) * np.asarray(rho, dtype=np.float64) * np.asarray(e) - self.gamma * self.p_inf

    def energy(self, rho, p):
        """Specific internal energy ``e(rho, p)`` [Mbar cc/g]."""
        return (np.asarray(p, dtype=np.float64) + self.gamma * self.p_inf) / ((self.gamma - 1.0) * np.asarray(rho))

    def sound_speed_squared(self, rho, e):
        """``c^2 = gamma (p + p_inf) / rho`` [cm^2/us^2] (not floored)."""
        return self.gamma * (self.pressure(rho, e) + self.p_inf) / np.asarray(rho, dtype=np.float64)

    def stages(self, ctx, body: int) -> list:
        """The energy update and stiffened-gas state of body ``body``'s stress particles."""
        return [StiffenedGasStage(ctx, body)]


# ---------------------------------------------------------------------------------------- kernels
@wp.func
def stiffened_gas_a(gamma: wp.float64, p_inf: wp.float64) -> wp.float64:
    """``a`` of ``p = a + b e`` [Mbar]: ``-gamma p_inf`` (independent of the density)."""
    return -gamma * p_inf


@wp.func
def stiffened_gas_b(rho: wp.float64, gamma: wp.float64) -> wp.float64:
    """``b`` of ``p = a + b e`` [g/cc]: ``(gamma - 1) rho``."""
    return (gamma - wp.float64(1.0)) * rho


@wp.func
def stiffened_gas_sound_speed(p: wp.float64, rho: wp.float64, gamma: wp.float64, p_inf: wp.float64,
                              floor: wp.float64) -> wp.float64:
    """``sqrt(max(gamma (p + p_inf) / rho, floor^2))`` [cm/us]."""
    return wp.sqrt(wp.max(gamma * (p + p_inf) / rho, floor * floor))


@wp.func
def stiffened_gas_store(body: MaterialState, s: int, e: wp.float64, rho: wp.float64, gamma: wp.float64,
                        p_inf: wp.float64, sound_speed_floor: wp.float64, write_energy: int):
    """Pressure [Mbar], sound speed [cm/us] and stress ``-p I`` [Mbar] at energy ``e`` [Mbar cc/g] and
    density ``rho`` [g/cc]; ``e`` is stored when ``write_energy`` is 1."""
    p = stiffened_gas_a(gamma, p_inf) + stiffened_gas_b(rho, gamma) * e
    if write_energy != 0:
        body.energy[s] = e
    store_hydrostatic(body, s, p, stiffened_gas_sound_speed(p, rho, gamma, p_inf, sound_speed_floor))


@wp.kernel
def stiffened_gas_update(clock: wp.array(dtype=wp.float64), body: MaterialState, gamma: wp.float64,
                         p_inf: wp.float64, controls: EnergyControls):
    """Energy [Mbar cc/g] (time-centred, :func:`centred_energy_step` with the viscous work), then
    pressure, sound speed and stress of one body's stress particles. ``controls.staggered`` 1
    (compatible energy scheme): ``energy`` is the conserved half-step one and is left unchanged;
    only the pressure's whole-step energy is predicted."""
    s = wp.tid()
    rho1 = body.density[s]
    e1 = centred_energy_step(body.energy[s], body.pressure[s], body.density_old[s], rho1,
                             stiffened_gas_a(gamma, p_inf), stiffened_gas_b(rho1, gamma),
                             step_viscous_heating(clock[1], body, s), controls.staggered)
    stiffened_gas_store(body, s, wp.max(e1, controls.energy_floor), rho1, gamma, p_inf, controls.sound_speed_floor,
                        1 - controls.staggered)


@wp.kernel
def stiffened_gas_state(body: MaterialState, gamma: wp.float64, p_inf: wp.float64, sound_speed_floor: wp.float64):
    """Pressure, sound speed and stress of ``body`` from its density and energy (initialisation)."""
    s = wp.tid()
    stiffened_gas_store(body, s, body.energy[s], body.density[s], gamma, p_inf, sound_speed_floor, 0)


# ---------------------------------------------------------------------------------------- stage
class StiffenedGasStage(Stage):
    """Energy update and stiffened-gas pressure on one body's stress particles.

    Reads the clock, ``stress.velocity_gradient``, ``stress.viscous_stress``, ``stress.density``,
    ``stress.density_old``, ``stress.energy``, ``stress.pressure``; writes ``stress.energy``,
    ``stress.pressure``, ``stress.sound_speed``, ``stress.stress`` (this body's slice)."""

    reads = ("run.clock", "stress.velocity_gradient", "stress.viscous_stress", "stress.density",
             "stress.density_old", "stress.energy", "stress.pressure")
    writes = ("stress.energy", "stress.pressure", "stress.sound_speed", "stress.stress")
    kernels = (stiffened_gas_update, stiffened_gas_state)

    def __init__(self, ctx, body: int):
        scene = ctx.scene
        material = scene.bodies[body].material
        bind_material_stage(self, ctx, body, "eos")
        self.gamma = float(material.gamma)
        self.p_inf = float(material.p_inf)
        # the compatible energy scheme carries the conserved energy (as wsph.simulation decides it)
        self.controls = energy_controls(scene, scene.energy_scheme == "compatible" and scene.momentum == "compatible")

    def initialise(self):
        wp.launch(stiffened_gas_state, dim=self.n, device=self.ctx.device,
                  inputs=[self.material, self.gamma, self.p_inf, self.controls.sound_speed_floor])

    def launch(self):
        wp.launch(stiffened_gas_update, dim=self.n, device=self.ctx.device,
                  inputs=[self.ctx.clock, self.material, self.gamma, self.p_inf, self.controls])

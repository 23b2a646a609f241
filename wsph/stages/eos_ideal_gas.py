"""Launcher of :mod:`wsph.kernels.eos_ideal_gas`: energy and pressure of an ideal-gas body."""

from __future__ import annotations

import warp as wp

from .base import Stage
from .strength import bind_material_stage


class IdealGasStage(Stage):
    """Energy update and ideal-gas pressure on one body's stress particles."""

    def __init__(self, ctx, body: int):
        from ..kernels import eos_ideal_gas as k
        from ..kernels.eos_energy import energy_controls

        self.k = k
        # the energy's volume change from the velocity gradient where the density is not L's
        self.gradient_volume = int(ctx.scene.density_update == "stress_lattice")
        self.kernels = (k.ideal_gas_update, k.ideal_gas_state)
        bind_material_stage(self, ctx, body, "eos")
        self.controls = energy_controls(ctx.scene, ctx.staggered_energy)
        self.gamma = float(ctx.scene.bodies[body].material.gamma)
        self.reads = ("run.clock", "stress.velocity_gradient", "stress.viscous_stress", "stress.density",
                      "stress.density_old", "stress.energy", "stress.pressure")
        self.writes = ("stress.energy", "stress.pressure", "stress.sound_speed", "stress.stress",
                       "stress.viscous_stress")

    def initialise(self):
        wp.launch(self.k.ideal_gas_state, dim=self.n, device=self.ctx.device,
                  inputs=[self.material, self.gamma, self.controls.sound_speed_floor])

    def launch(self):
        wp.launch(self.k.ideal_gas_update, dim=self.n, device=self.ctx.device,
                  inputs=[self.ctx.clock, self.material, self.gamma, self.controls, self.gradient_volume])

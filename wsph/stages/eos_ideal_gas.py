"""Launcher of :mod:`wsph.kernels.eos_ideal_gas`: energy and pressure of an ideal-gas body."""

from __future__ import annotations

import warp as wp

from .base import Stage


class IdealGasStage(Stage):
    """Energy update and ideal-gas pressure on one body's stress particles."""

    def __init__(self, ctx, body: int):
        from ..kernels import eos_ideal_gas as k

        self.k = k
        # the energy's volume change from the velocity gradient where the density is not L's
        self.gradient_volume = int(ctx.scene.density_update == "stress_lattice")
        self.kernels = (k.ideal_gas_update, k.ideal_gas_state)
        self.ctx = ctx
        self.body = body
        self.name = f"eos[{ctx.scene.bodies[body].name}]"
        a, b = ctx.stress.ranges[body]
        s = ctx.stress
        # views of this body's slice: each body may have its own material
        self.views = {f: getattr(s, f)[a:b] for f in ("velocity_gradient", "viscous_stress", "density",
                                                      "density_old", "energy", "pressure", "sound_speed", "stress")}
        self.n = b - a
        self.gamma = float(ctx.scene.bodies[body].material.gamma)
        self.reads = ("run.clock", "stress.velocity_gradient", "stress.viscous_stress", "stress.density",
                      "stress.density_old", "stress.energy", "stress.pressure")
        self.writes = ("stress.energy", "stress.pressure", "stress.sound_speed", "stress.stress",
                       "stress.viscous_stress")

    def initialise(self):
        v, ctx = self.views, self.ctx
        wp.launch(self.k.ideal_gas_state, dim=self.n, device=ctx.device,
                  inputs=[v["density"], v["energy"], self.gamma, float(ctx.scene.sound_speed_floor),
                          v["pressure"], v["sound_speed"], v["stress"]])

    def launch(self):
        v, ctx = self.views, self.ctx
        wp.launch(self.k.ideal_gas_update, dim=self.n, device=ctx.device,
                  inputs=[ctx.clock, v["velocity_gradient"], v["viscous_stress"], v["density"], v["density_old"],
                          self.gamma, float(ctx.scene.energy_floor), float(ctx.scene.sound_speed_floor),
                          int(ctx.staggered_energy), self.gradient_volume, v["energy"], v["pressure"],
                          v["sound_speed"], v["stress"]])

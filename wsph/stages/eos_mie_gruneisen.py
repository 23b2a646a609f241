"""Launcher of :mod:`wsph.kernels.eos_mie_gruneisen`: energy and pressure of a solid body."""

from __future__ import annotations

import warp as wp

from .base import Stage
from .strength import StrengthStage, bind_material_stage


def mie_gruneisen_params(eos) -> list:
    """The kernels' Mie-Grueneisen arguments ``rho0 [g/cc], c0 [cm/us], s, Gamma0``."""
    return [float(eos.rho0), float(eos.c0), float(eos.s), float(eos.gamma0)]


class MieGruneisenStage(Stage):
    """Energy update, Mie-Grueneisen pressure and signal speed of one body (with or without strength)."""

    def __init__(self, ctx, body: int):
        from ..kernels import eos_mie_gruneisen as k

        material = ctx.scene.bodies[body].material
        self.k = k
        self.with_strength = material.strength is not None
        self.kernels = (k.mie_gruneisen_update, k.mie_gruneisen_state)
        bind_material_stage(self, ctx, body, "eos")
        # without strength the deviator is not read and the signal speed is the bulk one (G = 0)
        self.eos = k.solid_eos(material.eos, material.shear_modulus, ctx.scene.sound_speed_floor, self.with_strength)
        self.reads = ("run.clock", "stress.velocity_gradient", "stress.viscous_stress", "stress.density",
                      "stress.density_old", "stress.energy", "stress.pressure")
        if self.with_strength:  # the strength stage's deviator and its work of this step
            self.reads += ("stress.deviatoric_stress", "stress.deviatoric_work")
        self.writes = ("stress.energy", "stress.pressure", "stress.sound_speed", "stress.stress")

    def initialise(self):
        wp.launch(self.k.mie_gruneisen_state, dim=self.n, device=self.ctx.device, inputs=[self.material, self.eos])

    def launch(self):
        wp.launch(self.k.mie_gruneisen_update, dim=self.n, device=self.ctx.device,
                  inputs=[self.ctx.clock, self.material, self.eos, int(self.ctx.staggered_energy)])


def solid_stages(ctx, body: int) -> list:
    """The stages of a :class:`wsph.materials.Solid` body, in step order: strength (if any), EOS."""
    material = ctx.scene.bodies[body].material
    out = [StrengthStage(ctx, body)] if material.strength is not None else []
    return out + [MieGruneisenStage(ctx, body)]

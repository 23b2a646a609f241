"""Launcher of :mod:`wsph.kernels.eos_mie_gruneisen`: energy and pressure of a solid body."""

from __future__ import annotations

import warp as wp

from .base import Stage, _body_views
from .strength import StrengthStage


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
        self.ctx = ctx
        self.body = body
        self.name = f"eos[{ctx.scene.bodies[body].name}]"
        names = ["velocity_gradient", "viscous_stress", "density", "density_old", "energy", "pressure",
                 "sound_speed", "stress"]
        if self.with_strength:
            names += ["deviatoric_stress", "deviatoric_work"]
        self.views = _body_views(ctx, body, names)
        a, b = ctx.stress.ranges[body]
        self.n = b - a
        self.eos_params = mie_gruneisen_params(material.eos)
        self.shear_modulus = float(material.shear_modulus)
        self.reads = ("run.clock", "stress.velocity_gradient", "stress.viscous_stress", "stress.density",
                      "stress.density_old", "stress.energy", "stress.pressure")
        if self.with_strength:  # the strength stage's deviator and its work of this step
            self.reads += ("stress.deviatoric_stress", "stress.deviatoric_work")
        self.writes = ("stress.energy", "stress.pressure", "stress.sound_speed", "stress.stress")

    def initialise(self):
        v, ctx = self.views, self.ctx
        dev = v["deviatoric_stress"] if self.with_strength else v["stress"]  # read only if has_deviator
        wp.launch(self.k.mie_gruneisen_state, dim=self.n, device=ctx.device,
                  inputs=[v["density"], v["energy"], dev, int(self.with_strength)] + self.eos_params
                  + [self.shear_modulus, float(ctx.scene.sound_speed_floor), v["pressure"], v["sound_speed"],
                     v["stress"]])

    def launch(self):
        v, ctx = self.views, self.ctx
        head = [ctx.clock, v["velocity_gradient"], v["viscous_stress"], v["density"], v["density_old"]]
        tail = [v["energy"], v["pressure"], v["sound_speed"], v["stress"]]
        # without strength the deviator arrays are not read (stand-ins of the right types) and
        # the signal speed is the bulk one
        dev = [v["deviatoric_stress"], v["deviatoric_work"]] if self.with_strength else [v["stress"], v["energy"]]
        shear = self.shear_modulus if self.with_strength else 0.0
        wp.launch(self.k.mie_gruneisen_update, dim=self.n, device=ctx.device,
                  inputs=head + dev + [int(self.with_strength)] + self.eos_params
                  + [shear, float(ctx.scene.sound_speed_floor), int(ctx.staggered_energy)] + tail)


def solid_stages(ctx, body: int) -> list:
    """The stages of a :class:`wsph.materials.Solid` body, in step order: strength (if any), EOS."""
    material = ctx.scene.bodies[body].material
    out = [StrengthStage(ctx, body)] if material.strength is not None else []
    return out + [MieGruneisenStage(ctx, body)]

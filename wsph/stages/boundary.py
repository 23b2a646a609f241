"""Launcher of :mod:`wsph.kernels.boundary`: free-surface normals and the surface stress projections."""

from __future__ import annotations

from typing import TYPE_CHECKING

import warp as wp

from ..kernels.views import MlsFit, StressSet, UnprojectedStress, group, view
from .base import Stage
from .eos_mie_gruneisen import mie_gruneisen_params

if TYPE_CHECKING:  # annotations only (a runtime import would be circular)
    from .deformation import FitGeometry


class SurfaceStress(Stage):
    """Outward normals of free surfaces, the plane-stress state of free-surface particles of
    bodies with strength (:attr:`wsph.scene.FreeSurface.plane_stress`), then the free-surface
    and reflecting-plane projections of the stress and viscous stress (after the constitutive
    update of the step)."""

    name = "surface stress"

    def __init__(self, ctx, fit: FitGeometry, contact=None):
        from ..kernels import boundary as k
        from ..kernels import eos_mie_gruneisen as mg
        from ..context import conditions_of

        self.k = k
        self.mg = mg
        self.kernels = (k.surface_normals, k.project_surface_stress, k.surface_work_correction)
        self.ctx = ctx
        self.fit = fit
        #: a :class:`ContactStage` whose stress condition replaces the free one where bodies touch
        self.contact = contact
        n, d = ctx.stress.count, ctx.device
        self.raw_stress = wp.zeros(n, dtype=wp.mat33d, device=d)
        self.raw_viscous_stress = wp.zeros(n, dtype=wp.mat33d, device=d)
        #: projected minus unprojected stress of the last step [Mbar] (for the work correction)
        self.stress_change = wp.zeros(n, dtype=wp.mat33d, device=d)
        #: bodies with strength whose free-surface particles are in plane stress: (range, EOS params)
        self.plane_stress = []
        plane = {int(c.body) for c in conditions_of(ctx.scene, "free_surface") if c.plane_stress}
        for b, body in enumerate(ctx.scene.bodies):
            material = body.material
            if b in plane and getattr(material, "strength", None) is not None:
                self.plane_stress.append((ctx.stress.ranges[b], mie_gruneisen_params(material.eos)
                                          + [float(material.shear_modulus), float(ctx.scene.sound_speed_floor)]))
        self.updated_stress = self.raw_stress  # the same array unless plane stress changes the pressure
        if self.plane_stress:
            self.kernels = self.kernels + (mg.mie_gruneisen_plane_stress_surface,)
            self.no_contact = wp.zeros(n, dtype=wp.vec3d, device=d)
            self.updated_stress = wp.zeros(n, dtype=wp.mat33d, device=d)
        surface = ("stress.free_surface", "stress.surface_prev", "stress.surface_next", "stress.shear_free_mask")
        self.reads = ("stress.positions", "fit.dbar") + surface + ("stress.stress", "stress.viscous_stress")
        self.writes = ("stress.normal", "surface.raw_stress", "surface.raw_viscous_stress", "stress.stress",
                       "stress.viscous_stress")
        if self.plane_stress:  # plane stress changes the pressure (and density) of the surface particles
            self.reads += ("stress.deviatoric_stress", "stress.energy", "stress.density", "stress.pressure",
                           "stress.sound_speed") + (("contact.normal", "contact.tangent") if contact else ())
            self.writes += ("stress.density", "stress.pressure", "stress.sound_speed")
        if contact is not None:  # the contact traction (ContactStage.launch_stress)
            self.reads += ("contact.normal", "contact.tangent", "contact.partner", "contact.partner_t",
                           "contact.normal_velocities", "stress.density", "stress.sound_speed")
            self.writes += ("contact.traction",)
        if not ctx.staggered_energy:  # the work of the projection into the energy (and its last change)
            self.reads += ("run.clock", "stress.velocity_gradient", "stress.density", "stress.density_old",
                           "stress.energy", "surface.stress_change")
            self.writes += ("stress.energy", "surface.stress_change")
        self.reads, self.writes = tuple(dict.fromkeys(self.reads)), tuple(dict.fromkeys(self.writes))

    def fields(self) -> dict:
        return {"surface.raw_stress": self.raw_stress, "surface.raw_viscous_stress": self.raw_viscous_stress,
                "surface.stress_change": self.stress_change}

    def launch(self):
        ctx, s = self.ctx, self.ctx.stress
        stress = view(s, StressSet)
        wp.launch(self.k.surface_normals, dim=s.count, device=ctx.device,
                  inputs=[stress, view(self.fit, MlsFit), ctx.scene.dim])
        if self.plane_stress:
            # the stress the constitutive update did its work with, before plane stress changes
            # the pressure (the work correction counts that change too)
            wp.copy(self.updated_stress, s.stress)
            if self.contact is not None:
                contact_normal, contact_tangent = self.contact.normal, self.contact.tangent
            else:
                contact_normal = contact_tangent = self.no_contact
            for (a, b), params in self.plane_stress:
                wp.launch(self.mg.mie_gruneisen_plane_stress_surface, dim=b - a, device=ctx.device,
                          inputs=[s.normal[a:b], s.free_surface[a:b], contact_normal[a:b], contact_tangent[a:b],
                                  s.deviatoric_stress[a:b], s.energy[a:b]] + params
                          + [s.density[a:b], s.pressure[a:b], s.sound_speed[a:b], s.stress[a:b]])
        wp.copy(self.raw_stress, s.stress)
        wp.copy(self.raw_viscous_stress, s.viscous_stress)
        wp.launch(self.k.project_surface_stress, dim=s.count, device=ctx.device, inputs=[stress])
        if self.contact is not None:
            self.contact.launch_stress()
        if ctx.staggered_energy:
            return  # the stress work is taken with the projected stress the force used
        # the work is taken with the stress the constitutive update did its work with
        updated = group(self, UnprojectedStress, raw_stress=self.updated_stress,
                        raw_viscous_stress=self.raw_viscous_stress)
        wp.launch(self.k.surface_work_correction, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, stress, updated, self.stress_change])
